// Usage errors of every program against the careless inputs of issue 21: the message starts with
// the program's name and exits 2 (CLI11's own said neither whose it was), whole numbers say so,
// an empty output name is refused naming the option, and commap-map fit on one signal level.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "tests/tools/run_tool.hpp"

namespace {

using commap::test::run_tool;

bool built(const std::string& name) { return std::filesystem::exists(commap::test::tool_path(name)); }

TEST(CarelessCli, EveryProgramsUsageErrorsNameTheProgramAndExitTwo) {
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"commap-sim", "--no-such-flag"},       {"commap-map", "fit --no-such-flag"},
      {"commap-world", "info --no-such-flag"}, {"commap-plan", "--no-such-flag"},
      {"commap-experiment", "plan"},           {"commap-rssi", "--no-such-flag"},
      {"commap-team", "--no-such-flag"},       {"commap-sitl", "--no-such-flag"},
      {"kobuki-dump", "--no-such-flag"},       {"commap", "--no-such-flag"}};
  for (const auto& [name, args] : runs) {
    if (!built(name)) continue;
    const auto r = run_tool(name, args);
    EXPECT_EQ(r.status, 2) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(name + ": ", 0), 0u) << name << " " << args << "\n" << r.out;
  }
}

TEST(CarelessCli, WholeNumberOptionsSaySoInsteadOfAnOutOfRangeValueThatIsInRange) {
  // Issue 21, case 4: "Value 1.5 not in range 1 to 256", "Value 1e3 not in range 1 to 1024".
  if (!built("commap-map") || !built("commap-experiment")) GTEST_SKIP() << "not built";
  auto r = run_tool("commap-map", "fit --inducing 1.5 --data x.csv -o x.cmap");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-map: --inducing: must be a whole decimal number from 1 to 256, got '1.5'"), std::string::npos)
      << r.out;
  r = run_tool("commap-experiment", "run --jobs 1e3 jobs.txt");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-experiment: --jobs: must be a whole decimal number from 1 to 1024, got '1e3'"),
            std::string::npos)
      << r.out;
  // Still within the range when whole.
  r = run_tool("commap-map", "fit --inducing 300 --data x.csv -o x.cmap");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("from 1 to 256, got '300'"), std::string::npos) << r.out;
}

// Each (program, arguments, start of the message): exit 2 and the output starting so; programs
// not built are passed over.
void expect_usage_errors(const std::vector<std::tuple<std::string, std::string, std::string>>& runs) {
  for (const auto& [name, args, expect] : runs) {
    if (!built(name)) continue;
    const auto r = run_tool(name, args);
    EXPECT_EQ(r.status, 2) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(expect, 0), 0u) << name << " " << args << "\n" << r.out;
  }
}

// Found by the careless-user review (round 5): the decimal options bounded by CLI11's Range
// printed their bounds with six decimals ("commap-map: --threshold: Value 1e308 not in range
// -200.000000 to 50.000000"), unlike every other range message of the tools.
TEST(CarelessCli, DecimalRangesSayTheirBoundsAsGiven) {
  const std::vector<std::tuple<std::string, std::string, std::string>> runs = {
      {"commap-map", "score m.cmap --data t.csv --threshold 1e308",
       "commap-map: --threshold: must be a decimal number from -200 to 50, got '1e308'"},
      {"commap-team", "--team-key k --seconds -1", "commap-team: --seconds: must be a decimal number from 0 to 1e+07, got '-1'"},
      {"kobuki-dump", "--device /dev/null --seconds 2e9",
       "kobuki-dump: --seconds: must be a decimal number from 0 to 1e+09, got '2e9'"}};
  expect_usage_errors(runs);
  // In range still runs on to the next check (here: the missing map).
  if (built("commap-map")) {
    EXPECT_EQ(run_tool("commap-map", "score m.cmap --data t.csv --threshold -0").status, 1);
  }
}

// Found by the careless-user review (round 5): a misspelt subcommand (commap-map fitt,
// commap-world help) was "A subcommand is required", as if none had been given.
TEST(CarelessCli, AnUnknownSubcommandIsNamed) {
  const std::vector<std::tuple<std::string, std::string, std::string>> runs = {
      {"commap-map", "fitt --data r.csv -o m.cmap",
       "commap-map: unknown subcommand 'fitt' (expected one of fit, predict, render, readings, serve, score, info)"},
      {"commap-world", "help", "commap-world: unknown subcommand 'help' (expected one of info, render, sample, generate)"},
      {"commap-experiment", "plans --grid small", "commap-experiment: unknown subcommand 'plans' (expected one of plan, run, report)"}};
  expect_usage_errors(runs);
  if (built("commap-map")) {
    EXPECT_EQ(run_tool("commap-map", "").status, 2);  // none at all: still CLI11's message
    EXPECT_EQ(run_tool("commap-map", "info --help").status, 0);
  }
}

TEST(CarelessCli, AnEmptyOutputNameIsRefusedNamingTheOption) {
  // Issue 21, case 9: "commap-map: : cannot replace" named no option.
  commap::test::ScratchDir dir("careless");
  commap::test::spit(dir("r.csv"), "x_src,y_src,x_dst,y_dst,rssi_dbm\n1,1,5,5,-50\n");
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"commap-map", "fit --data " + dir("r.csv") + " -o ''"},
      {"commap-map", "render " + dir("m.cmap") + " --env office --source 1,1 -o ''"},
      {"commap-world", "render -o ''"},
      {"commap-world", "sample -o ''"},
      {"commap-world", "generate --env office -o ''"},
      {"commap-experiment", "plan --grid small -o ''"},
      {"commap-experiment", "report " + dir("") + " -o ''"}};
  for (const auto& [name, args] : runs) {
    if (!built(name)) continue;
    const auto r = run_tool(name, args);
    EXPECT_EQ(r.status, 2) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(name + ": --out", 0), 0u) << name << " " << args << "\n" << r.out;  // or --out-jobs
    EXPECT_NE(r.out.find(": an empty file name"), std::string::npos) << name << " " << args << "\n" << r.out;
  }
}

TEST(CarelessCli, FitOnReadingsAllAtOneStrongLevelGivesAMap) {
  // Issue 21, case 8: a few hundred varied pairs all at -10, 0 or -20 dBm failed with "fit
  // failed (numeric failures: 1)" and no cause.
  if (!built("commap-map")) GTEST_SKIP() << "commap-map is not built";
  commap::test::ScratchDir dir("careless");
  for (const char* level : {"-10", "0", "-20"}) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> ux(1.0, 79.0), uy(1.0, 29.0);
    std::ostringstream csv;
    csv << "x_src,y_src,x_dst,y_dst,rssi_dbm\n";
    for (int i = 0; i < 300; ++i) csv << ux(rng) << "," << uy(rng) << "," << ux(rng) << "," << uy(rng) << "," << level << "\n";
    commap::test::spit(dir("r.csv"), csv.str());
    for (const std::string env : {"", " --env office"}) {
      const auto r = run_tool("commap-map", "fit --data " + dir("r.csv") + " -o " + dir("m.cmap") + env);
      EXPECT_EQ(r.status, 0) << level << env << "\n" << r.out;
      EXPECT_TRUE(std::filesystem::exists(dir("m.cmap"))) << level << env;
      std::filesystem::remove(dir("m.cmap"));
    }
  }
}

}  // namespace
