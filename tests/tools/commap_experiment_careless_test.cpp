// commap-experiment against the careless inputs of issue 21 (cases 10 to 15): a job file onto
// plan.tsv, a second plan over another plan's results, a --sim that is a folder, an unknown grid
// name, unfinished and cut metrics.csv files, and a linked RMSE that fewer runs than the cell's have.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/tools/run_tool.hpp"

namespace {

using namespace commap;
namespace fs = std::filesystem;

test::ToolRun exp(const std::string& args) { return test::run_tool("commap-experiment", args); }

bool built() { return fs::exists(test::tool_path("commap-experiment")) && fs::exists(test::tool_path("commap-sim")); }
#define REQUIRE_BUILT() \
  if (!built()) GTEST_SKIP() << "build/commap-experiment and build/commap-sim are not built (make)"

const char* kPlanHeader = "job\tname\tenv\trobots\tstrategy\tseed\tminutes\tvariant\tgrid\trows\n";
const char* kMetricsHeader = "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier\n";

// A hand-made finished mission (summary.json is the last file of commap-sim's set).
void mission(const test::ScratchDir& d, const std::string& name, const std::string& rows, bool finished = true) {
  fs::create_directories(d("runs/" + name));
  test::spit(d("runs/" + name + "/metrics.csv"), kMetricsHeader + rows);
  if (finished) test::spit(d("runs/" + name + "/summary.json"), "{}\n");
}

TEST(ExperimentCareless, AJobFileNamedAsThePlanIsRefused) {
  // Case 10: -o DIR/plan.tsv wrote the job file over the plan; report then failed.
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  for (const std::string& out : {d("plan.tsv"), d("./x/../plan.tsv")}) {
    const auto r = exp("plan --grid small -o " + out);
    EXPECT_EQ(r.status, 1) << out << "\n" << r.out;
    EXPECT_NE(r.out.find("is the experiment's own " + d("plan.tsv")), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d("plan.tsv"))) << out;
  }
  // With --dir elsewhere, a job file called plan.tsv is no clash.
  const auto r = exp("plan --grid small -o " + d("plan.tsv") + " --dir " + d("exp"));
  EXPECT_EQ(r.status, 0) << r.out;
}

TEST(ExperimentCareless, PlanningAnotherGridOverFinishedMissionsIsRefused) {
  // Case 11: planned again with other minutes, run said "all missions done" and report showed
  // the old results as the new grid.
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("a.toml"), "runs = 1\nminutes = 5\nenvs = [\"office\"]\nrobots = [2]\nstrategies = [\"pm\"]\n");
  test::spit(d("b.toml"), "runs = 1\nminutes = 7\nenvs = [\"office\"]\nrobots = [2]\nstrategies = [\"pm\"]\n");
  ASSERT_EQ(exp("plan --grid " + d("a.toml") + " -o " + d("jobs.txt")).status, 0);
  const std::string plan_a = test::slurp(d("plan.tsv"));
  // Nothing has run yet: planning another grid is fine.
  ASSERT_EQ(exp("plan --grid " + d("b.toml") + " -o " + d("jobs.txt")).status, 0);
  ASSERT_EQ(exp("plan --grid " + d("a.toml") + " -o " + d("jobs.txt")).status, 0);
  mission(d, "office-r2-pm-s1", "300,6,3,0.9,100,50,0.01,5,0.1\n");
  auto r = exp("plan --grid " + d("b.toml") + " -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("holds the missions of another plan"), std::string::npos) << r.out;
  EXPECT_EQ(test::slurp(d("plan.tsv")), plan_a);
  // The same plan again (run resumes it) is fine.
  r = exp("plan --grid " + d("a.toml") + " -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 0) << r.out;
}

TEST(ExperimentCareless, ASimThatIsAFolderIsRefused) {
  // Case 14: accepted (a folder passes access(X_OK)); every mission then failed.
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  fs::create_directories(d("simdir"));
  const auto r = exp("plan --grid small -o " + d("jobs.txt") + " --sim " + d("simdir"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--sim " + d("simdir") + ": is not a program file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d("jobs.txt")));
}

TEST(ExperimentCareless, AnUnknownGridNameIsBadUsage) {
  // Case 15: exit 1 where every other unknown name is exit 2; a broken grid file stays 1.
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  auto r = exp("plan --grid seedd -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--grid 'seedd': unknown grid"), std::string::npos) << r.out;
  test::spit(d("g.toml"), "runs = \n");
  r = exp("plan --grid " + d("g.toml") + " -o " + d("jobs.txt"));
  EXPECT_EQ(r.status, 1) << r.out;
}

