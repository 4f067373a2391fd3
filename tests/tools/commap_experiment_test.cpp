// commap-experiment (tools/commap-experiment): plan on the built-in grids and TOML grids, run
// through GNU parallel on the small grid with a resumed run that skips finished missions and a
// failing mission that does not stop the others, report on real and on hand-written metrics
// (its ANOVA and robustness cost checked against the numbers), and bad inputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <tuple>
#include <vector>

#include "tests/tools/run_tool.hpp"
#include "tools/lib/stats.hpp"

namespace {

using namespace commap;
namespace fs = std::filesystem;

test::ToolRun exp(const std::string& args) { return test::run_tool("commap-experiment", args); }

bool have_parallel() { return std::system("command -v parallel >/dev/null 2>&1") == 0; }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) v.push_back(l);
  return v;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

bool built() { return fs::exists(test::tool_path("commap-experiment")) && fs::exists(test::tool_path("commap-sim")); }

// Plans d/g.toml into d/jobs.txt; its lines, none when plan failed (a failure, with its output).
std::vector<std::string> planned_lines(const test::ScratchDir& d) {
  const auto r = exp("plan --grid " + d("g.toml") + " -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 0) << r.out;
  return r.status == 0 ? lines_of(test::slurp(d("jobs.txt"))) : std::vector<std::string>{};
}

#define REQUIRE_BUILT()                                                                                   \
  if (!built()) GTEST_SKIP() << "build/commap-experiment and build/commap-sim are not built (make)"

TEST(ExperimentPlan, SmallGridIsOneCommandPerMissionEachWithItsFolderAndSeed) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  const auto r = exp("plan --grid small -o " + d("e/jobs.txt"));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto jobs = lines_of(test::slurp(d("e/jobs.txt")));
  ASSERT_EQ(jobs.size(), 4u);  // 2 robots x PM, RAND x 2 seeds
  std::vector<std::string> outs;
  for (const auto& j : jobs) {
    EXPECT_NE(j.find(test::tool_path("commap-sim").lexically_normal().string()), std::string::npos) << j;
    EXPECT_NE(j.find("--robots 2 "), std::string::npos) << j;
    EXPECT_NE(j.find("--minutes 5 "), std::string::npos) << j;
    EXPECT_NE(j.find("--env office "), std::string::npos) << j;
    const auto o = j.find("--out ");
    ASSERT_NE(o, std::string::npos);
    outs.push_back(j.substr(o));
  }
  EXPECT_EQ(count(test::slurp(d("e/jobs.txt")), "--strategy pm "), 2u);
  EXPECT_EQ(count(test::slurp(d("e/jobs.txt")), "--strategy rand "), 2u);
  EXPECT_EQ(count(test::slurp(d("e/jobs.txt")), "--seed 2 "), 2u);
  std::sort(outs.begin(), outs.end());
  EXPECT_EQ(std::unique(outs.begin(), outs.end()), outs.end()) << "two missions share an output folder";
  const auto plan = lines_of(test::slurp(d("e/plan.tsv")));
  ASSERT_EQ(plan.size(), 5u);
  EXPECT_EQ(plan[1], "1\toffice-r2-pm-s1\toffice\t2\tpm\t1\t5\t\t1\t");
}

// The grids shipped in tools/commap-experiment/grids/ (the PM against RAND comparisons of the
// closing notes) still plan: PM and RAND over seeds 1-5 in every cell, with their flag.
TEST(ExperimentPlan, TheShippedGridsPlanTheirCells) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  const auto repo = test::tool_path("commap-sim").parent_path().parent_path();
  for (const auto& [file, missions, flag] : {std::tuple{"pm-rand-seed-setting.toml", 20u, "--mean constant"},
                                             std::tuple{"pm-rand-realistic.toml", 40u, "--signal realistic"},
                                             std::tuple{"pm-rand-real-maps.toml", 40u, "--signal realistic"}}) {
    const auto grid = repo / "tools/commap-experiment/grids" / file;
    // The real maps' grid names ../shared/maps/*.yaml, which a clone need not have beside it:
    // commap-sim --check would then refuse its missions (as it should), so without the maps
    // only the grid's cells are planned, unchecked (make experiment skips that grid then).
    const bool real_maps = std::string(file) == "pm-rand-real-maps.toml";
    const bool maps_here = fs::exists("../shared/maps/willow-full.yaml") && fs::exists("../shared/maps/grass.yaml");
    const auto r = exp("plan --grid " + grid.string() + " -o " + d(std::string(file) + "/jobs.txt") +
                       (real_maps && !maps_here ? " --no-check" : ""));
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string jobs = test::slurp(d(std::string(file) + "/jobs.txt"));
    EXPECT_EQ(lines_of(jobs).size(), missions) << file;
    EXPECT_EQ(count(jobs, "--strategy pm "), missions / 2) << file;
    EXPECT_EQ(count(jobs, "--seed 5 "), missions / 5) << file;
    EXPECT_EQ(count(jobs, flag), missions) << file;
  }
}

