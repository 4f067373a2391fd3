// commap-experiment report: every mission of plan.tsv that has a metrics.csv, gathered into
// the seed's figures (RMSE and mean predictive std over mission time per environment and team
// size, mean and 95 % confidence band per strategy), a table of final values, one-way ANOVA
// between strategies at 5, 10, 20 and 30 minutes, the robustness rows' cost in final RMSE, and
// the wall times. Files: report.md (all of it to read), final.csv, anova.csv, robustness.csv,
// curves.csv, fig-<env>-r<N>.png.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "common/file_io.hpp"
#include "tools/commap-experiment/experiment.hpp"
#include "tools/commap-experiment/plot.hpp"
#include "tools/lib/cli.hpp"
#include "tools/lib/json.hpp"
#include "tools/lib/stats.hpp"

namespace commap::experiment {

namespace fs = std::filesystem;
using tools::Anova;
using tools::MeanCi;

namespace {

constexpr std::size_t kMaxPlanBytes = 64u << 20;
constexpr std::size_t kMaxMetricsBytes = 16u << 20;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// The seed's ANOVA times (minutes).
constexpr double kAnovaMinutes[] = {5, 10, 20, 30};

struct PlanRow {
  std::string name, env, strategy, variant;
  int robots = 0;
  std::string seed;
  double minutes = 0;
  bool grid = false;
  std::vector<std::string> rows;
};

struct Series {
  std::vector<double> t, rmse, std_db, readings, distance;
  // RMSE over the test pairs with a link (metrics.csv's rmse_link_db; NaN in files without it,
  // and in rows with no linked test pair).
  std::vector<double> rmse_link;
};

// What the tables and the ANOVA compare.
enum class Metric { kRmse, kStd, kRmseLink };
const char* metric_column(Metric m) {
  return m == Metric::kRmse ? "rmse_db" : m == Metric::kStd ? "mean_std_db" : "rmse_link_db";
}
const char* metric_title(Metric m) {
  return m == Metric::kRmse ? "RMSE" : m == Metric::kStd ? "mean std" : "RMSE linked";
}
const std::vector<double>& metric_values(const Series& s, Metric m) {
  return m == Metric::kRmse ? s.rmse : m == Metric::kStd ? s.std_db : s.rmse_link;
}

struct Run {
  PlanRow plan;
  Series s;
  double wall_s = kNan;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

Result<std::vector<PlanRow>> read_plan(const std::string& path) {
  auto bytes = read_file(path, kMaxPlanBytes);
  if (!bytes) return Error{bytes.error().message + " (an experiment folder has the plan.tsv that commap-experiment plan writes)"};
  std::stringstream in(std::string(bytes.value().begin(), bytes.value().end()));
  std::string line;
  if (!std::getline(in, line) || line != "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows")
    return Error{path + ":1: not a plan (its header is not that of commap-experiment plan)"};
  std::vector<PlanRow> rows;
  std::size_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    const auto f = split(line, '\t');
    const auto robots = tools::parse_u64(f.size() > 3 ? f[3] : "");
    const auto minutes = tools::parse_decimal(f.size() > 6 ? f[6] : "");
    if (f.size() != 10 || !robots || !minutes || f[1].empty() || f[1].find('/') != std::string::npos)
      return Error{path + ":" + std::to_string(n) + ": not a plan row (10 tab-separated fields: job, name, env, robots, ...)"};
    PlanRow r;
    r.name = f[1];
    r.env = f[2];
    r.robots = static_cast<int>(*robots);
    r.strategy = f[4];
    r.seed = f[5];
    r.minutes = *minutes;
    r.variant = f[7];
    r.grid = f[8] == "1";
    if (!f[9].empty()) r.rows = split(f[9], ';');
    rows.push_back(std::move(r));
  }
  if (rows.empty()) return Error{path + ": the plan has no missions"};
  return rows;
}

Result<Series> read_metrics(const std::string& path) {
  auto bytes = read_file(path, kMaxMetricsBytes);
  if (!bytes) return bytes.error();
  const std::string text(bytes.value().begin(), bytes.value().end());
  // commap-sim ends every row with a line end: a file that does not was cut (a full disk, a
  // copy stopped), and its last row may be a number cut short (12 of 123.4).
  if (!text.empty() && text.back() != '\n')
    return Error{path + ":" + std::to_string(std::count(text.begin(), text.end(), '\n') + 1) +
                 ": the last row has no line end: the file was cut mid-row"};
  std::stringstream in(text);
  std::string line;
  if (!std::getline(in, line)) return Error{path + ": empty"};
  // A metrics.csv saved by a spreadsheet starts with a UTF-8 byte order mark, which made t_s
  // unknown and the file "not commap-sim's metrics.csv"; the readings CSV reader skips it too.
  if (line.rfind("\xef\xbb\xbf", 0) == 0) line.erase(0, 3);
  const auto head = split(line, ',');
  // A column named twice is ambiguous (which one holds the numbers?): refused, not guessed.
  for (std::size_t i = 0; i < head.size(); ++i)
    for (std::size_t j = i + 1; j < head.size(); ++j)
      if (!head[i].empty() && head[i] == head[j])
        return Error{path + ":1: column " + head[i] + " appears twice in the header (columns " + std::to_string(i + 1) +
                     " and " + std::to_string(j + 1) + ")"};
  auto col = [&](const char* name) -> int {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    return -1;
  };
  const int ct = col("t_s"), cr = col("rmse_db"), cs = col("mean_std_db"), cn = col("readings"), cd = col("distance_m");
  const int cl = col("rmse_link_db");  // optional: metrics.csv files before it have none
  if (ct < 0 || cr < 0 || cs < 0 || cn < 0 || cd < 0)
    return Error{path + ":1: not commap-sim's metrics.csv (needs t_s, rmse_db, mean_std_db, readings, distance_m)"};
  Series s;
  std::size_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    const auto f = split(line, ',');
    std::optional<double> v[5];
    const int cols[5] = {ct, cr, cs, cn, cd};
    for (int i = 0; i < 5; ++i)
      v[i] = static_cast<std::size_t>(cols[i]) < f.size() ? tools::parse_decimal(f[static_cast<std::size_t>(cols[i])]) : std::nullopt;
    for (int i = 0; i < 5; ++i)
      if (!v[i]) return Error{path + ":" + std::to_string(n) + ": bad or missing number"};
    // None is near 1e9 (dB, seconds of a mission of at most 600 min, metres, readings): such a
    // row is garbage, and 1e308 would overflow the means. None is negative either: times and
    // counts, and an RMSE or a standard deviation (roots of means of squares).
    const char* names[5] = {"t_s", "rmse_db", "mean_std_db", "readings", "distance_m"};
    for (int i = 0; i < 5; ++i)
      if (!(*v[i] >= 0.0 && *v[i] <= 1e9))
        return Error{path + ":" + std::to_string(n) + ": " + names[i] + " " + f[static_cast<std::size_t>(cols[i])] +
                     " is outside 0..1e9"};
    if (!s.t.empty() && *v[0] <= s.t.back()) return Error{path + ":" + std::to_string(n) + ": t_s does not increase"};
    s.t.push_back(*v[0]);
    s.rmse.push_back(*v[1]);
    s.std_db.push_back(*v[2]);
    s.readings.push_back(*v[3]);
    s.distance.push_back(*v[4]);
    double link = kNan;
    if (cl >= 0) {
      if (static_cast<std::size_t>(cl) >= f.size())
        return Error{path + ":" + std::to_string(n) + ": the row has no rmse_link_db field (" + std::to_string(f.size()) +
                     " fields, the header names " + std::to_string(head.size()) + ")"};
      const std::string& cell = f[static_cast<std::size_t>(cl)];
      const auto x = tools::parse_decimal(cell);
      // An empty cell is what commap-sim writes for a row without a linked test pair (outputs.cpp);
      // "nan" is taken the same way.
      if (x && *x >= 0.0 && *x <= 1e9) link = *x;
      else if (!cell.empty() && cell != "nan") return Error{path + ":" + std::to_string(n) + ": rmse_link_db " + cell + " is not a number in 0..1e9"};
    }
    s.rmse_link.push_back(link);
    if (f.size() != head.size())
      return Error{path + ":" + std::to_string(n) + ": the row has " + std::to_string(f.size()) + " fields, the header names " +
                   std::to_string(head.size())};
  }
  if (s.t.empty()) return Error{path + ": no rows"};
  return s;
}

// The top-level "wall_s" of commap-sim's summary.json, or NaN (no file, not JSON, no number).
double summary_wall_s(const std::string& path) {
  auto bytes = read_file(path, 1 << 20);
  if (!bytes) return kNan;
  // parse(..., allow_exceptions = false): a bad file is a discarded value, not a throw.
  const tools::Json j = tools::Json::parse(bytes.value().begin(), bytes.value().end(), nullptr, false);
  if (!j.is_object()) return kNan;
  const auto it = j.find("wall_s");
  return it != j.end() && it->is_number() ? it->get<double>() : kNan;
}

// A series' value at time t (s): the row at t, or linear between the rows around it; none
// past the end.
std::optional<double> value_at(const Series& s, const std::vector<double>& v, double t) {
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (std::fabs(s.t[i] - t) < 1e-6) return v[i];
    if (s.t[i] > t) {
      if (i == 0) return std::nullopt;
      const double a = (t - s.t[i - 1]) / (s.t[i] - s.t[i - 1]);
      return v[i - 1] + a * (v[i] - v[i - 1]);
    }
  }
  return std::nullopt;
}

