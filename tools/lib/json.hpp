// The tools' one JSON library, nlohmann/json (Debian's nlohmann-json3-dev), and the two rules every
// JSON output follows: keys in the order they are set, and a dump that never throws.
#pragma once

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace commap::tools {

// Insertion-ordered: a file reads in the order its writer set the keys (settings, then results).
using Json = nlohmann::ordered_json;

// v rounded to `decimals` places, as a number a reader can compare exactly with the rounded
// value; NaN and infinities pass through (and are written as null, JSON has no spelling for them).
inline double rounded(double v, int decimals) {
  if (!std::isfinite(v)) return v;
  const double scale = std::pow(10.0, decimals);
  const double r = std::round(v * scale) / scale;
  return std::isfinite(r) ? r : v;  // |v| near DBL_MAX: the product overflowed, keep v
}

// A document with two-space indents (indent < 0: one line, no spaces). Strings that are not
// UTF-8 (a path's raw bytes) have the bad bytes replaced by U+FFFD instead of throwing.
inline std::string dump(const Json& j, int indent = 2) {
  return j.dump(indent, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace commap::tools
