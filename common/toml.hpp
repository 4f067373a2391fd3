// toml++ as every commap reader of TOML includes it (signal parameters, the robot's config):
// its internal checks become an Error with a position instead of an abort, and the bytes it
// cannot survive are refused first. Include this, never <toml++/toml.h> directly.
//
// Why (toml++ 3.3, Debian 12, built header-only with exceptions): its parser asserts its own
// preconditions with TOML_ASSERT (assert() unless NDEBUG), and malformed input reaches some of
// them ("[(", "x = [}", "a= [0, 1h=[--D", a CR inside a header: found by fuzz_signal_params);
// with NDEBUG they become __builtin_assume, which is worse. Its Unicode tables end in
// TOML_UNREACHABLE (__builtin_unreachable) and U+FEDF reaches it. So: TOML_ASSERT throws (the
// parser already unwinds from any point for its own parse errors), NDEBUG is kept away from
// the library, and only plain ASCII text is handed to it (the tables are used for nothing else).
#pragma once

#ifdef TOML_VERSION_MAJOR
#error "include common/toml.hpp, not <toml++/toml.h>: every translation unit must see the same TOML_ASSERT"
#endif

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace commap::toml_detail {
struct InternalCheckFailed : std::logic_error {
  using std::logic_error::logic_error;
};
[[noreturn]] inline void internal_check_failed(const char* expr) { throw InternalCheckFailed(expr); }
}  // namespace commap::toml_detail

#pragma push_macro("NDEBUG")
#undef NDEBUG
#define TOML_ASSERT(expr) ((expr) ? static_cast<void>(0) : ::commap::toml_detail::internal_check_failed(#expr))
#include <toml++/toml.h>
#pragma pop_macro("NDEBUG")

namespace commap {
namespace toml_detail {

inline std::string at(std::string_view source, bool with_position, std::size_t line, std::size_t column) {
  std::string s(source);
  if (with_position) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  return s;
}

// Line and column (from 1) of byte `pos`.
inline void position_of(std::string_view text, std::size_t pos, std::size_t& line, std::size_t& column) {
  line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  column = pos - line_start + 1;
}

inline bool trips_internal_check(std::string_view text, std::string_view source) {
  try {
    (void)toml::parse(text, source);
  } catch (const InternalCheckFailed&) {
    return true;
  } catch (const toml::parse_error&) {
  }
  return false;
}

// An internal check carries no position. The parser reads the text front to back, so the
// shortest prefix that still trips the check ends where it gave up: found by bisection
// (about log2(size) parses, on the error path only).
inline std::size_t where_internal_check_trips(std::string_view text, std::string_view source) {
  std::size_t lo = 0, hi = text.size();  // prefix lo does not trip (or is empty), prefix hi does
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (trips_internal_check(text.substr(0, mid), source)) hi = mid;
    else lo = mid;
  }
  return hi == 0 ? 0 : hi - 1;
}

}  // namespace toml_detail

// Parses a TOML document. Only printable ASCII, tabs and line ends (LF or CRLF) are accepted.
// Errors read "<source>:<line>:<column>: ..." (the position left out when with_position is
// false, for text that is not a file, such as a command-line setting).
inline Result<toml::table> parse_toml(std::string_view text, std::string_view source, bool with_position = true) {
  using toml_detail::at;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto b = static_cast<unsigned char>(text[i]);
    const bool crlf = b == '\r' && i + 1 < text.size() && text[i + 1] == '\n';
    if ((b >= 0x20 && b < 0x7f) || b == '\t' || b == '\n' || crlf) continue;
    std::size_t line = 0, column = 0;
    toml_detail::position_of(text, i, line, column);
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", b);
    return Error{at(source, with_position, line, column) + ": byte " + hex +
                 " not allowed: TOML files read by commap are plain ASCII text" +
                 (b == '\r' ? " (a CR only as part of a CRLF line end)" : "")};
  }
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& err) {
    return Error{at(source, with_position, err.source().begin.line, err.source().begin.column) +
                 ": not valid TOML: " + std::string(err.description())};
  } catch (const toml_detail::InternalCheckFailed& err) {
    std::size_t line = 0, column = 0;
    toml_detail::position_of(text, toml_detail::where_internal_check_trips(text, source), line, column);
    return Error{at(source, with_position, line, column) +
                 ": not valid TOML (toml++ cannot read it from here; its check `" + err.what() + "` failed)"};
  }
}

}  // namespace commap