// `f` is always a literal at the call sites (one double conversion); -Wformat-nonliteral cannot see that.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
std::string fmt(double v, const char* f = "%.4f") {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
#pragma GCC diagnostic pop

std::string fmt_p(double p) {
  if (std::isnan(p)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, p < 1e-3 ? "%.3g" : "%.4f", p);
  return buf;
}

std::string env_file_tag(const std::string& env) {
  std::string e = env;
  if (e.size() > 5 && e.compare(e.size() - 5, 5, ".yaml") == 0) {
    e = e.substr(0, e.size() - 5);
    if (const auto slash = e.rfind('/'); slash != std::string::npos) e = e.substr(slash + 1);
  }
  for (char& c : e)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  return e;
}

struct Cell {  // one environment and team size of the grid
  std::string env;
  int robots = 0;
  std::vector<std::string> strategies;                 // in plan order
  std::map<std::string, std::vector<const Run*>> runs;  // per strategy
};

// The runs' final values (NaN ones left out: a linked RMSE a file does not have).
std::vector<double> finals(const std::vector<const Run*>& runs, Metric m) {
  std::vector<double> v;
  for (const Run* r : runs) {
    const double x = metric_values(r->s, m).back();
    if (!std::isnan(x)) v.push_back(x);
  }
  return v;
}
std::vector<double> finals(const std::vector<const Run*>& runs, bool rmse) {
  return finals(runs, rmse ? Metric::kRmse : Metric::kStd);
}

std::vector<double> at_time(const std::vector<const Run*>& runs, Metric m, double t) {
  std::vector<double> v;
  for (const Run* r : runs)
    if (auto x = value_at(r->s, metric_values(r->s, m), t); x && !std::isnan(*x)) v.push_back(*x);
  return v;
}
std::vector<double> at_time(const std::vector<const Run*>& runs, bool rmse, double t) {
  return at_time(runs, rmse ? Metric::kRmse : Metric::kStd, t);
}

}  // namespace