TEST(ExperimentPlan, SeedGridIsTheSeedsNinetyMissionsAndTheRobustnessRows) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  const auto r = exp("plan --grid seed -o " + d("jobs.txt"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string jobs = test::slurp(d("jobs.txt"));
  // 2 envs x 3 team sizes x 3 strategies x 5 runs, then 6 rows x 5 runs that are no grid cell
  // (the baseline is office/4/PM and the map row cluttered/4/PM, both cells already).
  EXPECT_EQ(lines_of(jobs).size(), 90u + 30u);
  EXPECT_EQ(count(jobs, "--strategy pm "), 30u + 30u);  // the robustness rows are PM
  EXPECT_EQ(count(jobs, "--strategy rm "), 30u);
  EXPECT_EQ(count(jobs, "--strategy rand "), 30u);
  EXPECT_EQ(count(jobs, "--minutes 30 "), 120u);
  // The seed's constant-mean GPs in every mission but the map-aware row, which says --mean
  // once (commap-sim refuses an option given twice).
  EXPECT_EQ(count(jobs, "--mean constant "), 115u);
  EXPECT_EQ(count(jobs, "--mean map "), 5u);
  EXPECT_EQ(count(jobs, "--mean "), 120u);
  EXPECT_EQ(count(jobs, "--loss 0.1 "), 5u);
  EXPECT_EQ(count(jobs, "--loss 0.3 "), 5u);
  EXPECT_EQ(count(jobs, "--kill 1@10 "), 5u);
  EXPECT_EQ(count(jobs, "--signal 20m "), 5u);
  EXPECT_EQ(count(jobs, "--signal realistic "), 5u);
  const std::string plan = test::slurp(d("plan.tsv"));
  EXPECT_EQ(count(plan, "\tbaseline\n"), 5u);
  EXPECT_EQ(count(plan, "\tmap: cluttered\n"), 5u);
  EXPECT_NE(plan.find("office-r4-pm-loss0.1-s3\toffice\t4\tpm\t3\t30\t--loss 0.1\t0\tloss 10 %\n"), std::string::npos);
  EXPECT_NE(plan.find("office-r4-pm-meanmap-s2\toffice\t4\tpm\t2\t30\t--mean map\t0\tmean: map-aware (commap's default)\n"),
            std::string::npos)
      << plan;
}

TEST(ExperimentPlan, ARowsFlagReplacesTheGridsFlagOfThatName) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("g.toml"),
             "minutes = 1\nseeds = [1]\nenvs = [\"office\"]\nrobots = [2]\nstrategies = [\"pm\"]\n"
             "flags = [\"--mean\", \"constant\", \"--fit-evaluations\", \"5\", \"--pose-noise\", \"0\"]\n"
             "[robustness]\nenv = \"office\"\nrobots = 2\nstrategy = \"pm\"\n"
             "[[robustness.rows]]\nname = \"map mean\"\nflags = [\"--mean\", \"map\"]\n"
             "[[robustness.rows]]\nname = \"no noise\"\nflags = [\"--pose-noise\", \"0.5\", \"--fit-evaluations\", \"8\"]\n");
  const auto lines = planned_lines(d);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find("--mean constant --fit-evaluations 5 --pose-noise 0 --out"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("--fit-evaluations 5 --pose-noise 0 --mean map --out"), std::string::npos) << lines[1];
  EXPECT_EQ(count(lines[1], "--mean "), 1u);
  EXPECT_NE(lines[2].find("--mean constant --pose-noise 0.5 --fit-evaluations 8 --out"), std::string::npos) << lines[2];
  EXPECT_EQ(count(lines[2], "--fit-evaluations "), 1u);
}

TEST(ExperimentPlan, ARowsFlagInTheEqualsFormStillReplacesTheGridsAndAStrategysFlagReplacesBoth) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  // --mean=map over --mean constant (and --mean map over --mean=constant): commap-sim takes
  // --mean once and would fail every mission of the row given both.
  test::spit(d("g.toml"),
             "minutes = 1\nseeds = [1]\nenvs = [\"office\"]\nrobots = [4]\nstrategies = [\"pm\", \"rm\"]\n"
             "flags = [\"--mean\", \"constant\", \"--fit-evaluations=12\"]\n"
             "[strategy_flags]\nrm = [\"--group\", \"2\", \"--fit-evaluations\", \"7\"]\n"
             "[robustness]\nenv = \"office\"\nrobots = 4\nstrategy = \"rm\"\n"
             "[[robustness.rows]]\nname = \"map mean\"\nflags = [\"--mean=map\"]\n"
             "[[robustness.rows]]\nname = \"more evaluations\"\nflags = [\"--fit-evaluations\", \"20\", \"--group\", \"4\"]\n");
  const auto lines = planned_lines(d);
  ASSERT_EQ(lines.size(), 4u);  // pm, rm (the baseline), and the two rows
  EXPECT_NE(lines[0].find("--strategy pm --minutes 1 --seed 1 --mean constant --fit-evaluations=12 --out"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("--strategy rm --group 2 --fit-evaluations 7 --minutes 1 --seed 1 --mean constant --out"), std::string::npos)
      << lines[1];
  EXPECT_NE(lines[2].find("--group 2 --fit-evaluations 7 --minutes 1 --seed 1 --mean=map --out"), std::string::npos) << lines[2];
  EXPECT_NE(lines[3].find("--strategy rm --minutes 1 --seed 1 --mean constant --fit-evaluations 20 --group 4 --out"), std::string::npos)
      << lines[3];
  for (const auto& l : lines) {
    EXPECT_EQ(count(l, "--mean"), 1u) << l;
    EXPECT_EQ(count(l, "--fit-evaluations"), 1u) << l;
  }
}

