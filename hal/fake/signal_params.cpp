// Parsing of signal-model parameters with toml++ through common/toml.hpp (see
// signal_params.hpp). Kept apart from the model so that nothing in a hot path includes the parser.
#include "hal/fake/signal_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <span>
#include <sstream>
#include <utility>
#include <vector>

#include "common/file_io.hpp"
#include "common/toml.hpp"

namespace commap::hal::fake {
namespace {

struct Ctx {
  std::string_view source;
  bool with_position;  // false for command-line settings: their line numbers mean nothing
  // Command-line settings checked together, one a line: line N is named by the setting
  // (settings[N - 1], "--signal KEY=VALUE"), not by a position.
  std::span<const std::string> settings = {};
  // false: each key's own range only, for one setting of several; the checks that tie keys
  // (cutoff_dbm below max_dbm, tx_offset_seed with tx_offset_sigma_db) wait for all of them.
  bool together = true;
  bool audible = false;  // refuse parameters no robot could hear under (inaudible)
};

// "SOURCE:LINE:COLUMN: " of a node (no position for command-line settings).
std::string at(const Ctx& ctx, const toml::node& node) {
  const auto line = static_cast<std::size_t>(node.source().begin.line);
  if (!ctx.settings.empty() && line > 0 && line <= ctx.settings.size()) return ctx.settings[line - 1] + ": ";
  std::ostringstream out;
  out << ctx.source;
  if (ctx.with_position && node.source().begin.line > 0) {
    out << ':' << node.source().begin.line << ':' << node.source().begin.column;
  }
  out << ": ";
  return out.str();
}

std::string where(const Ctx& ctx, const toml::node& node, std::string_view key) {
  return at(ctx, node) + "signal." + std::string(key) + ": ";
}

std::string shown(const toml::node& node) {
  // An array or table is described, not printed: toml++ prints a long array one value a line,
  // which made "tx_offsets_db: must be an array of at most 32 numbers" a message of 36 lines.
  if (const toml::array* a = node.as_array()) return "an array of " + std::to_string(a->size()) + " values";
  if (node.is_table()) return "a table";
  std::ostringstream out;
  node.visit([&](auto&& v) { out << v; });
  return out.str();
}

Error bad(const Ctx& ctx, const toml::node& node, std::string_view key, std::string_view what) {
  return Error{where(ctx, node, key) + std::string(what) + ", got " + shown(node)};
}

// A finite number (integers are accepted) within [lo, hi].
Status number(const Ctx& ctx, const toml::node& node, std::string_view key, double lo,
              double hi, bool lo_open, double& out) {
  std::ostringstream need;
  need << "must be a number " << (lo_open ? "> " : ">= ") << lo << " and <= " << hi;
  if (!node.is_number()) return bad(ctx, node, key, need.str());
  const double v = node.value<double>().value_or(NAN);
  if (!std::isfinite(v) || v > hi || v < lo || (lo_open && v == lo)) return bad(ctx, node, key, need.str());
  out = v;
  return Done{};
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
  const toml::node* cutoff = nullptr;
  const toml::node* max = nullptr;
  for (const auto& entry : t) {
    const std::string_view key = entry.first.str();
    // A reference, not a structured binding: clang 14 lets no lambda capture those.
    const toml::node& node = entry.second;
    // Each key's Status is made once, not assigned into a Status declared earlier: that form
    // makes gcc 12 under the sanitizers (make asan) warn of an uninitialized string, wrongly.
    auto apply = [&]() -> Status {
      if (key == "preset") return Done{};
      if (key == "p_d0_dbm") return number(ctx, node, key, -200, 50, false, p.p_d0_dbm);
      if (key == "d0_m") return number(ctx, node, key, 0, 1000, true, p.d0_m);
      // An exponent of 0 is a signal that never fades with distance: no building has one.
      if (key == "path_loss") return number(ctx, node, key, 0, 20, true, p.path_loss);
      if (key == "wall_factor_db") return number(ctx, node, key, 0, 100, false, p.wall_factor_db);
      if (key == "cutoff_dbm") { cutoff = &node; return number(ctx, node, key, -200, 50, false, p.cutoff_dbm); }
      if (key == "max_dbm") { max = &node; return number(ctx, node, key, -200, 50, false, p.max_dbm); }
      if (key == "range_m") return number(ctx, node, key, 0, 100000, true, p.range_m);
      if (key == "noise_sigma_db") return number(ctx, node, key, 0, 100, false, p.noise_sigma_db);
      if (key == "max_walls") {
        const auto v = node.value_exact<std::int64_t>();
        if (!node.is_integer() || !v || *v < 0 || *v > 1000) return bad(ctx, node, key, "must be an integer from 0 to 1000");
        p.max_walls = static_cast<int>(*v);
        return Done{};
      }
      if (key == "tx_offsets_db") offsets = &node;
      else if (key == "tx_offset_sigma_db") sigma = &node;
      else if (key == "tx_offset_seed") seed = &node;
      else return Error{where(ctx, node, key) + "unknown key (known: " + kSignalKeys + ")"};
      return Done{};
    };
    const Status applied = apply();
    if (!applied) return applied.error();
  }
  if (!ctx.together) {
    // One setting of several: its own range now, how it fits the others once all are in.
    if (seed != nullptr && !(seed->is_integer() && seed->value_exact<std::int64_t>().value_or(-1) >= 0))
      return bad(ctx, *seed, "tx_offset_seed", "must be an integer >= 0");
    double sigma_db = 0;
    if (sigma != nullptr)
      if (Status s = number(ctx, *sigma, "tx_offset_sigma_db", 0, 30, false, sigma_db); !s) return s.error();
    sigma = nullptr;
    seed = nullptr;
    if (offsets == nullptr) return p;
  }
  if (sigma != nullptr) {
    double sigma_db = 0;
    if (Status s = number(ctx, *sigma, "tx_offset_sigma_db", 0, 30, false, sigma_db); !s) return s.error();
    std::uint64_t sd = 1;
    if (seed != nullptr) {
      const auto v = seed->value_exact<std::int64_t>();
      if (!seed->is_integer() || !v || *v < 0) {
        return bad(ctx, *seed, "tx_offset_seed", "must be an integer >= 0");
      }
      sd = static_cast<std::uint64_t>(*v);
    }
    draw_tx_offsets(p, sigma_db, sd);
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
      if (Status s = number(ctx, (*arr)[i], key, -30, 30, false, p.tx_offset_db[i]); !s) return s.error();
    }
  }
  if (ctx.together && !(p.cutoff_dbm < p.max_dbm)) {
    // Named at the key this table gave (cutoff_dbm's line if both): the other may be a preset's.
    std::ostringstream msg;
    msg << "signal.cutoff_dbm (" << p.cutoff_dbm << ") must be below signal.max_dbm (" << p.max_dbm << ")";
    const toml::node* given = cutoff != nullptr ? cutoff : max;
    return Error{(given != nullptr ? at(ctx, *given) : std::string(ctx.source) + ": ") + msg.str()};
  }
  if (const std::string why = ctx.audible ? inaudible(p) : std::string(); !why.empty()) {
    // Named at the line that set one of the values compared, cutoff_dbm's first.
    const toml::node* given = cutoff;
    for (const char* key : {"p_d0_dbm", "tx_offsets_db", "tx_offset_sigma_db"})
      if (given == nullptr) given = t.get(key);
    return Error{(given != nullptr ? at(ctx, *given) : std::string(ctx.source) + ": ") + why};
  }
  return p;
}

Result<SignalParams> parse_document(std::string_view text, const Ctx& ctx, const SignalParams& base,
                                    bool whole_is_signal) {
  // toml++ behind common/toml.hpp: inputs that trip toml++ 3.3's own checks are errors there.
  auto parsed = parse_toml(text, ctx.source, ctx.with_position);
  if (!parsed) return parsed.error();
  const toml::table& doc = parsed.value();
  if (whole_is_signal) return apply_table(doc, ctx, base);
  const toml::node* sig = doc.get("signal");
  if (sig == nullptr) return Error{std::string(ctx.source) + ": no [signal] table"};
  if (!sig->is_table()) return Error{std::string(ctx.source) + ": signal: must be a table ([signal])"};
  return apply_table(*sig->as_table(), ctx, base);
}

}  // namespace

