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
#include <cstring>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "common/file_io.hpp"
#include "common/result.hpp"
#include "common/vec2.hpp"

namespace commap::tools {

// "s" unless n is 1: "1 reading", "2 readings".
inline const char* plural(long long n) { return n == 1 ? "" : "s"; }

// Exit codes of every program (README.md, "Exit codes").
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;  // a file or value is wrong, or an output could not be written
inline constexpr int kExitUsage = 2;     // bad usage: unknown option, missing argument, value out of range

// The exit code an Error means: kExitUsage for a usage error (Error::Kind::kUsage), else
// kExitBadInput.
inline int exit_status(const Error& e) { return e.kind == Error::Kind::kUsage ? kExitUsage : kExitBadInput; }

// CLI11's message for a usage error, in the words of the others: an option of one value given
// twice was "--robots: At Most 1 required but received 2", as if a count were wrong.
inline std::string usage_message(const std::string& cli11) {
  const std::string at_most = ": At Most 1 required but received ";
  const std::size_t at = cli11.find(at_most);
  if (at == std::string::npos) return cli11;
  const std::string times = cli11.substr(at + at_most.size());
  return "option " + cli11.substr(0, at) + " given " + (times == "2" ? std::string("twice") : times + " times") +
         " (give it once)";
}

// Parses argv. nullopt: the program goes on. Else the exit code to stop with, everything already
// printed: 0 after --help or --version; kExitUsage after a usage error, whose message is CLI11's
// after the program's name ("commap-map: --inducing: ...", as every other message of the program
// starts). Not a Result: --help is no error, yet the program stops.
inline std::optional<int> parse_cli(CLI::App& app, int argc, char** argv) {
  const char* slash = argc > 0 ? std::strrchr(argv[0], '/') : nullptr;
  const char* name = argc > 0 ? (slash != nullptr ? slash + 1 : argv[0]) : "commap";
  // A misspelt subcommand (commap-map fitt, commap-world help) was CLI11's "A subcommand is
  // required", as if none had been given: name it and the subcommands there are.
  const auto subcommands = app.get_subcommands([](CLI::App*) { return true; });
  if (!subcommands.empty() && argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const CLI::App* sub : subcommands) {
      found = found || sub->check_name(argv[1]);
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::fprintf(stderr, "%s: unknown subcommand '%s' (expected one of %s)\nRun with --help for more information.\n", name,
                   argv[1], known.c_str());
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\nRun with --help for more information.\n", name, usage_message(e.what()).c_str());
    return kExitUsage;
  }
}

// Where a program's report lines go ("wrote FILE", a fit's or a plan's summary): standard
// output, unless one of its outputs is standard output ("-"), whose bytes (a PNG, a CSV, a JSON
// plan) they would end up in; standard error then.
inline std::FILE* report_stream(std::initializer_list<std::string_view> outputs) {
  for (const std::string_view o : outputs)
    if (o == "-") return stderr;
  return stdout;
}

// A program's exit code once standard output is flushed: a failed write there (a full disk, a
// closed pipe, /dev/full) is a failed write, exit 1, named, unless the program already failed.
inline int finish_stdout(const char* program, int code) {
  if (const Status s = flush_stdout(); !s) {
    std::fprintf(stderr, "%s: %s\n", program, s.error().message.c_str());
    return code == kExitOk ? kExitBadInput : code;
  }
  return code;
}

// Why parse_decimal refused `s`, for the message: a number too close to zero or too large for a
// double is a decimal number, so "must be a finite decimal number" would contradict it.
inline std::string decimal_problem(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("0123456789+-.eE") == std::string::npos) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() + s.size() && errno == ERANGE)
      return std::fabs(v) < 1.0 ? "'" + s + "' is too close to zero to represent (use 0, or a magnitude of at least 1e-307)"
                                : "'" + s + "' is too large to represent (the largest is about 1.8e308)";
  }
  return "must be a finite decimal number, got '" + s + "'";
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
        return parse_decimal(v) ? std::string() : decimal_problem(v);
      },
      "NUMBER");
}

// A decimal number in [lo, hi], after finite_decimal(): CLI11's Range on a double printed its
// bounds with six decimals ("Value 1e308 not in range -200.000000 to 50.000000"), or, for
// NonNegativeNumber, as a 309-digit number.
inline CLI::Validator decimal_in(double lo, double hi) {
  char bounds[64];
  std::snprintf(bounds, sizeof bounds, "%g to %g", lo, hi);
  const std::string range = bounds;
  return CLI::Validator(
      [lo, hi, range](std::string& v) -> std::string {
        const auto d = parse_decimal(v);
        if (d && *d >= lo && *d <= hi) return "";
        return "must be a decimal number from " + range + ", got '" + v + "'";
      },
      "NUMBER in [" + range + "]");
}

// A CLI11 validator for a file to write: an empty name was taken as a file, and the write then
// failed naming no option ("commap-map: : cannot replace").
inline CLI::Validator file_name() {
  return CLI::Validator(
      [](std::string& v) -> std::string { return v.empty() ? "an empty file name (give a file)" : std::string(); }, "FILE");
}

// A whole decimal number in [lo, hi] (a minus sign only; no hex, blanks, fraction or exponent):
// CLI11's own Range said "Value 1.5 not in range 1 to 256" and "Value 1e3 not in range 1 to 1024",
// which contradict the value given.
inline CLI::Validator whole_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        const bool negative = !v.empty() && v[0] == '-';
        const auto m = parse_u64(negative ? v.substr(1) : v);
        const bool fits = m && *m <= static_cast<std::uint64_t>(1) << 62;
        const long long n = fits ? (negative ? -static_cast<long long>(*m) : static_cast<long long>(*m)) : 0;
        if (fits && n >= lo && n <= hi) return "";
        return "must be a whole decimal number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" +
               v + "'";
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

}  // namespace commap::tools