TEST(ExperimentCareless, UnfinishedMissionsAreLeftOutAndListed) {
  // Case 12: a run stopped by SIGTERM left folders with metrics.csv but no summary.json, and
  // report counted them (commap-sim no longer leaves such folders: SimProgram.CtrlC...).
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("plan.tsv"), std::string(kPlanHeader) + "1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n2\tm2\toffice\t2\tpm\t2\t5\t\t1\t\n");
  mission(d, "m1", "300,6,3,0.9,100,50,0.01,5,0.1\n");
  mission(d, "m2", "30,60,3,0.9,100,50,0.01,5,0.1\n", false);
  auto r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1 missions have a metrics.csv but no summary.json"), std::string::npos) << r.out;
  const std::string md = test::slurp(d("report/report.md"));
  EXPECT_NE(md.find("1 of 2 missions"), std::string::npos) << md;
  EXPECT_NE(md.find("Unfinished, left out (a metrics.csv but no summary.json; 1): m2."), std::string::npos) << md;
  EXPECT_NE(md.find("| office | 2 | pm | 1 | 6.0000"), std::string::npos) << md;
  // None finished: refused, saying why.
  fs::remove(d("runs/m1/summary.json"));
  r = exp("report " + d("") + " -o " + d("report2"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("2 have a metrics.csv but no summary.json: they did not finish"), std::string::npos) << r.out;
}

TEST(ExperimentCareless, AMetricsFileCutMidRowIsRefused) {
  // Case 13: averaged in silently (300,6,3,0.9,100,5 read as distance 5 m).
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("plan.tsv"), std::string(kPlanHeader) + "1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n");
  mission(d, "m1", "30,9,3,0.5,10,1,0.01,5,0.1\n300,6,3,0.9,100,5");
  auto r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("runs/m1/metrics.csv:3: the last row has no line end: the file was cut mid-row"), std::string::npos)
      << r.out;
  // Cut and then ended (a row of fewer fields than the header).
  mission(d, "m1", "30,9,3,0.5,10,1,0.01,5,0.1,7\n");
  r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("runs/m1/metrics.csv:2: the row has 10 fields, the header names 9"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d("report/report.md")));
}

// Found by the careless-user review (round 5): a metrics.csv saved again by a spreadsheet (a
// UTF-8 byte order mark before t_s) was refused as "not commap-sim's metrics.csv".
TEST(ExperimentCareless, AMetricsFileWithAByteOrderMarkIsRead) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("plan.tsv"), std::string(kPlanHeader) + "1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n");
  mission(d, "m1", "30,9,3,0.5,10,1,0.01,5,0.1\n300,6,3,0.9,100,5,0.02,4,0.1\n");
  test::spit(d("runs/m1/metrics.csv"), "\xef\xbb\xbf" + std::string(kMetricsHeader) +
                                           "30,9,3,0.5,10,1,0.01,5,0.1\n300,6,3,0.9,100,5,0.02,4,0.1\n");
  const auto r = exp("report " + d("") + " -o " + d("report"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(d("report/report.md"))) << r.out;
  EXPECT_NE(test::slurp(d("report/final.csv")).find("office,2,pm,1,6.0000,"), std::string::npos) << test::slurp(d("report/final.csv"));
}

// Found by the careless-user review (round 5): report given the job file (or /dev/null)
// instead of its folder said "DIR: no such folder" of a file that is there.
TEST(ExperimentCareless, AReportOfAFileSaysItIsNotAFolder) {
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("jobs.txt"), "x\n");
  auto r = exp("report " + d("jobs.txt") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(d("jobs.txt") + ": is not a folder (give the experiment's folder"), std::string::npos) << r.out;
  r = exp("report " + d("none") + " -o " + d("report"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(d("none") + ": no such folder"), std::string::npos) << r.out;
}

TEST(ExperimentCareless, ALinkedRmseFewerRunsHaveSaysHowManyAndNoIntervalForOne) {
  // The mean over the runs that have it was shown with a CI of 0, as if every run had it.
  REQUIRE_BUILT();
  test::ScratchDir d("exp");
  test::spit(d("plan.tsv"), std::string(kPlanHeader) + "1\tm1\toffice\t2\tpm\t1\t5\t\t1\t\n2\tm2\toffice\t2\tpm\t2\t5\t\t1\t\n" +
                                "3\tm3\toffice\t2\tpm\t3\t5\t\t1\t\n");
  mission(d, "m1", "300,6,3,0.9,100,50,0.01,5,0.1\n");
  mission(d, "m2", "300,6,3,0.9,100,50,0.01,,0.1\n");
  mission(d, "m3", "300,6,3,0.9,100,50,0.01,,0.1\n");
  const auto r = exp("report " + d("") + " -o " + d("report"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string md = test::slurp(d("report/report.md"));
  EXPECT_NE(md.find("| 5.0000 ± n/a (1 of 3 runs) |"), std::string::npos) << md;
  EXPECT_NE(test::slurp(d("report/final.csv")).find(",5.0000,,1\n"), std::string::npos) << test::slurp(d("report/final.csv"));
}

}  // namespace