int run_report(const std::string& dir_arg, const std::string& out_arg) {
  const char* me = "commap-experiment report";
  const fs::path dir(dir_arg);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    // The job file (or any file) given for DIR was "no such folder", which it is not.
    const bool exists = fs::exists(dir, ec);
    std::fprintf(stderr, "%s: %s: %s\n", me, dir_arg.c_str(),
                 exists ? "is not a folder (give the experiment's folder, the one holding plan.tsv)" : "no such folder");
    return tools::kExitBadInput;
  }
  auto plan = read_plan((dir / kPlanFile).string());
  if (!plan) {
    std::fprintf(stderr, "%s: %s\n", me, plan.error().message.c_str());
    return tools::kExitBadInput;
  }
  std::vector<Run> runs;
  std::vector<std::string> missing, unfinished;
  for (const PlanRow& p : plan.value()) {
    const fs::path folder = dir / kRunsDir / p.name;
    if (!fs::exists(folder / "metrics.csv", ec)) {
      missing.push_back(p.name);
      continue;
    }
    // summary.json is the last file of a mission's set (commap-sim, "--out"): without it the
    // mission did not finish (a run stopped, an older commap-sim) and its numbers are not final.
    if (!fs::exists(folder / "summary.json", ec)) {
      unfinished.push_back(p.name);
      continue;
    }
    auto s = read_metrics((folder / "metrics.csv").string());
    if (!s) {
      std::fprintf(stderr, "%s: %s\n", me, s.error().message.c_str());
      return tools::kExitBadInput;
    }
    runs.push_back({p, std::move(s.value()), summary_wall_s((folder / "summary.json").string())});
  }
  if (runs.empty()) {
    const std::string more = unfinished.empty() ? std::string()
                                                : " (" + std::to_string(unfinished.size()) +
                                                      " have a metrics.csv but no summary.json: they did not finish)";
    std::fprintf(stderr, "%s: %s: none of the %zu missions of plan.tsv has a metrics.csv in %s/%s (run them first: commap-experiment run)\n",
                 me, dir_arg.c_str(), plan.value().size(), (dir / kRunsDir).c_str(), more.c_str());
    return tools::kExitBadInput;
  }
  const fs::path out(out_arg);
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out, ec)) {
    std::fprintf(stderr, "%s: %s: cannot create the folder%s\n", me, out_arg.c_str(), ec ? (": " + ec.message()).c_str() : "");
    return tools::kExitBadInput;
  }
  // Every file is written into a staging folder first and moved into REPORT_DIR only when all
  // were written: a full disk left a new report.md and figures beside the old CSV files (or
  // none), a set that did not belong together. The staging folder goes in any case.
  const fs::path stage = out / ".report-new";
  fs::remove_all(stage, ec);
  if (!fs::create_directory(stage, ec) || ec) {
    std::fprintf(stderr, "%s: %s: cannot create a folder there%s\n", me, stage.c_str(), ec ? (": " + ec.message()).c_str() : "");
    return tools::kExitBadInput;
  }
  struct StageGuard {
    fs::path path;
    ~StageGuard() {
      std::error_code e;
      fs::remove_all(path, e);
    }
  } stage_guard{stage};
  std::vector<std::string> staged;
  const auto write_failed = [&](const Status& st) {
    std::fprintf(stderr, "%s: %s; nothing in %s was replaced\n", me, st.error().message.c_str(), out_arg.c_str());
    return tools::kExitBadInput;
  };

  // The grid's cells, in plan order.
  std::vector<Cell> cells;
  for (const Run& r : runs) {
    if (!r.plan.grid) continue;
    auto it = std::find_if(cells.begin(), cells.end(), [&](const Cell& c) { return c.env == r.plan.env && c.robots == r.plan.robots; });
    if (it == cells.end()) {
      cells.push_back({r.plan.env, r.plan.robots, {}, {}});
      it = cells.end() - 1;
    }
    if (std::find(it->strategies.begin(), it->strategies.end(), r.plan.strategy) == it->strategies.end())
      it->strategies.push_back(r.plan.strategy);
    it->runs[r.plan.strategy].push_back(&r);
  }

  std::string md = "# Experiment report\n\n";
  md += std::to_string(runs.size()) + " of " + std::to_string(plan.value().size()) + " missions of " + (dir / kPlanFile).string() +
        " have a metrics.csv.";
  if (!missing.empty()) {
    md += " Missing (" + std::to_string(missing.size()) + "): ";
    for (std::size_t i = 0; i < missing.size() && i < 12; ++i) md += (i ? ", " : "") + missing[i];
    if (missing.size() > 12) md += ", ...";
    md += ".";
  }
  if (!unfinished.empty()) {
    md += " Unfinished, left out (a metrics.csv but no summary.json; " + std::to_string(unfinished.size()) + "): ";
    for (std::size_t i = 0; i < unfinished.size() && i < 12; ++i) md += (i ? ", " : "") + unfinished[i];
    if (unfinished.size() > 12) md += ", ...";
    md += ".";
    std::fprintf(stderr, "%s: %zu missions have a metrics.csv but no summary.json (they did not finish): left out, listed in report.md\n",
                 me, unfinished.size());
  }
  md += "\n\nMeans over runs with the 95 % confidence interval of the mean (Student t, n - 1 degrees of freedom) as ±; "
        "final = the last row of metrics.csv (the end of the mission and the final merge).\n";

  // Final values.
  std::string final_csv =
      "env,robots,strategy,runs,rmse_db,rmse_ci95,mean_std_db,mean_std_ci95,distance_m,readings,wall_s,rmse_link_db,rmse_link_ci95,rmse_link_runs\n";
  md += "\n## Final values\n\nRMSE over all test pairs (the seed's metric), over the pairs with a link (\"linked\", when "
        "metrics.csv has it), the mean predictive std, the distance each robot drove.\n\n"
        "| env | robots | strategy | runs | RMSE (dB) | RMSE linked (dB) | mean std (dB) | distance (m) | readings | wall (s) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Cell& c : cells)
    for (const std::string& s : c.strategies) {
      const auto& rs = c.runs.at(s);
      const auto fr = finals(rs, true), fs_ = finals(rs, false), fl = finals(rs, Metric::kRmseLink);
      const MeanCi ml = tools::mean_ci(fl);
      // Missions without the column (an older commap-sim) or without a linked test pair have no
      // linked RMSE: the mean is over fewer runs than the cell's, so it says how many, and one
      // run has no interval (a CI of 0 would claim certainty).
      std::string link_text = fl.empty() ? "n/a" : fmt(ml.mean) + " ± " + (fl.size() < 2 ? std::string("n/a") : fmt(ml.half));
      if (!fl.empty() && fl.size() < rs.size())
        link_text += " (" + std::to_string(fl.size()) + " of " + std::to_string(rs.size()) + " runs)";
      std::vector<double> dist, reads, wall;
      for (const Run* r : rs) {
        dist.push_back(r->s.distance.back());
        reads.push_back(r->s.readings.back());
        if (!std::isnan(r->wall_s)) wall.push_back(r->wall_s);
      }
      const MeanCi mr = tools::mean_ci(fr), ms = tools::mean_ci(fs_), md_ = tools::mean_ci(dist), mn = tools::mean_ci(reads),
                   mw = tools::mean_ci(wall);
      const std::string wall_text = wall.empty() ? "n/a" : fmt(mw.mean, "%.1f");
      final_csv += c.env + "," + std::to_string(c.robots) + "," + s + "," + std::to_string(rs.size()) + "," + fmt(mr.mean) + "," +
                   fmt(mr.half) + "," + fmt(ms.mean) + "," + fmt(ms.half) + "," + fmt(md_.mean, "%.1f") + "," + fmt(mn.mean, "%.0f") +
                   "," + wall_text + "," + (fl.empty() ? "" : fmt(ml.mean)) + "," + (fl.size() < 2 ? "" : fmt(ml.half)) + "," +
                   std::to_string(fl.size()) + "\n";
      md += "| " + c.env + " | " + std::to_string(c.robots) + " | " + s + " | " + std::to_string(rs.size()) + " | " + fmt(mr.mean) +
            " ± " + fmt(mr.half) + " | " + link_text + " | " + fmt(ms.mean) + " ± " + fmt(ms.half) + " | " + fmt(md_.mean, "%.1f") + " | " +
            fmt(mn.mean, "%.0f") + " | " + wall_text + " |\n";
    }

  // ANOVA between strategies at the seed's times: all strategies of the cell together, and each pair.
  std::string anova_csv = "env,robots,metric,minute,strategies,runs,means,f,df_between,df_within,p\n";
  md += "\n## One-way ANOVA between strategies\n\nAt 5, 10, 20 and 30 min of mission time (those the missions reach); "
        "all strategies of a cell, then each pair (the seed reports PM against RAND at 30 min: p = 0.004064 for 4 robots in "
        "the Office, RMSE; p = 0.00005615 for 6 robots, mean std).\n\n"
        "| env | robots | metric | min | strategies | runs | means | F | p |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Cell& c : cells) {
    if (c.strategies.size() < 2) continue;
    std::vector<std::vector<std::string>> comparisons;
    if (c.strategies.size() > 2) comparisons.push_back(c.strategies);
    for (std::size_t i = 0; i < c.strategies.size(); ++i)
      for (std::size_t j = i + 1; j < c.strategies.size(); ++j) comparisons.push_back({c.strategies[i], c.strategies[j]});
    for (const Metric metric : {Metric::kRmse, Metric::kStd, Metric::kRmseLink})
      for (double minute : kAnovaMinutes)
        for (const auto& cmp : comparisons) {
          std::vector<std::vector<double>> groups;
          std::string names, ns, means;
          for (const std::string& s : cmp) {
            groups.push_back(at_time(c.runs.at(s), metric, minute * 60.0));
            names += (names.empty() ? "" : " vs ") + s;
            ns += (ns.empty() ? "" : "/") + std::to_string(groups.back().size());
            means += (means.empty() ? "" : "/") + fmt(tools::mean_ci(groups.back()).mean);
          }
          if (std::all_of(groups.begin(), groups.end(), [](const auto& g) { return g.empty(); })) continue;  // past the missions' end
          const Anova a = tools::one_way_anova(groups);
          const char* mname = metric_column(metric);
          anova_csv += c.env + "," + std::to_string(c.robots) + "," + mname + "," + fmt(minute, "%g") + "," + names + "," + ns + "," +
                       means + "," + (a.valid ? fmt(a.f, "%.6g") : "n/a") + "," + fmt(a.df_between, "%g") + "," +
                       fmt(a.df_within, "%g") + "," + (a.valid ? fmt(a.p, "%.6g") : "n/a") + "\n";
          md += "| " + c.env + " | " + std::to_string(c.robots) + " | " + metric_title(metric) + " | " +
                fmt(minute, "%g") + " | " + names + " | " + ns + " | " + means + " | " + (a.valid ? fmt(a.f, "%.3g") : "n/a") + " | " +
                (a.valid ? fmt_p(a.p) : "n/a (too few runs or no variance)") + " |\n";
        }
  }

  // Robustness rows: each against the baseline (the base cell), in final RMSE.
  std::vector<std::string> row_names;
  std::map<std::string, std::vector<const Run*>> row_runs;
  for (const Run& r : runs)
    for (const std::string& name : r.plan.rows) {
      if (!row_runs.count(name)) row_names.push_back(name);
      row_runs[name].push_back(&r);
    }
  std::string rob_csv = "row,env,robots,strategy,variant,runs,rmse_db,rmse_ci95,mean_std_db,cost_db,cost_percent,p_vs_baseline\n";
  if (!row_names.empty()) {
    md += "\n## Robustness: cost in final RMSE\n\nEach row changes one setting of the baseline; cost = its mean final RMSE "
          "minus the baseline's; p: one-way ANOVA of the row against the baseline.\n\n"
          "| row | env | flags | runs | RMSE (dB) | mean std (dB) | cost (dB) | cost (%) | p |\n|---|---|---|---|---|---|---|---|---|\n";
    const auto base_it = row_runs.find("baseline");
    const std::vector<double> base = base_it == row_runs.end() ? std::vector<double>{} : finals(base_it->second, true);
    const double base_mean = base.empty() ? kNan : tools::mean_ci(base).mean;
    // Rows planned but with no finished mission are listed too: they cost nothing only because they did not run.
    std::vector<std::string> planned_rows;
    for (const PlanRow& p : plan.value())
      for (const std::string& name : p.rows)
        if (std::find(planned_rows.begin(), planned_rows.end(), name) == planned_rows.end()) planned_rows.push_back(name);
    for (const std::string& name : planned_rows) {
      const auto it = row_runs.find(name);
      if (it == row_runs.end()) {
        md += "| " + name + " | | | 0 | no mission finished | | | | |\n";
        rob_csv += "\"" + name + "\",,,,,0,,,,,,\n";
        continue;
      }
      const Run& first = *it->second.front();
      const auto fr = finals(it->second, true), fs_ = finals(it->second, false);
      const MeanCi m = tools::mean_ci(fr), ms = tools::mean_ci(fs_);
      const double cost = m.mean - base_mean;
      const Anova a = name == "baseline" ? Anova{} : tools::one_way_anova({fr, base});
      const std::string p = name == "baseline" ? "" : (a.valid ? fmt_p(a.p) : "n/a");
      md += "| " + name + " | " + first.plan.env + " | " + (first.plan.variant.empty() ? "-" : "`" + first.plan.variant + "`") + " | " +
            std::to_string(fr.size()) + " | " + fmt(m.mean) + " ± " + fmt(m.half) + " | " + fmt(ms.mean) + " | " +
            (name == "baseline" ? "-" : fmt(cost, "%+.4f")) + " | " + (name == "baseline" ? "-" : fmt(100.0 * cost / base_mean, "%+.1f")) +
            " | " + p + " |\n";
      rob_csv += "\"" + name + "\"," + first.plan.env + "," + std::to_string(first.plan.robots) + "," + first.plan.strategy + ",\"" +
                 first.plan.variant + "\"," + std::to_string(fr.size()) + "," + fmt(m.mean) + "," + fmt(m.half) + "," + fmt(ms.mean) + "," +
                 (name == "baseline" ? "0" : fmt(cost)) + "," + (name == "baseline" ? "0" : fmt(100.0 * cost / base_mean, "%.2f")) + "," +
                 (name == "baseline" ? "" : (a.valid ? fmt(a.p, "%.6g") : "n/a")) + "\n";
    }
  }

  // Figures and their numbers.
  std::string curves_csv = "env,robots,strategy,t_s,runs,rmse_db,rmse_lo,rmse_hi,mean_std_db,mean_std_lo,mean_std_hi\n";
  md += "\n## Figures\n\nRMSE and mean predictive std of the merged map over mission time, mean and 95 % band per strategy "
        "(as the seed's Figs. 3 and 4); the numbers in curves.csv.\n\n";
  for (const Cell& c : cells) {
    std::vector<Curve> rmse_curves, std_curves;
    for (std::size_t k = 0; k < c.strategies.size(); ++k) {
      const std::string& s = c.strategies[k];
      std::set<double> times;
      for (const Run* r : c.runs.at(s)) times.insert(r->s.t.begin(), r->s.t.end());
      std::string label = s;
      for (char& ch : label) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));  // the font's lower case is partial
      Curve cr{label, strategy_colour(s, k), {}, {}, {}, {}}, cs = cr;
      for (double t : times) {
        const auto vr = at_time(c.runs.at(s), true, t), vs = at_time(c.runs.at(s), false, t);
        if (vr.empty()) continue;
        const MeanCi mr = tools::mean_ci(vr), ms = tools::mean_ci(vs);
        for (auto* cv : {&cr, &cs}) cv->x.push_back(t / 60.0);
        cr.mean.push_back(mr.mean);
        cr.lo.push_back(mr.mean - mr.half);
        cr.hi.push_back(mr.mean + mr.half);
        cs.mean.push_back(ms.mean);
        cs.lo.push_back(ms.mean - ms.half);
        cs.hi.push_back(ms.mean + ms.half);
        curves_csv += c.env + "," + std::to_string(c.robots) + "," + s + "," + fmt(t, "%g") + "," + std::to_string(vr.size()) + "," +
                      fmt(mr.mean) + "," + fmt(mr.mean - mr.half) + "," + fmt(mr.mean + mr.half) + "," + fmt(ms.mean) + "," +
                      fmt(ms.mean - ms.half) + "," + fmt(ms.mean + ms.half) + "\n";
      }
      rmse_curves.push_back(std::move(cr));
      std_curves.push_back(std::move(cs));
    }
    std::string title = c.env + ", " + std::to_string(c.robots) + " robots";
    for (char& ch : title) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const tools::Image fig = side_by_side({plot_panel(rmse_curves, {title + ": RMSE", "MISSION TIME (MIN)", "RMSE (dB)", 640, 440}),
                                           plot_panel(std_curves, {title + ": MEAN PREDICTIVE STD", "MISSION TIME (MIN)", "STD (dB)", 640, 440})});
    const std::string file = "fig-" + env_file_tag(c.env) + "-r" + std::to_string(c.robots) + ".png";
    if (Status st = tools::write_png(fig, (stage / file).string()); !st) return write_failed(st);
    staged.push_back(file);
    md += "![" + c.env + ", " + std::to_string(c.robots) + " robots](" + file + ")\n";
  }

  // Wall time: per mission from summary.json, and the span of the joblog's entries.
  std::vector<double> walls;
  for (const Run& r : runs)
    if (!std::isnan(r.wall_s)) walls.push_back(r.wall_s);
  md += "\n## Wall time\n\n";
  if (!walls.empty()) {
    double sum = 0;
    for (double w : walls) sum += w;
    md += "Per mission (summary.json's wall_s, " + std::to_string(walls.size()) + " missions): mean " + fmt(sum / walls.size(), "%.1f") +
          " s, min " + fmt(*std::min_element(walls.begin(), walls.end()), "%.1f") + " s, max " +
          fmt(*std::max_element(walls.begin(), walls.end()), "%.1f") + " s, sum " + fmt(sum, "%.0f") + " s.\n";
  }
  {
    std::ifstream jl(dir / kJoblogFile);
    std::string l;
    double first = kNan, last = kNan;
    while (std::getline(jl, l)) {
      const auto f = split(l, '\t');
      if (f.size() < 9) continue;
      const auto st = tools::parse_decimal(f[2]);
      std::string rt = f[3];
      rt.erase(0, rt.find_first_not_of(' '));
      const auto run_s = tools::parse_decimal(rt);
      if (!st || !run_s) continue;
      first = std::isnan(first) ? *st : std::min(first, *st);
      last = std::isnan(last) ? *st + *run_s : std::max(last, *st + *run_s);
    }
    if (!std::isnan(first))
      md += "GNU parallel's joblog (" + (dir / kJoblogFile).string() + "): first start to last end " + fmt(last - first, "%.0f") +
            " s (over every run of the job file, resumed ones included).\n";
  }

  for (const auto& [file, text] : std::vector<std::pair<std::string, std::string>>{
           {"report.md", md}, {"final.csv", final_csv}, {"anova.csv", anova_csv}, {"robustness.csv", rob_csv}, {"curves.csv", curves_csv}}) {
    if (Status st = write_text((stage / file).string(), text); !st) return write_failed(st);
    staged.push_back(file);
  }
  for (const std::string& file : staged) {
    // Through a symbolic link as every single output (the file it names is replaced).
    if (Status st = move_into_place((stage / file).string(), (out / file).string()); !st) {
      std::fprintf(stderr, "%s: %s\n", me, st.error().message.c_str());
      return tools::kExitBadInput;
    }
  }
  auto pl = [](std::size_t n) { return tools::plural(static_cast<long long>(n)); };
  std::printf("report: %zu of %zu mission%s (%zu missing), %zu cell%s, %zu robustness row%s -> %s/report.md (final.csv, "
              "anova.csv, robustness.csv, curves.csv, %zu figure%s)\n",
              runs.size(), plan.value().size(), pl(plan.value().size()), missing.size(), cells.size(), pl(cells.size()),
              row_names.size(), pl(row_names.size()), out_arg.c_str(), cells.size(), pl(cells.size()));
  return tools::kExitOk;
}

}  // namespace commap::experiment
