// commap-experiment: the seed's experiments in three steps -- plan a grid of commap-sim
// missions into a job file, run it through GNU parallel (or Slurm: tools/slurm/), report.
#include <CLI/CLI.hpp>

#include "tools/commap-experiment/experiment.hpp"
#include "tools/lib/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"commap-experiment: grids of commap-sim missions -- plan (a job file, one command per line), run (GNU parallel,\n"
               "resumable), report (tables, one-way ANOVA between strategies, the seed's figures). See tools/README.md."};
  app.require_subcommand(1);

  std::string grid, jobs_out, dir, sim;
  auto* plan = app.add_subcommand("plan", "write one commap-sim command per line (each with its own folder and seed)");
  plan->add_option("--grid", grid, "seed (the seed's section IV and robustness rows), small (tests) or FILE.toml")->required();
  plan->add_option("-o,--out-jobs", jobs_out, "job file to write, e.g. exp/jobs.txt")->required()->check(commap::tools::file_name());
  plan->add_option("--dir", dir, "experiment folder for plan.tsv and runs/ (default: the job file's folder)");
  plan->add_option("--sim", sim, "commap-sim to run (default: the one next to this program)")->check(commap::tools::file_name());
  bool no_check = false;
  plan->add_flag("--no-check", no_check,
                 "do not ask commap-sim --check whether each mission can run (a grid for a commap-sim to come)");

  std::string jobs_in, joblog;
  int parallel_jobs = 2;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "run the job file through GNU parallel, skipping missions whose summary.json exists");
  run->add_option("jobs", jobs_in, "job file from plan")->required()->check(commap::tools::file_name());
  run->add_option("--jobs,-j", parallel_jobs, "missions at once")->check(commap::tools::whole_in(1, 1024))->capture_default_str();
  run->add_option("--joblog", joblog, "GNU parallel's joblog, appended (default: joblog.txt next to the job file)");
  run->add_flag("--quiet", quiet, "no progress lines");

  std::string rdir, rout;
  auto* report = app.add_subcommand("report", "tables, ANOVA and figures from an experiment folder's metrics.csv files");
  report->add_option("dir", rdir, "experiment folder (plan.tsv and runs/)")->required()->check(commap::tools::file_name());
  report->add_option("-o,--out", rout, "folder to write the report into")->required()->check(commap::tools::file_name());

  if (const auto stop = commap::tools::parse_cli(app, argc, argv)) return *stop;
  using namespace commap::experiment;
  if (plan->parsed()) return commap::tools::finish_stdout("commap-experiment", run_plan(grid, jobs_out, dir, sim, !no_check));
  if (run->parsed()) return commap::tools::finish_stdout("commap-experiment", run_run(jobs_in, parallel_jobs, joblog, quiet));
  if (report->parsed()) return commap::tools::finish_stdout("commap-experiment", run_report(rdir, rout));
  return commap::tools::kExitUsage;
}
