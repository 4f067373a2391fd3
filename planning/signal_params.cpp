// Parsing of signal-model parameters with toml++ (see signal_params.hpp). Kept apart from the
// model so that nothing in a hot path includes the parser.
#include "planning/signal_params.hpp"

#include "common/file_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

namespace commap::planning {
namespace {

struct Ctx {
  std::string_view source;
  bool with_position;  // false for command-line settings: their line numbers mean nothing
};

std::string where(const Ctx& ctx, const toml::node& node, std::string_view key) {
  std::ostringstream out;
  out << ctx.source;
  if (ctx.with_position && node.source().begin.line > 0) {
    out << ':' << node.source().begin.line << ':' << node.source().begin.column;
  }
  out << ": signal." << key << ": ";
  return out.str();
}

std::string shown(const toml::node& node) {
  std::ostringstream out;
  node.visit([&](auto&& v) { out << v; });
  return out.str();
}

Error bad(const Ctx& ctx, const toml::node& node, std::string_view key, std::string_view what) {
  return Error{where(ctx, node, key) + std::string(what) + ", got " + shown(node)};
}

// A finite number (integers are accepted) within [lo, hi].
std::optional<Error> number(const Ctx& ctx, const toml::node& node, std::string_view key, double lo,
                            double hi, bool lo_open, double& out) {
  std::ostringstream need;
  need << "must be a number " << (lo_open ? "> " : ">= ") << lo << " and <= " << hi;
  if (!node.is_number()) return bad(ctx, node, key, need.str());
  const double v = node.value<double>().value_or(NAN);
  if (!std::isfinite(v) || v > hi || v < lo || (lo_open && v == lo)) return bad(ctx, node, key, need.str());
  out = v;
  return std::nullopt;
}

Result<SignalParams> apply_table(const toml::table& t, const Ctx& ctx, SignalParams p) {
  // The preset first: it replaces everything, the other keys refine it.
  if (const toml::node* n = t.get("preset")) {
    const auto name = n->value<std::string>();
    std::optional<SignalParams> preset;
    if (n->is_string() && name) preset = signal_params_preset(*name);
    if (!preset) return bad(ctx, *n, "preset", std::string("must be one of ") + kSignalPresetNames);
    p = *preset;
  }
  const toml::node* offsets = nullptr;
  const toml::node* sigma = nullptr;
  const toml::node* seed = nullptr;
  for (const auto& [k, node] : t) {
    const std::string_view key = k.str();
    std::optional<Error> e;
    if (key == "preset") continue;
    if (key == "p_d0_dbm") e = number(ctx, node, key, -200, 50, false, p.p_d0_dbm);
    else if (key == "d0_m") e = number(ctx, node, key, 0, 1000, true, p.d0_m);
    else if (key == "path_loss") e = number(ctx, node, key, 0, 20, false, p.path_loss);
    else if (key == "wall_factor_db") e = number(ctx, node, key, 0, 100, false, p.wall_factor_db);
    else if (key == "cutoff_dbm") e = number(ctx, node, key, -200, 50, false, p.cutoff_dbm);
    else if (key == "max_dbm") e = number(ctx, node, key, -200, 50, false, p.max_dbm);
    else if (key == "range_m") e = number(ctx, node, key, 0, 100000, true, p.range_m);
    else if (key == "noise_sigma_db") e = number(ctx, node, key, 0, 100, false, p.noise_sigma_db);
    else if (key == "max_walls") {
      const auto v = node.value_exact<std::int64_t>();
      if (!node.is_integer() || !v || *v < 0 || *v > 1000) {
        e = bad(ctx, node, key, "must be an integer from 0 to 1000");
      } else {
        p.max_walls = static_cast<int>(*v);
      }
    } else if (key == "tx_offsets_db") offsets = &node;
    else if (key == "tx_offset_sigma_db") sigma = &node;
    else if (key == "tx_offset_seed") seed = &node;
    else {
      e = Error{where(ctx, node, key) + "unknown key (known: " + kSignalKeys + ")"};
    }
    if (e) return *e;
  }
  if (sigma != nullptr) {
    double s = 0;
    if (auto e = number(ctx, *sigma, "tx_offset_sigma_db", 0, 30, false, s)) return *e;
    std::uint64_t sd = 1;
    if (seed != nullptr) {
      const auto v = seed->value_exact<std::int64_t>();
      if (!seed->is_integer() || !v || *v < 0) {
        return bad(ctx, *seed, "tx_offset_seed", "must be an integer >= 0");
      }
      sd = static_cast<std::uint64_t>(*v);
    }
    draw_tx_offsets(p, s, sd);
  } else if (seed != nullptr) {
    return Error{where(ctx, *seed, "tx_offset_seed") + "needs tx_offset_sigma_db"};
  }
  if (offsets != nullptr) {
    const toml::array* arr = offsets->as_array();
    if (arr == nullptr || arr->size() > static_cast<std::size_t>(kMaxSignalRobots)) {
      return bad(ctx, *offsets, "tx_offsets_db",
                 "must be an array of at most " + std::to_string(kMaxSignalRobots) + " numbers (dB)");
    }
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const std::string key = "tx_offsets_db[" + std::to_string(i) + "]";
      if (auto e = number(ctx, (*arr)[i], key, -30, 30, false, p.tx_offset_db[i])) return *e;
    }
  }
  if (!(p.cutoff_dbm < p.max_dbm)) {
    return Error{std::string(ctx.source) + ": signal.cutoff_dbm (" + std::to_string(p.cutoff_dbm) +
                 ") must be below signal.max_dbm (" + std::to_string(p.max_dbm) + ")"};
  }
  return p;
}

// toml++ 3.3 (Debian 12) does not survive every input: the fuzz target found table headers
// such as "[(" (an assertion, fixed upstream in marzer/tomlplusplus#301), characters such as
// U+FEDF (a TOML_UNREACHABLE in its Unicode tables), "x = [}" and malformed numbers inside
// arrays ("a= [0, 1h=[--D") that trip other assertions. Refusing the inputs found so far one by
// one would leave the next one to crash us, so toml++ only ever sees the small subset of TOML
// that signal parameter files need, checked here line by line:
//   blank lines and # comments; table headers [name] or [a.b]; key = value [# comment], where a
//   value is a decimal number, inf or nan (with sign), true/false, a "string" or 'string' of
//   plain characters (no escapes), or a one-line array of such values. Braces are refused anywhere.
// Anything else is refused with its line and column before toml++ is called.
class SubsetChecker {
 public:
  SubsetChecker(std::string_view line, std::size_t line_no, const Ctx& ctx)
      : s_(line), line_no_(line_no), ctx_(ctx) {
    // A CR belongs to a CRLF line end; anywhere else toml++ does not take it as space.
    if (!s_.empty() && s_.back() == '\r') s_.remove_suffix(1);
  }

