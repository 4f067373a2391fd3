// commap-experiment's three steps (main.cpp parses the command line, these do the work):
// plan writes jobs.txt (one commap-sim command per line) and plan.tsv (what each line is),
// run runs the lines through GNU parallel, skipping missions whose summary.json exists,
// report gathers the missions' metrics.csv into tables, ANOVA and the seed's figures.
#pragma once

#include <string>
#include <vector>

namespace commap::experiment {

// The experiment folder holds plan.tsv, runs/<mission>/ (commap-sim's outputs), runs/<mission>.log
// (its output), and joblog.txt (GNU parallel's, appended by each run).
inline constexpr const char* kPlanFile = "plan.tsv";
inline constexpr const char* kRunsDir = "runs";
inline constexpr const char* kJoblogFile = "joblog.txt";

// Returns the exit code (tools/lib/cli.hpp). `check`: every distinct mission (seeds aside) is
// first run through `commap-sim --check`, and a plan with one that cannot run writes nothing.
int run_plan(const std::string& grid, const std::string& jobs_path, const std::string& dir, const std::string& sim,
             bool check = true);
int run_run(const std::string& jobs_path, int jobs, const std::string& joblog, bool quiet);
int run_report(const std::string& dir, const std::string& out_dir);

// The arguments of one jobs.txt line (words, single quotes as plan writes them), or an empty
// vector when the line cannot be read that way.
std::vector<std::string> split_command(const std::string& line);
// A word quoted for sh when it needs it.
std::string shell_quote(const std::string& word);

}  // namespace commap::experiment