TEST(ExperimentPlan, TomlGridTakesAnyStrategyNameFlagsAndRows) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("g.toml"),
             "name = \"mine\"\nminutes = 2.5\nseeds = [7, 9]\nenvs = [\"cluttered\"]\nrobots = [4]\n"
             "strategies = [\"rm\", \"graph\"]\nflags = [\"--fit-evaluations\", \"5\"]\n"
             "[strategy_flags]\nrm = [\"--group\", \"2\"]\n"
             "[robustness]\nenv = \"cluttered\"\nrobots = 4\nstrategy = \"rm\"\n"
             "[[robustness.rows]]\nname = \"lossy\"\nflags = [\"--loss\", \"0.3\"]\n"
             "[[robustness.rows]]\nname = \"the office\"\nenv = \"office\"\n");
  const auto r = exp("plan --grid " + d("g.toml") + " -o " + d("jobs.txt"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string jobs = test::slurp(d("jobs.txt"));
  // 2 strategies x 2 seeds, and per seed the rows lossy and the office (the baseline is a cell).
  EXPECT_EQ(lines_of(jobs).size(), 8u);
  EXPECT_EQ(count(jobs, "--strategy rm --group 2 --minutes 2.5 --seed "), 6u);
  EXPECT_EQ(count(jobs, "--strategy graph --minutes 2.5 "), 2u);
  EXPECT_EQ(count(jobs, "--fit-evaluations 5 "), 8u);
  EXPECT_EQ(count(jobs, "--seed 9 "), 4u);
  EXPECT_EQ(count(jobs, "--env office "), 2u);
  EXPECT_NE(r.out.find("grid mine"), std::string::npos) << r.out;
}

// Careless-user review, round 10: PM with 3 robots, or a flag commap-sim does not know, was
// planned (exit 0) and every such mission of run then failed with exit 2, and run advised
// running it again. Now commap-sim --check sees each distinct mission first.
TEST(ExperimentPlan, AMissionThatCannotRunIsRefusedBeforeAnythingIsWritten) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  const std::string head = "minutes = 0.5\nseeds = [1, 2]\nenvs = [\"office\"]\n";
  for (const auto& [grid, names] : std::vector<std::pair<std::string, std::string>>{
           {head + "robots = [3]\nstrategies = [\"pm\"]\n", "office-r3-pm-s1"},
           {head + "robots = [2]\nstrategies = [\"rand\"]\nflags = [\"--bogus\"]\n", "office-r2-rand-s1"},
           {head + "robots = [2]\nstrategies = [\"nosuch\"]\n", "office-r2-nosuch-s1"}}) {
    test::spit(d("g.toml"), grid);
    const auto r = exp("plan --grid " + d("g.toml") + " -o " + d("plan/jobs.txt"));
    EXPECT_EQ(r.status, 2) << grid << r.out;  // commap-sim's own verdict: bad usage
    EXPECT_NE(r.out.find("mission " + names + " cannot run (commap-sim --check: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("nothing was planned"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d("plan"))) << grid;
  }
  // What can run is planned as before, and --no-check plans what cannot.
  test::spit(d("g.toml"), head + "robots = [2]\nstrategies = [\"pm\", \"rand\"]\n");
  EXPECT_EQ(exp("plan --grid " + d("g.toml") + " -o " + d("ok/jobs.txt")).status, 0);
  test::spit(d("g.toml"), head + "robots = [3]\nstrategies = [\"pm\"]\n");
  EXPECT_EQ(exp("plan --grid " + d("g.toml") + " -o " + d("forced/jobs.txt") + " --no-check").status, 0);
}

TEST(ExperimentPlan, BadGridsAreRefusedNamingTheProblem) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  struct Case {
    std::string toml, expect;
  };
  const std::string ok_tail = "envs = [\"office\"]\nrobots = [2]\nstrategies = [\"pm\"]\n";
  std::vector<Case> cases = {
      {"runs = 2\nrobots = [2\n", "not valid TOML"},
      {"runs = 2\nruns = 3\n" + ok_tail, "not valid TOML"},  // a duplicate key
      {"runs = 2\nenvs = [\"office\"]\nrobots = [2, 2]\nstrategies = [\"pm\"]\n", "lists 2 twice"},
      {"seeds = [1, 1]\n" + ok_tail, "lists 1 twice"},
      {"runs = 2\nenvs = [\"office\"]\nrobots = [2]\nstrategies = [\"pm\", \"pm\"]\n", "lists 'pm' twice"},
      {"runs = 2\nrobot = [2]\n" + ok_tail, "unknown key 'robot'"},
      {"runs = 2\nenvs = [\"office\"]\nstrategies = [\"pm\"]\n", "missing key 'robots'"},
      {ok_tail, "missing key 'seeds'"},
      {"runs = 2\nminutes = 0\n" + ok_tail, "'minutes' must be in [0.001, 600]"},
      {"runs = 2\nminutes = 1e308\n" + ok_tail, "must be in [0.001, 600] (commap-sim's range), got 1e+308"},
      // Below commap-sim's shortest mission (issue 21): every mission would exit 2.
      {"runs = 2\nminutes = 1e-300\n" + ok_tail, "'minutes' must be in [0.001, 600] (commap-sim's range), got 1e-300"},
      // Neither a name nor a .yaml: every mission would fail at run time.
      {"runs = 2\nenvs = [\"office\", \"./office\"]\nrobots = [2]\nstrategies = [\"pm\"]\n",
       "'envs': './office' is neither an environment name (office, cluttered, willow, grass) nor a map .yaml"},
      {"runs = 2\n" + ok_tail + "[robustness]\nenv = \"office\"\nrobots = 2\nstrategy = \"pm\"\n[[robustness.rows]]\nname = \"x\"\n"
       "env = \"clutered\"\n",
       "'robustness.rows.env': 'clutered' is neither an environment name"},
      {"runs = 2\nenvs = [\"office\"]\nrobots = [9]\nstrategies = [\"pm\"]\n", "robot counts in [1, 8]"},
      {"runs = 2\nenvs = [\"office\"]\nrobots = [2]\nstrategies = [\"P M\"]\n", "bad value 'P M'"},
      {"runs = 2\nflags = [\"--seed\", \"3\"]\n" + ok_tail, "may not set --seed"},
      {"runs = 2\n" + ok_tail + "[strategy_flags]\nrm = [\"--group\", \"2\"]\n", "not one of the grid's strategies"},
      {"runs = 2\n" + ok_tail + "[robustness]\nenv = \"office\"\nrobots = 2\nstrategy = \"pm\"\n[[robustness.rows]]\nname = \"x\"\n",
       "changes nothing"},
      {"runs = 2\n" + ok_tail + "[robustness]\nenv = \"office\"\nrobots = 2\n[[robustness.rows]]\nname = \"x\"\nenv = \"cluttered\"\n",
       "missing 'strategy'"},
      // Two maps named alike, and two rows whose flags differ only in punctuation: each pair
      // would share one folder (and one of them be dropped).
      {"runs = 2\nenvs = [\"maps/office.yaml\", \"other/office.yaml\"]\nrobots = [2]\nstrategies = [\"pm\"]\n",
       "would share the folder runs/office-r2-pm-s1"},
      {"runs = 1\n" + ok_tail + "[robustness]\nenv = \"office\"\nrobots = 2\nstrategy = \"pm\"\n[[robustness.rows]]\nname = \"a\"\n"
       "flags = [\"--loss\", \"0.1\"]\n[[robustness.rows]]\nname = \"b\"\nflags = [\"--loss0.1\"]\n",
       "would share the folder runs/office-r2-pm-loss0.1-s1"},
  };
  const std::string row = "[robustness]\nenv = \"office\"\nrobots = 2\nstrategy = \"pm\"\n[[robustness.rows]]\nname = \"again\"\n";
  const std::vector<Case> flag_cases = {
      // Flags commap-sim would refuse in every mission, found when planning.
      {"runs = 1\nflags = [\"--mean\", \"constant\", \"--mean\", \"map\"]\n" + ok_tail, "'flags' gives --mean twice"},
      {"runs = 1\nflags = [\"--seed=3\"]\n" + ok_tail, "may not set --seed"},
      {"runs = 1\nflags = [\"-q\"]\n" + ok_tail, "'-q' is not a commap-sim option"},
      {"runs = 1\nflags = [\"--loss\", \"0.1\", \"--\"]\n" + ok_tail, "'--' is not a commap-sim option"},
      {"runs = 1\nflags = [\"constant\"]\n" + ok_tail, "must start with an option (--name), got 'constant'"},
      {"runs = 1\nflags = [\"\"]\n" + ok_tail, "must hold non-empty strings"},
      // A row that only repeats the grid's flags is the baseline again under another folder.
      {"runs = 1\nflags = [\"--mean\", \"constant\", \"--loss\", \"0\"]\n" + ok_tail + row + "flags = [\"--mean=constant\"]\n",
       "robustness row 'again' changes nothing: its flags are the grid's own"},
      {"runs = 1\n" + ok_tail + row + "env = \"office\"\n", "robustness row 'again' changes nothing: its env is the baseline's"},
  };
  cases.insert(cases.end(), flag_cases.begin(), flag_cases.end());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string f = d("bad" + std::to_string(i) + ".toml");
    test::spit(f, cases[i].toml);
    const auto r = exp("plan --grid " + f + " -o " + d("jobs.txt"));
    EXPECT_EQ(r.status, 1) << "case " << i << ": " << r.out;
    EXPECT_NE(r.out.find(f), std::string::npos) << "case " << i << " does not name the file: " << r.out;
    EXPECT_NE(r.out.find(cases[i].expect), std::string::npos) << "case " << i << ": " << r.out;
    EXPECT_FALSE(fs::exists(d("jobs.txt"))) << "case " << i << " wrote a job file";
  }
  // -o onto the grid file itself is refused, the grid left as it was.
  test::spit(d("g.toml"), "runs = 1\n" + ok_tail);
  auto r = exp("plan --grid " + d("g.toml") + " -o " + d("./g.toml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("refusing to overwrite"), std::string::npos) << r.out;
  EXPECT_EQ(test::slurp(d("g.toml")), "runs = 1\n" + ok_tail);
  r = exp("plan --grid huge -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 2);  // an unknown name is bad usage, as an unknown --strategy is (issue 21, case 15)
  EXPECT_NE(r.out.find("unknown grid (built-in grids: seed, small"), std::string::npos) << r.out;
  r = exp("plan --grid " + d("absent.toml") + " -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("absent.toml: cannot open"), std::string::npos) << r.out;
  test::spit(d("file"), "x");
  r = exp("plan --grid small -o " + d("file/jobs.txt"));  // a folder under a file
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("cannot create the folder"), std::string::npos) << r.out;
  r = exp("plan --grid small");
  EXPECT_EQ(r.status, 2) << r.out;  // usage: -o is required
  r = exp("plan --grid small -o " + d("jobs.txt") + " --sim " + d("no-sim"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no commap-sim there"), std::string::npos) << r.out;
}

TEST(ExperimentRun, SmallGridThroughParallelThenReportThenAResumedRunSkipsFinishedMissions) {
  REQUIRE_BUILT();
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian package parallel): run is not tested";
  test::ScratchDir d("exp");
  ASSERT_EQ(exp("plan --grid small -o " + d("jobs.txt")).status, 0);
  auto r = exp("run " + d("jobs.txt") + " --jobs 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("running 4, 2 at once"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4/4 done, 0 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ETA"), std::string::npos) << r.out;
  for (const char* m : {"office-r2-pm-s1", "office-r2-pm-s2", "office-r2-rand-s1", "office-r2-rand-s2"})
    EXPECT_TRUE(fs::exists(d(std::string("runs/") + m + "/summary.json"))) << m;
  auto joblog = lines_of(test::slurp(d("joblog.txt")));
  ASSERT_EQ(joblog.size(), 4u);
  for (const auto& l : joblog) EXPECT_NE(l.find("\t0\t0\t"), std::string::npos) << l;  // Exitval 0, Signal 0

  r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string md = test::slurp(d("report/report.md"));
  EXPECT_NE(md.find("4 of 4 missions"), std::string::npos) << md;
  EXPECT_NE(md.find("| office | 2 | pm | 2 | "), std::string::npos) << md;
  // Every mission's wall_s was read from its summary.json (parsed as JSON).
  EXPECT_NE(md.find("Per mission (summary.json's wall_s, 4 missions)"), std::string::npos) << md;
  EXPECT_NE(md.find("| office | 2 | RMSE | 5 | pm vs rand | 2/2 | "), std::string::npos) << md;
  EXPECT_EQ(md.find("| office | 2 | RMSE | 10 |"), std::string::npos) << "an ANOVA past the 5-minute missions' end";
  const std::string png = test::slurp(d("report/fig-office-r2.png"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(lines_of(test::slurp(d("report/final.csv"))).size(), 3u);
  // RMSE, mean std and the RMSE over linked pairs at 5 min.
  EXPECT_EQ(lines_of(test::slurp(d("report/anova.csv"))).size(), 4u);
  EXPECT_NE(md.find("| office | 2 | RMSE linked | 5 | pm vs rand | 2/2 | "), std::string::npos) << md;

  // Again: nothing to run, the joblog unchanged.
  r = exp("run " + d("jobs.txt"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("all 4 missions"), std::string::npos) << r.out;
  EXPECT_EQ(lines_of(test::slurp(d("joblog.txt"))).size(), 4u);
  // One mission lost its summary.json: only it runs again, the others' outputs stay untouched.
  const auto kept = fs::last_write_time(d("runs/office-r2-pm-s1/metrics.csv"));
  fs::remove(d("runs/office-r2-rand-s2/summary.json"));
  r = exp("run " + d("jobs.txt"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("3 done already (summary.json), running 1"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d("runs/office-r2-rand-s2/summary.json")));
  EXPECT_EQ(fs::last_write_time(d("runs/office-r2-pm-s1/metrics.csv")), kept);
  joblog = lines_of(test::slurp(d("joblog.txt")));
  ASSERT_EQ(joblog.size(), 5u);  // appended
  EXPECT_NE(joblog.back().find("office-r2-rand-s2 --quiet"), std::string::npos) << joblog.back();
}

TEST(ExperimentRun, AFailingMissionIsReportedAndTheOthersGoOn) {
  REQUIRE_BUILT();
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian package parallel): run is not tested";
  test::ScratchDir d("exp");
  // "nosuch" stands for a strategy commap-sim does not have yet (as rm before it lands).
  test::spit(d("g.toml"), "minutes = 0.5\nseeds = [1]\nenvs = [\"office\"]\nrobots = [2]\nstrategies = [\"nosuch\", \"pm\"]\n");
  // plan refuses it unless told not to ask commap-sim (ExperimentPlan.AMissionThatCannotRunIsRefusedBeforeAnythingIsWritten).
  ASSERT_EQ(exp("plan --grid " + d("g.toml") + " -o " + d("jobs.txt") + " --no-check").status, 0);
  auto r = exp("run " + d("jobs.txt") + " --jobs 1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("FAILED (exit 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--strategy nosuch"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("office-r2-nosuch-s1.log ends:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 ran (1 ok, 1 failed)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of them exited 2"), std::string::npos) << r.out;  // a retry would fail again
  EXPECT_TRUE(fs::exists(d("runs/office-r2-pm-s1/summary.json")));
  // The report covers what ran and names what is missing.
  r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(test::slurp(d("report/report.md")).find("Missing (1): office-r2-nosuch-s1"), std::string::npos);
}

TEST(ExperimentRun, BadJobFilesAreRefused) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  auto r = exp("run " + d("absent.txt"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("absent.txt: cannot open"), std::string::npos) << r.out;
  // --joblog onto the job file: parallel would append its log lines to the jobs.
  const std::string one = test::tool_path("commap-sim").string() + " --out " + d("runs/m1") + "\n";
  test::spit(d("j.txt"), one);
  r = exp("run " + d("j.txt") + " --joblog " + d("./j.txt"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("parallel would append its log to it"), std::string::npos) << r.out;
  EXPECT_EQ(test::slurp(d("j.txt")), one);
  test::spit(d("j.txt"), "echo hello\n");
  r = exp("run " + d("j.txt"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("j.txt:1: no --out folder"), std::string::npos) << r.out;
  test::spit(d("j.txt"), "");
  r = exp("run " + d("j.txt"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no jobs"), std::string::npos) << r.out;
  r = exp("run " + d("j.txt") + " --jobs 0");
  EXPECT_EQ(r.status, 2) << r.out;
}

// Found by the careless-user review (round 4): SIGTERM to run ended it at once, silently, with
// parallel and its missions running on as orphans (the next mission started after it had
// gone); SIGINT sent to run itself (not to the terminal's process group) was ignored and every
// mission ran. Now either is passed on to parallel, which stops its missions; run says so and
// exits 128 + the signal.
TEST(ExperimentRun, SigtermOrSigintToRunStopsParallelAndItsMissions) {
  REQUIRE_BUILT();
  if (!have_parallel()) GTEST_SKIP() << "GNU parallel is not installed (Debian package parallel): run is not tested";
  for (const auto& [sig, status] : {std::pair<std::string, int>{"TERM", 143}, {"INT", 130}}) {
    test::ScratchDir d("exp");
    test::spit(d("jobs.txt"), "sh -c 'sleep 3; touch " + d("late") + "' --out " + d("runs/m1") + "\nsh -c 'touch " +
                                  d("second") + "' --out " + d("runs/m2") + "\n");
    const auto r = test::run_tool("commap-experiment", "run " + d("jobs.txt") + " --jobs 1",
                                  "(sleep 1; kill -" + sig + " $$) >/dev/null 2>&1 &");
    EXPECT_EQ(r.status, status) << sig << ": " << r.out;
    EXPECT_NE(r.out.find("run: interrupted (SIG" + sig + "): parallel and its missions were stopped, 2 missions did not finish"),
              std::string::npos)
        << r.out;
    ::sleep(3);  // past the end of the first mission, had it gone on
    EXPECT_FALSE(fs::exists(d("late"))) << sig << ": the running mission was not stopped";
    EXPECT_FALSE(fs::exists(d("second"))) << sig << ": parallel went on with the next mission";
    EXPECT_FALSE(fs::exists(d(".pending-jobs.txt"))) << sig;
  }
}

// A hand-made experiment folder: plan.tsv and metrics.csv files with chosen numbers.
void fake_mission(const test::ScratchDir& d, const std::string& name, const std::vector<std::pair<double, double>>& t_rmse) {
  fs::create_directories(d("runs/" + name));
  test::spit(d("runs/" + name + "/summary.json"), "{}\n");  // finished
  std::string csv = "t_s,rmse_db,mean_std_db,readings,distance_m,fit_s\n";
  for (const auto& [t, rmse] : t_rmse) csv += std::to_string(t) + "," + std::to_string(rmse) + ",0.5,100,10,0.01\n";
  test::spit(d("runs/" + name + "/metrics.csv"), csv);
}

// Found by the careless-user review (round 4): report on a full disk wrote the figures and
// report.md and then failed on a CSV, leaving a new report.md beside the old CSV files. Now the
// files are staged and moved into place only when all were written: the old set stays whole.
TEST(ExperimentReport, AFullDiskLeavesTheOldReportWhole) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  std::string plan = "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n";
  plan += "1\tpm1\toffice\t4\tpm\t1\t600\t\t1\t\n2\trand1\toffice\t4\trand\t1\t600\t\t1\t\n";
  test::spit(d("plan.tsv"), plan);
  // 1201 rows a mission: curves.csv (about 200 kB) is far larger than the figure and report.md.
  const auto missions = [&](double rmse) {
    for (const std::string name : {"pm1", "rand1"}) {
      std::vector<std::pair<double, double>> rows;
      for (int k = 0; k <= 1200; ++k) rows.push_back({30.0 * k, rmse + (name == "pm1" ? 0.0 : 1.0)});
      fake_mission(d, name, rows);
    }
  };
  missions(2.0);
  ASSERT_EQ(exp("report " + d("") + " -o " + d("report")).status, 0);
  std::vector<std::pair<std::string, std::string>> old;
  for (const auto& e : fs::directory_iterator(d("report"))) old.push_back({e.path().filename().string(), test::slurp(e.path().string())});
  ASSERT_EQ(old.size(), 6u);
  ASSERT_GT(test::slurp(d("report/curves.csv")).size(), 100u * 1024);
  missions(3.0);
  const auto r = test::run_tool("commap-experiment", "report " + d("") + " -o " + d("report"), test::full_disk(100));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("write failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nothing in " + d("report") + " was replaced"), std::string::npos) << r.out;
  for (const auto& [name, text] : old) EXPECT_EQ(test::slurp(d("report/" + name)), text) << name << " was replaced";
  std::size_t now = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d("report"))) ++now;
  EXPECT_EQ(now, old.size()) << "the staging folder was left behind";
  // With room, the new report replaces the old.
  ASSERT_EQ(exp("report " + d("") + " -o " + d("report")).status, 0);
  for (const auto& [name, text] : old)
    if (name == "final.csv") {
      EXPECT_NE(test::slurp(d("report/final.csv")), text);
    }
}

TEST(ExperimentReport, AnovaAndRobustnessCostAreThoseOfTheMetrics) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  std::string plan = "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n";
  const std::vector<double> pm = {1.0, 1.2, 0.9}, rand = {1.5, 1.7, 1.4}, lossy = {2.0, 2.6, 2.3};
  for (int s = 0; s < 3; ++s) {
    const std::string seed = std::to_string(s + 1);
    plan += "1\tpm" + seed + "\toffice\t4\tpm\t" + seed + "\t10\t\t1\tbaseline\n";
    plan += "2\trand" + seed + "\toffice\t4\trand\t" + seed + "\t10\t\t1\t\n";
    plan += "3\tlossy" + seed + "\toffice\t4\tpm\t" + seed + "\t10\t--loss 0.3\t0\tloss 30 %\n";
    // Final rows at 610 s; 5 min is between the rows at 240 and 360 s (interpolated: the mean).
    // (0.5 and 2 v - 0.5 average to v and stay positive: report refuses a negative RMSE.)
    fake_mission(d, "pm" + seed, {{240, 0.5}, {360, 2 * pm[s] - 0.5}, {610, pm[s]}});
    fake_mission(d, "rand" + seed, {{240, 0.5}, {360, 2 * rand[s] - 0.5}, {610, rand[s]}});
    fake_mission(d, "lossy" + seed, {{240, 4.0}, {360, 4.0}, {610, lossy[s]}});
  }
  plan += "4\tnever-ran\toffice\t4\tpm\t9\t10\t--kill 1@5\t0\tdead robot\n";
  test::spit(d("plan.tsv"), plan);
  const auto r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string anova = test::slurp(d("report/anova.csv"));
  // At 5 min the interpolated values are the final ones; at 10 min (600 s) nearly so.
  const tools::Anova a = tools::one_way_anova({pm, rand});
  char expect[160];
  std::snprintf(expect, sizeof expect, "office,4,rmse_db,5,pm vs rand,3/3,%.4f/%.4f,%.6g,1,4,%.6g\n", tools::mean_ci(pm).mean,
                tools::mean_ci(rand).mean, a.f, a.p);
  EXPECT_NE(anova.find(expect), std::string::npos) << "expected " << expect << "in\n" << anova;
  EXPECT_NE(anova.find("office,4,rmse_db,10,pm vs rand,3/3,"), std::string::npos) << anova;
  EXPECT_EQ(anova.find(",20,"), std::string::npos) << "no ANOVA past the end of 10-minute missions:\n" << anova;
  // Robustness: loss 30 % costs mean(lossy) - mean(pm) = 2.3 - 1.0333 dB.
  const std::string rob = test::slurp(d("report/robustness.csv"));
  const tools::Anova la = tools::one_way_anova({lossy, pm});
  std::snprintf(expect, sizeof expect, "\"loss 30 %%\",office,4,pm,\"--loss 0.3\",3,2.3000,%.4f,0.5000,%.4f,", tools::mean_ci(lossy).half,
                2.3 - tools::mean_ci(pm).mean);
  EXPECT_NE(rob.find(expect), std::string::npos) << "expected " << expect << " in\n" << rob;
  char p[32];
  std::snprintf(p, sizeof p, ",%.6g\n", la.p);
  EXPECT_NE(rob.find(p), std::string::npos) << rob;
  EXPECT_NE(rob.find("\"dead robot\",,,,,0,"), std::string::npos) << "a planned row that never ran is listed:\n" << rob;
  EXPECT_NE(test::slurp(d("report/report.md")).find("Missing (1): never-ran"), std::string::npos);
}

// metrics.csv with commap-sim's rmse_link_db: the final table and the ANOVA have the linked
// RMSE too (a row's empty cell, no linked test pair yet, is left out of the means, not an
// error; so is "nan").
TEST(ExperimentReport, LinkedRmseIsReportedAndComparedWhenTheMetricsHaveIt) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  std::string plan = "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n";
  const std::vector<double> pm = {3.9, 4.0, 3.8}, rand = {4.3, 4.4, 4.1};
  for (int s = 0; s < 3; ++s) {
    const std::string seed = std::to_string(s + 1);
    plan += "1\tpm" + seed + "\toffice\t4\tpm\t" + seed + "\t5\t\t1\t\n";
    plan += "2\trand" + seed + "\toffice\t4\trand\t" + seed + "\t5\t\t1\t\n";
    for (const auto& [name, v] : {std::pair{std::string("pm"), pm[static_cast<std::size_t>(s)]},
                                  std::pair{std::string("rand"), rand[static_cast<std::size_t>(s)]}}) {
      fs::create_directories(d("runs/" + name + seed));
      test::spit(d("runs/" + name + seed + "/summary.json"), "{}\n");
      test::spit(d("runs/" + name + seed + "/metrics.csv"),
                 "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier\n"
                 "30,9,3,0.5,10,1,0.01,,\n60,8,3,0.5,20,2,0.01,nan,0.2\n300,6,3,0.9,100,50,0.01," +
                     std::to_string(v) + ",0.1\n");
    }
  }
  test::spit(d("plan.tsv"), plan);
  auto r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  const tools::Anova a = tools::one_way_anova({pm, rand});
  char expect[160];
  std::snprintf(expect, sizeof expect, "office,4,rmse_link_db,5,pm vs rand,3/3,%.4f/%.4f,%.6g,1,4,%.6g\n", tools::mean_ci(pm).mean,
                tools::mean_ci(rand).mean, a.f, a.p);
  const std::string anova = test::slurp(d("report/anova.csv"));
  EXPECT_NE(anova.find(expect), std::string::npos) << "expected " << expect << "in\n" << anova;
  char final_row[96];
  std::snprintf(final_row, sizeof final_row, "| office | 4 | pm | 3 | 6.0000 ± 0.0000 | %.4f ± ", tools::mean_ci(pm).mean);
  EXPECT_NE(test::slurp(d("report/report.md")).find(final_row), std::string::npos) << test::slurp(d("report/report.md"));
  // Anything else in the column is refused like any other number.
  test::spit(d("runs/pm1/metrics.csv"), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier\n"
                                        "300,6,3,0.9,100,50,0.01,-1,0.1\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("runs/pm1/metrics.csv:2: rmse_link_db -1 is not a number in 0..1e9"), std::string::npos) << r.out;
  // A row that stops before the column is not an empty cell.
  test::spit(d("runs/pm1/metrics.csv"), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier\n"
                                        "300,6,3,0.9,100,50,0.01\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("runs/pm1/metrics.csv:2: the row has no rmse_link_db field"), std::string::npos) << r.out;
}

// The empty rmse_link_db commap-sim writes when no test pair has a link (a whole mission
// without one: every pair below the cutoff) is a mission without that number, not a bad file;
// the report has the other numbers.
TEST(ExperimentReport, AMissionWhoseLinkedRmseIsEmptyThroughoutIsReported) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("plan.tsv"), "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n"
                            "1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n");
  fs::create_directories(d("runs/m1"));
  test::spit(d("runs/m1/summary.json"), "{}\n");
  test::spit(d("runs/m1/metrics.csv"), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier\n"
                                       "30,9,3,0.5,10,1,0.01,,\n300,6,3,0.9,100,50,0.01,,\n");
  const auto r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(test::slurp(d("report/final.csv")).find("office,2,pm,1,6.0000,"), std::string::npos)
      << test::slurp(d("report/final.csv"));
}

// A header naming a column twice is refused naming it: which of the two is the metric would be
// a guess (the first was taken, silently).
TEST(ExperimentReport, AHeaderWithAColumnTwiceIsRefusedNamingIt) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("plan.tsv"), "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n"
                            "1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n");
  fs::create_directories(d("runs/m1"));
  test::spit(d("runs/m1/summary.json"), "{}\n");
  test::spit(d("runs/m1/metrics.csv"), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,rmse_db\n"
                                       "300,6,3,0.9,100,50,0.01,5,7\n");
  auto r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("runs/m1/metrics.csv:1: column rmse_db appears twice in the header (columns 2 and 9)"), std::string::npos)
      << r.out;
  test::spit(d("runs/m1/metrics.csv"), "t_s,rmse_db,rmse_db,cover95,readings,distance_m,fit_s\n300,6,3,0.9,100,50,0.01\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("runs/m1/metrics.csv:1: column rmse_db appears twice"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d("report/report.md")));
}

TEST(ExperimentReport, BadFoldersAreRefusedNamingTheProblem) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  auto r = exp("report " + d("absent") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("absent: no such folder"), std::string::npos) << r.out;
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("plan.tsv: cannot open"), std::string::npos) << r.out;
  test::spit(d("plan.tsv"), "not a plan\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("plan.tsv:1: not a plan"), std::string::npos) << r.out;
  test::spit(d("plan.tsv"), "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n");
  r = exp("report " + d("") + " -o " + d("report"));  // planned, never run
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("none of the 1 missions of plan.tsv has a metrics.csv"), std::string::npos) << r.out;
  fs::create_directories(d("runs/m1"));
  test::spit(d("runs/m1/summary.json"), "{}\n");
  test::spit(d("runs/m1/metrics.csv"), "t_s,rmse_db,mean_std_db,readings,distance_m,fit_s\n30,1,1,1,1,0\n60,x,1,1,1,0\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("runs/m1/metrics.csv:3: bad or missing number"), std::string::npos) << r.out;
  // Numbers commap-sim never writes: a negative time or count, and 1e308 (the means overflow).
  for (const auto& [row, what] : std::vector<std::pair<std::string, std::string>>{
           {"60,1,1,-4,1,0", "readings -4 is outside 0..1e9"}, {"60,1,1e308,1,1,0", "mean_std_db 1e308 is outside"},
           {"60,-1e300,1,1,1,0", "rmse_db -1e300 is outside"}, {"60,-0.5,1,1,1,0", "rmse_db -0.5 is outside 0..1e9"},
           {"60,1,-2,1,1,0", "mean_std_db -2 is outside 0..1e9"}}) {
    test::spit(d("runs/m1/metrics.csv"), "t_s,rmse_db,mean_std_db,readings,distance_m,fit_s\n30,1,1,1,1,0\n" + row + "\n");
    r = exp("report " + d("") + " -o " + d("report"));
    EXPECT_EQ(r.status, 1) << row;
    EXPECT_NE(r.out.find("runs/m1/metrics.csv:3: " + what), std::string::npos) << r.out;
  }
  test::spit(d("runs/m1/metrics.csv"), "t_s,rmse_db,mean_std_db,readings,distance_m,fit_s\n-30,1,1,1,1,0\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_NE(r.out.find("runs/m1/metrics.csv:2: t_s -30 is outside"), std::string::npos) << r.out;
  test::spit(d("runs/m1/metrics.csv"), "a,b\n1,2\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("not commap-sim's metrics.csv"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d("report/report.md")));
}

}  // namespace
