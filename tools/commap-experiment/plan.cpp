// commap-experiment plan: the grid's missions as commap-sim command lines (jobs.txt) and the
// table that says what each line is (plan.tsv, read by report).
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <system_error>

#include "common/file_io.hpp"
#include "tools/commap-experiment/experiment.hpp"
#include "tools/commap-experiment/grid.hpp"
#include "tools/lib/cli.hpp"

namespace commap::experiment {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_./@=:,+-%") == std::string::npos;
  if (plain) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> split_command(const std::string& line) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false, quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '\'') quoted = false;
      else w += c;
    } else if (c == '\'') {
      quoted = in_word = true;
    } else if (c == '\\' && i + 1 < line.size()) {
      w += line[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t') {
      if (in_word) words.push_back(w);
      w.clear();
      in_word = false;
    } else {
      w += c;
      in_word = true;
    }
  }
  if (quoted) return {};
  if (in_word) words.push_back(w);
  return words;
}

namespace {

std::string exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

std::string minutes_text(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", m);
  return buf;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

}  // namespace

int run_plan(const std::string& grid_name, const std::string& jobs_path, const std::string& dir_arg, const std::string& sim_arg,
             bool check) {
  auto grid = load_grid(grid_name);
  if (!grid) {
    std::fprintf(stderr, "commap-experiment plan: %s\n", grid.error().message.c_str());
    // A name that is neither built in nor a .toml file is a bad value, as every other unknown
    // name (--strategy, --env) is: usage (the Error's kind). A grid file that is wrong is bad input.
    return tools::exit_status(grid.error());
  }
  // load_grid refused a grid whose missions clash, and the built-in grids have none; checked
  // before anything is created all the same.
  const auto expanded = expand(grid.value());
  if (!expanded) {
    std::fprintf(stderr, "commap-experiment plan: %s\n", expanded.error().message.c_str());
    return tools::exit_status(expanded.error());
  }
  if (const auto in = tools::overwritten_input(jobs_path, {grid_name})) {
    std::fprintf(stderr, "commap-experiment plan: -o %s: is the grid file %s; refusing to overwrite it\n", jobs_path.c_str(), in->c_str());
    return tools::kExitBadInput;
  }
  std::error_code ec;
  // Beside the job file, and through a symbolic link beside the file it names.
  fs::path dir_in = dir_arg.empty() ? fs::path(sibling_anchor(jobs_path)).parent_path() : fs::path(dir_arg);
  if (dir_in.empty()) dir_in = ".";
  fs::path dir = fs::absolute(dir_in, ec).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();  // "/x/y/" -> "/x/y"
  const std::string sim = fs::absolute(sim_arg.empty() ? fs::path(exe_dir()) / "commap-sim" : fs::path(sim_arg), ec).lexically_normal().string();
  if (::access(sim.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "commap-experiment plan: %s: no commap-sim there (build it: make build/commap-sim, or give --sim)\n", sim.c_str());
    return tools::kExitBadInput;
  }
  // A folder passes access(X_OK) too, and every mission then failed.
  if (!fs::is_regular_file(sim, ec)) {
    std::fprintf(stderr, "commap-experiment plan: --sim %s: is not a program file (give the commap-sim binary itself)\n",
                 sim.c_str());
    return tools::kExitBadInput;
  }
  // The job file in place of plan.tsv: report then read commands as the plan.
  const fs::path plan_path = dir / kPlanFile;
  if ((fs::path(jobs_path).filename() == kPlanFile && fs::absolute(jobs_path, ec).lexically_normal() == plan_path) ||
      same_file(jobs_path, plan_path.string())) {
    std::fprintf(stderr,
                 "commap-experiment plan: -o %s: is the experiment's own %s, which plan writes beside the job file; "
                 "name the job file otherwise (e.g. jobs.txt)\n",
                 jobs_path.c_str(), plan_path.c_str());
    return tools::kExitBadInput;
  }
  const Grid& g = grid.value();
  const std::vector<Job>& jobs = expanded.value();
  // A mission's command line but its --out and --quiet.
  const auto mission_args = [&](const Job& j) {
    std::vector<std::string> args = {sim, "--env", j.env, "--robots", std::to_string(j.robots), "--strategy", j.strategy};
    const std::vector<std::string> strategy_flags = strategy_flags_of(g, j.strategy, j.variant);
    args.insert(args.end(), strategy_flags.begin(), strategy_flags.end());
    args.insert(args.end(), {"--minutes", minutes_text(j.minutes), "--seed", std::to_string(j.seed)});
    const std::vector<std::string> grid_flags = grid_flags_of(g, j.strategy, j.variant);
    args.insert(args.end(), grid_flags.begin(), grid_flags.end());
    args.insert(args.end(), j.variant.begin(), j.variant.end());
    return args;
  };
  // Every distinct mission (seeds aside) checked by commap-sim itself before anything is
  // written: a team size its strategy cannot take (PM with 3 robots) or a flag it does not
  // know made every such mission of `run` fail, each with exit 2, after the plan said nothing.
  std::set<std::string> checked;
  for (const Job& j : jobs) {
    if (!check) break;
    std::vector<std::string> args = mission_args(j);
    std::string key;
    for (std::size_t a = 0; a < args.size(); ++a) {
      if (args[a] == "--seed" && a + 1 < args.size()) { ++a; continue; }
      key += (key.empty() ? "" : " ") + shell_quote(args[a]);
    }
    if (!checked.insert(key).second) continue;
    std::string line;
    for (const std::string& a : args) line += (line.empty() ? "" : " ") + shell_quote(a);
    std::FILE* p = ::popen((line + " --check --quiet 2>&1").c_str(), "r");
    if (p == nullptr) {
      std::fprintf(stderr, "commap-experiment plan: cannot run %s: %s\n", sim.c_str(), errno_text(errno).c_str());
      return tools::kExitBadInput;
    }
    std::string said;
    char buf[512];
    for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, p)) > 0;)
      if (said.size() < 4096) said.append(buf, got);
    const int st = ::pclose(p);
    if (st != 0) {
      while (!said.empty() && said.back() == '\n') said.pop_back();
      std::fprintf(stderr,
                   "commap-experiment plan: mission %s cannot run (commap-sim --check: %s); nothing was planned "
                   "(--no-check plans it all the same)\n",
                   j.name.c_str(), said.empty() ? "failed" : said.c_str());
      const int code = WIFEXITED(st) ? WEXITSTATUS(st) : tools::kExitBadInput;
      return code == tools::kExitUsage ? tools::kExitUsage : tools::kExitBadInput;
    }
  }
  fs::create_directories(dir / kRunsDir, ec);
  if (ec) {
    std::fprintf(stderr, "commap-experiment plan: %s: cannot create the folder: %s\n", (dir / kRunsDir).c_str(), ec.message().c_str());
    return tools::kExitBadInput;
  }
  if (const fs::path at = fs::path(sibling_anchor(jobs_path)).parent_path(); !at.empty()) fs::create_directories(at, ec);

  std::string lines;
  std::string table = "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n";
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    std::vector<std::string> args = mission_args(j);
    args.insert(args.end(), {"--out", (dir / kRunsDir / j.name).string(), "--quiet"});
    std::string line;
    for (const std::string& a : args) line += (line.empty() ? "" : " ") + shell_quote(a);
    lines += line + "\n";
    table += std::to_string(i + 1) + "\t" + j.name + "\t" + j.env + "\t" + std::to_string(j.robots) + "\t" + j.strategy + "\t" +
             std::to_string(j.seed) + "\t" + minutes_text(j.minutes) + "\t" + join(j.variant, " ") + "\t" + (j.in_grid ? "1" : "0") +
             "\t" + join(j.rows, ";") + "\n";
  }
  // Another plan's results in runs/: run would count its finished missions as this plan's ("all
  // missions done") and report them as the new grid. The same plan again is fine (run resumes).
  if (fs::exists(plan_path, ec)) {
    const auto old = read_file(plan_path.string(), std::size_t{64} << 20);
    const bool same = old && std::string(old.value().begin(), old.value().end()) == table;
    const bool has_runs = fs::exists(dir / kRunsDir, ec) && !fs::is_empty(dir / kRunsDir, ec);
    if (!same && has_runs) {
      std::fprintf(stderr,
                   "commap-experiment plan: %s holds the missions of another plan (its %s differs from this grid's): "
                   "plan into a new --dir, or remove %s and %s first\n",
                   dir.c_str(), plan_path.c_str(), (dir / kRunsDir).c_str(), plan_path.c_str());
      return tools::kExitBadInput;
    }
  }
  if (Status s = write_file_atomic((dir / kPlanFile).string(), {reinterpret_cast<const std::uint8_t*>(table.data()), table.size()}); !s) {
    std::fprintf(stderr, "commap-experiment plan: %s\n", s.error().message.c_str());
    return tools::kExitBadInput;
  }
  if (Status s = write_file_atomic(jobs_path, {reinterpret_cast<const std::uint8_t*>(lines.data()), lines.size()}); !s) {
    std::fprintf(stderr, "commap-experiment plan: %s\n", s.error().message.c_str());
    return tools::kExitBadInput;
  }
  std::size_t cells = 0, extra = 0;
  for (const Job& j : jobs) (j.in_grid ? cells : extra)++;
  // Not into the job file when that is standard output (plan -o - | run -).
  std::FILE* report = tools::report_stream({jobs_path});
  auto pl = [](std::size_t n) { return tools::plural(static_cast<long long>(n)); };
  std::fprintf(report, "plan: grid %s: %zu mission%s (%zu env%s x %zu team size%s x %zu strateg%s x %zu seed%s, %g min each",
               g.name.c_str(), jobs.size(), pl(jobs.size()), g.envs.size(), pl(g.envs.size()), g.robots.size(),
               pl(g.robots.size()), g.strategies.size(), g.strategies.size() == 1 ? "y" : "ies", g.seeds.size(),
               pl(g.seeds.size()), g.minutes);
  if (g.robustness) std::fprintf(report, "; %zu more for %zu robustness row%s", extra, g.rows.size(), pl(g.rows.size()));
  std::fprintf(report, ")\n  %s (one commap-sim command per line), %s, outputs in %s/\n", jobs_path.c_str(), (dir / kPlanFile).c_str(),
               (dir / kRunsDir).c_str());
  std::fprintf(report, "  run: commap-experiment run %s   or: sbatch --array=1-%zu tools/slurm/commap-array.sbatch %s\n", jobs_path.c_str(),
               jobs.size(), jobs_path.c_str());
  return tools::kExitOk;
}

}  // namespace commap::experiment
