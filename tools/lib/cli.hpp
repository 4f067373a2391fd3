// The command-line conventions every commap program shares: one set of exit codes, CLI11 parse
// errors mapped onto them, and strict parsers for the values options take (decimal only: no
// hex, no sign on a seed, no silent wrap-around, finite numbers only).
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <optional>
#include <string>

#include "common/file_io.hpp"
#include "common/vec2.hpp"

namespace commap::tools {

// Exit codes of every program (README.md, "Exit codes").
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;  // a file or value is wrong, or an output could not be written
inline constexpr int kExitUsage = 2;     // bad usage: unknown option, missing argument, value out of range

// Parses argv; on --help or --version prints and returns 0 in *exit_code; on a usage error prints
// CLI11's message and returns kExitUsage. Returns true when the program should go on.
inline bool parse_cli(CLI::App& app, int argc, char** argv, int* exit_code) {
  try {
    app.parse(argc, argv);
    return true;
  } catch (const CLI::Success& e) {
    *exit_code = app.exit(e);
    return false;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    *exit_code = kExitUsage;
    return false;
  }
}

// A program's exit code once standard output is flushed: a failed write there (a full disk, a
// closed pipe, /dev/full) is a failed write, exit 1, named, unless the program already failed.
inline int finish_stdout(const char* program, int code) {
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "%s: standard output: write failed\n", program);
    return code == kExitOk ? kExitBadInput : code;
  }
  return code;
}

// A decimal number with nothing after it, finite (no hex floats, inf or nan).
inline std::optional<double> parse_decimal(const std::string& s) {
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

// An unsigned decimal integer that fits in 64 bits (no sign, no hex, no wrap-around).
inline std::optional<std::uint64_t> parse_u64(const std::string& s) {
  if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (errno == ERANGE || end != s.c_str() + s.size()) return std::nullopt;
  return static_cast<std::uint64_t>(v);
}

// "x,y" in metres, both decimal and finite.
inline std::optional<Vec2> parse_point(const std::string& s) {
  const auto comma = s.find(',');
  if (comma == std::string::npos) return std::nullopt;
  const auto x = parse_decimal(s.substr(0, comma)), y = parse_decimal(s.substr(comma + 1));
  if (!x || !y) return std::nullopt;
  return Vec2{*x, *y};
}

// The first of `inputs` that `output` would overwrite (the same file, however spelt: a hard
// link, a symlink, ./f.csv), or nullopt. Programs refuse such an -o before reading anything.
inline std::optional<std::string> overwritten_input(const std::string& output, std::initializer_list<std::string> inputs) {
  if (output == "-") return std::nullopt;
  for (const std::string& in : inputs)
    if (!in.empty() && same_file(output, in)) return in;
  return std::nullopt;
}

// A CLI11 validator for parse_u64 (for --seed and the like).
inline CLI::Validator u64_decimal() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        return parse_u64(v) ? std::string() : "must be an unsigned decimal integer below 2^64, got '" + v + "'";
      },
      "UINT64");
}
// A CLI11 validator for parse_point.
inline CLI::Validator point_decimal() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        return parse_point(v) ? std::string() : "must be x,y in metres (two finite decimal numbers), got '" + v + "'";
      },
      "X,Y");
}
// A CLI11 validator for parse_decimal.
inline CLI::Validator finite_decimal() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        return parse_decimal(v) ? std::string() : "must be a finite decimal number, got '" + v + "'";
      },
      "NUMBER");
}

}  // namespace commap::tools