  std::optional<Error> check() {
    for (std::size_t k = 0; k < s_.size(); ++k) {
      const auto b = static_cast<unsigned char>(s_[k]);
      if (b >= 0x80 || (b < 0x20 && b != '\t') || b == 0x7f) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", b);
        return fail(k, std::string("byte ") + hex + " not allowed: signal parameter files are plain ASCII text");
      }
      if (b == '{' || b == '}') {
        return fail(k, std::string("'") + static_cast<char>(b) + "' not allowed: signal parameter files use no inline tables");
      }
    }
    skip_space();
    if (at_end_or_comment()) return std::nullopt;
    if (s_[i_] == '[') {
      ++i_;
      skip_space();
      if (!key()) return fail(i_, "a table header must start with a key: [name] or [name.name]");
      skip_space();
      while (i_ < s_.size() && s_[i_] == '.') {
        ++i_;
        skip_space();
        if (!key()) return fail(i_, "a table header must be [name] or [name.name]");
        skip_space();
      }
      if (i_ >= s_.size() || s_[i_] != ']') return fail(i_, "a table header must end with ']'");
      ++i_;
      skip_space();
      if (!at_end_or_comment()) return fail(i_, "nothing may follow a table header but a comment");
      return std::nullopt;
    }
    if (!key()) return fail(i_, "expected key = value (keys are letters, digits, '_' and '-')");
    skip_space();
    if (i_ >= s_.size() || s_[i_] != '=') return fail(i_, "expected '=' after the key");
    ++i_;
    skip_space();
    if (i_ < s_.size() && s_[i_] == '[') {
      ++i_;
      skip_space();
      while (i_ < s_.size() && s_[i_] != ']') {
        if (!(number() || word("true") || word("false") || string())) {
          return fail(i_, "not valid TOML for a parameter file: an array holds numbers, on one line");
        }
        skip_space();
        if (i_ < s_.size() && s_[i_] == ',') { ++i_; skip_space(); continue; }
        if (i_ >= s_.size() || s_[i_] != ']') return fail(i_, "expected ',' or ']' in the array");
      }
      if (i_ >= s_.size()) return fail(i_, "not valid TOML for a parameter file: an array must be written on one line");
      ++i_;
    } else if (!(number() || word("true") || word("false") || string())) {
      return fail(i_, "not valid TOML for a parameter file: expected a number, true, false, a quoted string or an array");
    }
    skip_space();
    if (!at_end_or_comment()) return fail(i_, "nothing may follow a value but a comment");
    return std::nullopt;
  }

