// The built-in grids, the TOML grid reader and the expansion into missions (grid.hpp).
#include "tools/commap-experiment/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <string_view>

#include "common/file_io.hpp"
#include "common/toml.hpp"
#include "planning/environments.hpp"
#include "tools/commap-sim/options.hpp"

namespace commap::experiment {

namespace {

constexpr std::size_t kMaxGridFileBytes = 1 << 20;
constexpr std::size_t kMaxJobs = 100000;  // a grid larger than this is a typo, not a plan

std::string at(const std::string& path, const toml::node& n) {
  return path + ":" + std::to_string(n.source().begin.line) + ":" + std::to_string(n.source().begin.column);
}

bool valid_strategy_name(const std::string& s) {
  return !s.empty() && s.size() <= 32 &&
         std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-'; }) &&
         s[0] != '-';
}

// What commap-sim's --env takes: a name of planning/environments.hpp or a map .yaml. Anything
// else would plan missions that all fail at run time.
bool valid_env(const std::string& s) {
  for (const char* name : {"office", "cluttered", "willow", "grass"})
    if (s == name) return true;
  return s.size() > 5 && s.compare(s.size() - 5, 5, ".yaml") == 0;
}
std::string env_refusal(const std::string& k, const std::string& x) {
  return "'" + k + "': '" + x + "' is neither an environment name (" + planning::kEnvironmentNames + ") nor a map .yaml";
}

// A number as a person writes it: 1e+308, not 300 digits.
std::string shown(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// Printable ASCII without line ends: a value that goes onto one line of jobs.txt.
bool one_line(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
}

class Reader {
 public:
  Reader(std::string path, Grid& g) : path_(std::move(path)), g_(g) {}

  Status read(const toml::table& t) {
    for (auto&& [key, node] : t) {
      const std::string k(key.str());
      Status s = Done{};
      if (k == "name") s = string(node, k, g_.name);
      else if (k == "minutes") s = minutes(node);
      else if (k == "seeds") s = seeds(node);
      else if (k == "runs") s = runs(node);
      else if (k == "envs") s = strings(node, k, g_.envs, false);
      else if (k == "robots") s = robots(node, k, g_.robots);
      else if (k == "strategies") s = strings(node, k, g_.strategies, true);
      else if (k == "flags") s = flag_list(node, k, g_.flags);
      else if (k == "strategy_flags") s = strategy_flags(node);
      else if (k == "robustness") s = robustness(node);
      else
        s = Error{at(path_, node) + ": unknown key '" + k +
                  "' (known: name, minutes, seeds, runs, envs, robots, strategies, flags, strategy_flags, robustness)"};
      if (!s) return s;
    }
    if (t.contains("seeds") && t.contains("runs")) return Error{path_ + ": both 'seeds' and 'runs': give one"};
    for (const char* k : {"envs", "robots", "strategies"})
      if (!t.contains(k)) return Error{path_ + ": missing key '" + k + "'"};
    if (!t.contains("seeds") && !t.contains("runs")) return Error{path_ + ": missing key 'seeds' (or 'runs')"};
    for (const auto& [s, f] : g_.strategy_flags)
      if (std::find(g_.strategies.begin(), g_.strategies.end(), s) == g_.strategies.end())
        return Error{path_ + ": strategy_flags." + s + ": '" + s + "' is not one of the grid's strategies"};
    return Done{};
  }

 private:
  Status string(const toml::node& n, const std::string& k, std::string& out) {
    const auto* v = n.as_string();
    if (v == nullptr) return Error{at(path_, n) + ": '" + k + "' must be a string"};
    out = v->get();
    if (out.empty() || !one_line(out)) return Error{at(path_, n) + ": '" + k + "' must be a non-empty line of printable text"};
    return Done{};
  }
  Status minutes(const toml::node& n) {
    double m = 0;
    if (const auto* i = n.as_integer()) m = static_cast<double>(i->get());
    else if (const auto* f = n.as_floating_point()) m = f->get();
    else return Error{at(path_, n) + ": 'minutes' must be a number"};
    // commap-sim's own bounds: a grid of missions it refuses would fail each mission with exit 2.
    if (!(m >= sim::kMinMinutes && m <= sim::kMaxMinutes))
      return Error{at(path_, n) + ": 'minutes' must be in [" + shown(sim::kMinMinutes) + ", " + shown(sim::kMaxMinutes) +
                   "] (commap-sim's range), got " + shown(m)};
    g_.minutes = m;
    return Done{};
  }
  const toml::array* array(const toml::node& n, const std::string& k, Status& s) {
    const auto* a = n.as_array();
    if (a == nullptr) s = Error{at(path_, n) + ": '" + k + "' must be an array"};
    else if (a->empty()) s = Error{at(path_, n) + ": '" + k + "' is empty"};
    return a;
  }
  Status seeds(const toml::node& n) {
    Status s = Done{};
    const auto* a = array(n, "seeds", s);
    if (!s) return s;
    for (const auto& e : *a) {
      const auto* i = e.as_integer();
      if (i == nullptr || i->get() < 0) return Error{at(path_, e) + ": 'seeds' must hold unsigned integers"};
      const auto v = static_cast<std::uint64_t>(i->get());
      if (std::find(g_.seeds.begin(), g_.seeds.end(), v) != g_.seeds.end())
        return Error{at(path_, e) + ": 'seeds' lists " + std::to_string(v) + " twice"};
      g_.seeds.push_back(v);
    }
    return Done{};
  }
  Status runs(const toml::node& n) {
    const auto* i = n.as_integer();
    if (i == nullptr || i->get() < 1 || i->get() > 10000) return Error{at(path_, n) + ": 'runs' must be an integer in [1, 10000] (seeds 1..runs)"};
    for (std::int64_t s = 1; s <= i->get(); ++s) g_.seeds.push_back(static_cast<std::uint64_t>(s));
    return Done{};
  }
  Status strings(const toml::node& n, const std::string& k, std::vector<std::string>& out, bool strategy) {
    Status s = Done{};
    const auto* a = array(n, k, s);
    if (!s) return s;
    for (const auto& e : *a) {
      const auto* v = e.as_string();
      if (v == nullptr) return Error{at(path_, e) + ": '" + k + "' must hold strings"};
      const std::string x = v->get();
      if (strategy ? !valid_strategy_name(x) : (x.empty() || !one_line(x)))
        return Error{at(path_, e) + ": '" + k + "': bad value '" + x + "'" +
                     (strategy ? " (a strategy name: lower-case letters, digits, _ and -)" : " (a non-empty line of printable text)")};
      if (k == "envs" && !valid_env(x)) return Error{at(path_, e) + ": " + env_refusal(k, x)};
      if (std::find(out.begin(), out.end(), x) != out.end()) return Error{at(path_, e) + ": '" + k + "' lists '" + x + "' twice"};
      out.push_back(x);
    }
    return Done{};
  }
  Status robot_count(const toml::node& e, const std::string& k, int& out) {
    const auto* i = e.as_integer();
    if (i == nullptr || i->get() < 1 || i->get() > 8) return Error{at(path_, e) + ": '" + k + "' must be robot counts in [1, 8]"};
    out = static_cast<int>(i->get());
    return Done{};
  }
  Status robots(const toml::node& n, const std::string& k, std::vector<int>& out) {
    Status s = Done{};
    const auto* a = array(n, k, s);
    if (!s) return s;
    for (const auto& e : *a) {
      int r = 0;
      if (Status rs = robot_count(e, k, r); !rs) return rs;
      if (std::find(out.begin(), out.end(), r) != out.end()) return Error{at(path_, e) + ": '" + k + "' lists " + std::to_string(r) + " twice"};
      out.push_back(r);
    }
    return Done{};
  }
  Status flag_list(const toml::node& n, const std::string& k, std::vector<std::string>& out) {
    const auto* a = n.as_array();
    if (a == nullptr) return Error{at(path_, n) + ": '" + k + "' must be an array of strings (commap-sim arguments)"};
    const std::size_t first = out.size();
    for (const auto& e : *a) {
      const auto* v = e.as_string();
      if (v == nullptr || v->get().empty() || !one_line(v->get()))
        return Error{at(path_, e) + ": '" + k + "' must hold non-empty strings of printable text"};
      const std::string f = v->get();
      const std::string name = option_name(f);
      if (name == "--out" || name == "--seed" || name == "--env" || name == "--robots" || name == "--strategy" || name == "--minutes")
        return Error{at(path_, e) + ": '" + k + "' may not set " + name + " (the grid sets it for each mission)"};
      // commap-sim's options are all long ones; "-q" or "--" would fail every mission at run time.
      const bool short_option = f.size() >= 2 && f[0] == '-' && name.empty() && !(f[1] >= '0' && f[1] <= '9') && f[1] != '.';
      if (short_option)
        return Error{at(path_, e) + ": '" + k + "': '" + f + "' is not a commap-sim option (they are long options: --name value)"};
      if (name.empty() && out.size() == first)
        return Error{at(path_, e) + ": '" + k + "' must start with an option (--name), got '" + f + "'"};
      if (!name.empty() && name != "--signal" && name != "--kill")  // commap-sim's repeatable options
        for (const std::string& o : out)
          if (option_name(o) == name)
            return Error{at(path_, e) + ": '" + k + "' gives " + name + " twice (commap-sim takes it once)"};
      out.push_back(f);
    }
    return Done{};
  }
  Status strategy_flags(const toml::node& n) {
    const auto* t = n.as_table();
    if (t == nullptr) return Error{at(path_, n) + ": 'strategy_flags' must be a table (strategy = [\"--flag\", \"value\"])"};
    for (auto&& [key, node] : *t) {
      const std::string s(key.str());
      if (Status r = flag_list(node, "strategy_flags." + s, g_.strategy_flags[s]); !r) return r;
    }
    return Done{};
  }
  Status robustness(const toml::node& n) {
    const auto* t = n.as_table();
    if (t == nullptr) return Error{at(path_, n) + ": 'robustness' must be a table"};
    g_.robustness = true;
    for (auto&& [key, node] : *t) {
      const std::string k(key.str());
      Status s = Done{};
      if (k == "env") {
        s = string(node, "robustness.env", g_.base_env);
        if (s && !valid_env(g_.base_env)) s = Error{at(path_, node) + ": " + env_refusal("robustness.env", g_.base_env)};
      }
      else if (k == "robots") s = robot_count(node, "robustness.robots", g_.base_robots);
      else if (k == "strategy") {
        s = string(node, "robustness.strategy", g_.base_strategy);
        if (s && !valid_strategy_name(g_.base_strategy)) s = Error{at(path_, node) + ": 'robustness.strategy': bad name '" + g_.base_strategy + "'"};
      } else if (k == "rows") s = rows(node);
      else s = Error{at(path_, node) + ": unknown key 'robustness." + k + "' (known: env, robots, strategy, rows)"};
      if (!s) return s;
    }
    for (const char* k : {"env", "robots", "strategy", "rows"})
      if (!t->contains(k)) return Error{at(path_, n) + ": 'robustness' is missing '" + k + "'"};
    return Done{};
  }
  Status rows(const toml::node& n) {
    const auto* a = n.as_array();
    if (a == nullptr || a->empty()) return Error{at(path_, n) + ": 'robustness.rows' must be a non-empty array of tables"};
    for (const auto& e : *a) {
      const auto* t = e.as_table();
      if (t == nullptr) return Error{at(path_, e) + ": 'robustness.rows' must hold tables {name, env, flags}"};
      RobustnessRow r;
      for (auto&& [key, node] : *t) {
        const std::string k(key.str());
        Status s = Done{};
        if (k == "name") s = string(node, "robustness.rows.name", r.name);
        else if (k == "env") {
          s = string(node, "robustness.rows.env", r.env);
          if (s && !valid_env(r.env)) s = Error{at(path_, node) + ": " + env_refusal("robustness.rows.env", r.env)};
        }
        else if (k == "flags") s = flag_list(node, "robustness.rows.flags", r.flags);
        else s = Error{at(path_, node) + ": unknown key 'robustness.rows." + k + "' (known: name, env, flags)"};
        if (!s) return s;
      }
      if (r.name.empty()) return Error{at(path_, e) + ": a robustness row has no 'name'"};
      if (r.name == "baseline") return Error{at(path_, e) + ": 'baseline' is the base cell's own row; name the row otherwise"};
      if (r.env.empty() && r.flags.empty()) return Error{at(path_, e) + ": robustness row '" + r.name + "' changes nothing (give env or flags)"};
      for (const auto& o : g_.rows)
        if (o.name == r.name) return Error{at(path_, e) + ": two robustness rows are named '" + r.name + "'"};
      g_.rows.push_back(std::move(r));
    }
    return Done{};
  }

  std::string path_;
  Grid& g_;
};

Grid seed_grid() {
  Grid g;
  g.name = "seed";
  g.minutes = 30;
  g.seeds = {1, 2, 3, 4, 5};
  g.envs = {"office", "cluttered"};
  g.robots = {2, 4, 6};
  g.strategies = {"pm", "rm", "rand"};
  // Section IV: "our GPs have a constant mean function". commap's default, the map-aware mean,
  // has the simulated signal's own form and scores near 0.1 dB whatever the robots do, which
  // would hide the strategies' differences the seed measures; it is a robustness row.
  g.flags = {"--mean", "constant"};
  g.robustness = true;
  g.base_env = "office";
  g.base_robots = 4;
  g.base_strategy = "pm";
  g.rows = {{"loss 10 %", "", {"--loss", "0.1"}},
            {"loss 30 %", "", {"--loss", "0.3"}},
            {"robot 1 dead at 10 min", "", {"--kill", "1@10"}},
            {"signal 20m", "", {"--signal", "20m"}},
            {"signal realistic", "", {"--signal", "realistic"}},
            {"map: cluttered", "cluttered", {}},
            {"mean: map-aware (commap's default)", "", {"--mean", "map"}}};
  return g;
}

Grid small_grid() {
  Grid g;
  g.name = "small";
  g.minutes = 5;
  g.seeds = {1, 2};
  g.envs = {"office"};
  g.robots = {2};
  g.strategies = {"pm", "rand"};
  return g;
}

std::string tag(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '@' || c == '=') ? c : '_';
  return out;
}

std::string env_tag(const std::string& env) {
  // A map file: its name without .yaml (planning/envs/office.yaml -> office).
  std::string e = env;
  if (e.size() > 5 && e.compare(e.size() - 5, 5, ".yaml") == 0) {
    e = e.substr(0, e.size() - 5);
    if (const auto slash = e.rfind('/'); slash != std::string::npos) e = e.substr(slash + 1);
  }
  return tag(e);
}

}  // namespace

std::string option_name(const std::string& w) {
  if (w.size() <= 2 || w[0] != '-' || w[1] != '-') return "";
  return w.substr(0, w.find('='));
}

std::vector<std::string> flags_without(const std::vector<std::string>& grid_flags, const std::vector<std::string>& variant) {
  std::vector<std::string> names;
  for (const std::string& w : variant)
    if (const std::string n = option_name(w); !n.empty()) names.push_back(n);
  std::vector<std::string> out;
  bool dropping = false;
  for (const std::string& w : grid_flags) {
    if (const std::string n = option_name(w); !n.empty()) dropping = std::find(names.begin(), names.end(), n) != names.end();
    if (!dropping) out.push_back(w);
  }
  return out;
}

std::vector<std::string> strategy_flags_of(const Grid& grid, const std::string& strategy, const std::vector<std::string>& variant) {
  const auto it = grid.strategy_flags.find(strategy);
  return it == grid.strategy_flags.end() ? std::vector<std::string>{} : flags_without(it->second, variant);
}

std::vector<std::string> grid_flags_of(const Grid& grid, const std::string& strategy, const std::vector<std::string>& variant) {
  const auto it = grid.strategy_flags.find(strategy);
  return flags_without(it == grid.strategy_flags.end() ? grid.flags : flags_without(grid.flags, it->second), variant);
}

namespace {

// A mission's flags as commap-sim sees them: one group per option (--mean=map as --mean map),
// ordered by name (a repeatable option's groups keep their order).
std::vector<std::vector<std::string>> option_groups(const std::vector<std::string>& flags) {
  std::vector<std::vector<std::string>> groups;
  for (const std::string& w : flags) {
    const std::string n = option_name(w);
    if (!n.empty() || groups.empty()) groups.emplace_back();
    if (!n.empty() && n.size() < w.size()) {
      groups.back().push_back(n);
      groups.back().push_back(w.substr(n.size() + 1));
    } else {
      groups.back().push_back(w);
    }
  }
  std::stable_sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return groups;
}

std::vector<std::string> all_flags(const Grid& g, const std::vector<std::string>& variant) {
  std::vector<std::string> f = strategy_flags_of(g, g.base_strategy, variant);
  const std::vector<std::string> gf = grid_flags_of(g, g.base_strategy, variant);
  f.insert(f.end(), gf.begin(), gf.end());
  f.insert(f.end(), variant.begin(), variant.end());
  return f;
}

}  // namespace

std::string variant_tag(const std::vector<std::string>& flags) {
  std::string out;
  for (const std::string& f : flags) {
    std::string_view v = f;
    while (!v.empty() && v.front() == '-') v.remove_prefix(1);
    if (v.empty()) continue;
    const bool is_flag = f.size() > 1 && f[0] == '-' && !(f[1] >= '0' && f[1] <= '9') && f[1] != '.';
    if (!out.empty()) out += is_flag ? "-" : "";
    out += tag(std::string(v));
  }
  return out;
}

Result<Grid> builtin_grid(const std::string& name) {
  if (name == "seed") return seed_grid();
  if (name == "small") return small_grid();
  // The name is --grid's, an argument: bad usage, as an unknown --strategy or --env.
  return Error{"--grid '" + name + "': unknown grid (built-in grids: seed, small; or a FILE.toml)", Error::Kind::kUsage};
}

Result<Grid> grid_from_toml(const std::string& path) {
  auto bytes = read_file(path, kMaxGridFileBytes);
  if (!bytes) return bytes.error();
  const std::string text(bytes.value().begin(), bytes.value().end());
  auto parsed = parse_toml(text, path);
  if (!parsed) return parsed.error();
  Grid g;
  g.name = path;
  if (const auto slash = g.name.rfind('/'); slash != std::string::npos) g.name = g.name.substr(slash + 1);
  Reader r(path, g);
  if (Status s = r.read(parsed.value()); !s) return s.error();
  if (g.robustness && g.base_env.empty()) return Error{path + ": robustness: missing env"};
  // A row whose flags only repeat the grid's (--mean constant in a grid of --mean constant) is
  // the baseline again under another folder: the same missions run twice, a "cost" of noise.
  for (const RobustnessRow& row : g.rows)
    if ((row.env.empty() || row.env == g.base_env) && option_groups(all_flags(g, row.flags)) == option_groups(all_flags(g, {})))
      return Error{path + ": robustness row '" + row.name + "' changes nothing: " +
                   (row.flags.empty() ? "its env is the baseline's" : "its flags are the grid's own") + " (give a different env or flags)"};
  std::size_t n = g.envs.size() * g.robots.size() * g.strategies.size() * g.seeds.size();
  n += g.rows.size() * g.seeds.size();
  if (n > kMaxJobs) return Error{path + ": " + std::to_string(n) + " missions, more than the limit of " + std::to_string(kMaxJobs)};
  if (const auto jobs = expand(g); !jobs) return Error{path + ": " + jobs.error().message};
  return g;
}

Result<Grid> load_grid(const std::string& grid) {
  if (grid.size() > 5 && grid.compare(grid.size() - 5, 5, ".toml") == 0) return grid_from_toml(grid);
  return builtin_grid(grid);
}

Result<std::vector<Job>> expand(const Grid& grid) {
  std::vector<Job> jobs;
  std::string clash;  // the first, said once all are added
  std::map<std::string, std::size_t> by_name;
  auto add = [&](const std::string& env, int robots, const std::string& strategy, std::uint64_t seed,
                 const std::vector<std::string>& variant, const std::string& row, bool in_grid) {
    Job j;
    j.env = env;
    j.robots = robots;
    j.strategy = strategy;
    j.seed = seed;
    j.minutes = grid.minutes;
    j.variant = variant;
    const std::string v = variant_tag(variant);
    j.name = env_tag(env) + "-r" + std::to_string(robots) + "-" + strategy + (v.empty() ? "" : "-" + v) + "-s" + std::to_string(seed);
    if (const auto it = by_name.find(j.name); it != by_name.end()) {
      Job& o = jobs[it->second];
      // Two different missions under one folder name (maps/office.yaml and other/office.yaml;
      // flags that differ only in punctuation): the second would be dropped without a word.
      if ((o.env != env || o.variant != variant) && clash.empty())
        clash = "two different missions would share the folder runs/" + j.name + " (env '" + o.env + "' and '" + env +
                 "'" + (o.variant != variant ? ", with different flags" : "") + "); give the maps or flags names that differ";
      if (!row.empty() && std::find(o.rows.begin(), o.rows.end(), row) == o.rows.end()) o.rows.push_back(row);
      o.in_grid = o.in_grid || in_grid;
      return;
    }
    if (!row.empty()) j.rows.push_back(row);
    j.in_grid = in_grid;
    by_name.emplace(j.name, jobs.size());
    jobs.push_back(std::move(j));
  };
  // Seeds outermost: a run that stops half-way has every cell at a few seeds, not a few cells
  // at every seed.
  for (std::uint64_t seed : grid.seeds) {
    for (const std::string& env : grid.envs)
      for (int r : grid.robots)
        for (const std::string& s : grid.strategies) add(env, r, s, seed, {}, "", true);
    if (!grid.robustness) continue;
    add(grid.base_env, grid.base_robots, grid.base_strategy, seed, {}, "baseline", false);
    for (const RobustnessRow& row : grid.rows)
      add(row.env.empty() ? grid.base_env : row.env, grid.base_robots, grid.base_strategy, seed, row.flags, row.name, false);
  }
  if (!clash.empty()) return Error{clash};
  return jobs;
}

}  // namespace commap::experiment