std::string inaudible(const SignalParams& p) {
  double loudest = p.tx_offset_db[0];
  for (double t : p.tx_offset_db) loudest = std::max(loudest, t);
  if (p.p_d0_dbm + loudest > p.cutoff_dbm) return "";
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "p_d0_dbm %g dBm (the signal at d0_m = %g m%s) is not above cutoff_dbm %g dBm: no robot could ever hear "
                "another; raise p_d0_dbm or lower cutoff_dbm",
                p.p_d0_dbm, p.d0_m, loudest != 0.0 ? ", plus the largest tx offset" : "", p.cutoff_dbm);
  return buf;
}

Result<SignalParams> parse_signal_params(std::string_view toml_text, std::string_view source_name,
                                         const SignalParams& base) {
  return parse_document(toml_text, Ctx{source_name, true}, base, false);
}

Result<SignalParams> load_signal_params(const std::string& path, const SignalParams& base, bool audible) {
  // A parameter file is a few hundred bytes; 1 MiB refuses a wrong file (or /dev/zero) at once.
  const auto bytes = read_file(path, std::size_t{1} << 20);
  if (!bytes) return Error{bytes.error().message + " (signal parameter file)"};
  const std::vector<std::uint8_t>& b = bytes.value();
  Ctx ctx{path, true};
  ctx.audible = audible;
  return parse_document(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()), ctx, base, false);
}

namespace {

// One "key=value" setting as a TOML line ("key = value"), or an Error naming it.
Result<std::pair<std::string, std::string>> setting_line(std::string_view setting) {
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
  return std::pair{key, key + " = " + value + "\n"};
}

}  // namespace

Result<SignalParams> apply_signal_setting(std::string_view setting, const SignalParams& base) {
  const std::vector<std::string> one{std::string(setting)};
  return apply_signal_settings_together(one, base);
}

Result<SignalParams> apply_signal_settings_together(std::span<const std::string> settings, const SignalParams& base) {
  // Each setting alone first, for its syntax and its own range (named by the setting); a key
  // given again replaces its earlier value.
  std::vector<std::pair<std::string, std::string>> lines;  // (key, TOML line), a key once
  std::vector<std::string> names;                          // "--signal GIVEN", one a line
  for (const std::string& setting : settings) {
    auto line = setting_line(setting);
    if (!line) return line.error();
    const std::string name = "--signal " + setting;
    Ctx alone{name, false};
    alone.together = false;
    if (auto r = parse_document(line.value().second, alone, base, true); !r) return r.error();
    for (std::size_t i = 0; i < lines.size(); ++i)
      if (lines[i].first == line.value().first) {
        lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i));
        names.erase(names.begin() + static_cast<std::ptrdiff_t>(i));
        break;
      }
    lines.push_back(std::move(line.value()));
    names.push_back(name);
  }
  // Then all of them as one table, as a file's [signal] is: the checks that tie keys see every
  // key given, in whatever order, and name the setting at fault.
  std::string doc;
  for (const auto& l : lines) doc += l.second;
  Ctx all{"--signal", true};
  all.settings = names;
  return parse_document(doc, all, base, true);
}

}  // namespace commap::hal::fake