 private:
  void skip_space() { while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_; }
  bool at_end_or_comment() const { return i_ >= s_.size() || s_[i_] == '#'; }
  static bool key_char(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  }
  static bool digit(char c) { return c >= '0' && c <= '9'; }
  bool key() {
    const std::size_t start = i_;
    while (i_ < s_.size() && key_char(s_[i_])) ++i_;
    return i_ > start;
  }
  bool word(std::string_view w) {
    if (s_.substr(i_, w.size()) != w) return false;
    const std::size_t after = i_ + w.size();
    if (after < s_.size() && key_char(s_[after])) return false;
    i_ = after;
    return true;
  }
  // digits with single '_' between digits, as TOML allows
  bool digits() {
    if (i_ >= s_.size() || !digit(s_[i_])) return false;
    while (i_ < s_.size() && (digit(s_[i_]) || (s_[i_] == '_' && i_ + 1 < s_.size() && digit(s_[i_ + 1])))) ++i_;
    return true;
  }
  bool number() {
    const std::size_t start = i_;
    if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
    if (word("inf") || word("nan")) return true;
    if (!digits()) { i_ = start; return false; }
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      if (!digits()) { i_ = start; return false; }
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (!digits()) { i_ = start; return false; }
    }
    if (i_ < s_.size() && (key_char(s_[i_]) || s_[i_] == '.')) { i_ = start; return false; }
    return true;
  }
  bool string() {
    if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\'')) return false;
    const char q = s_[i_];
    std::size_t k = i_ + 1;
    while (k < s_.size() && s_[k] != q) {
      if (s_[k] == '\\' || s_[k] == '"' || s_[k] == '\'') return false;
      ++k;
    }
    if (k >= s_.size()) return false;
    i_ = k + 1;
    return true;
  }
  std::optional<Error> fail(std::size_t col, std::string_view what) const {
    std::string out(ctx_.source);
    if (ctx_.with_position) out += ":" + std::to_string(line_no_) + ":" + std::to_string(col + 1);
    return Error{out + ": " + std::string(what)};
  }

  std::string_view s_;
  std::size_t line_no_;
  const Ctx& ctx_;
  std::size_t i_ = 0;
};

std::optional<Error> refused_by_subset_check(std::string_view text, const Ctx& ctx) {
  std::size_t line = 1;
  for (std::size_t i = 0; i <= text.size(); ++line) {
    std::size_t end = text.find('\n', i);
    if (end == std::string_view::npos) end = text.size();
    if (auto e = SubsetChecker(text.substr(i, end - i), line, ctx).check()) return e;
    i = end + 1;
  }
  return std::nullopt;
}

Result<SignalParams> parse_document(std::string_view text, const Ctx& ctx, const SignalParams& base,
                                    bool whole_is_signal) {
  if (auto e = refused_by_subset_check(text, ctx)) return *e;
  toml::table doc;
  try {
    doc = toml::parse(text, ctx.source);
  } catch (const toml::parse_error& err) {
    std::ostringstream out;
    out << ctx.source;
    if (ctx.with_position) out << ':' << err.source().begin.line << ':' << err.source().begin.column;
    out << ": not valid TOML: " << err.description();
    return Error{out.str()};
  }
  if (whole_is_signal) return apply_table(doc, ctx, base);
  const toml::node* sig = doc.get("signal");
  if (sig == nullptr) return Error{std::string(ctx.source) + ": no [signal] table"};
  if (!sig->is_table()) return Error{std::string(ctx.source) + ": signal: must be a table ([signal])"};
  return apply_table(*sig->as_table(), ctx, base);
}

}  // namespace

Result<SignalParams> parse_signal_params(std::string_view toml_text, std::string_view source_name,
                                         const SignalParams& base) {
  return parse_document(toml_text, Ctx{source_name, true}, base, false);
}

Result<SignalParams> load_signal_params(const std::string& path, const SignalParams& base) {
  // A parameter file is a few lines; 1 MB bounds a directory, /dev/zero or a wrong file.
  auto bytes = read_file(path, std::size_t{1} << 20);
  if (!bytes) return Error{bytes.error().message + " (signal parameter file)"};
  const std::string_view text(reinterpret_cast<const char*>(bytes.value().data()), bytes.value().size());
  return parse_signal_params(text, path, base);
}

Result<SignalParams> apply_signal_setting(std::string_view setting, const SignalParams& base) {
  const std::string name = "--signal " + std::string(setting);
  const std::size_t eq = setting.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Error{name + ": expected key=value (keys: " + kSignalKeys + ")"};
  }
  // One key = value line; a bare word such as 20m is taken as a string for convenience.
  std::string key(setting.substr(0, eq)), value(setting.substr(eq + 1));
  while (!key.empty() && key.back() == ' ') key.pop_back();
  if (key.find_first_of("\n\r[]\"'#.=") != std::string::npos) {
    return Error{name + ": bad key '" + key + "'"};
  }
  if (value.find_first_of("\n\r") != std::string::npos) return Error{name + ": value has a line break"};
  if (key == "preset" && !value.empty() && value.front() != '"') value = "\"" + value + "\"";
  return parse_document(key + " = " + value + "\n", Ctx{name, false}, base, true);
}

}  // namespace commap::planning
