// commap-sim's command line (tools/commap-sim/options.hpp): defaults, the strict number
// parsers, the checks between flags and --out; the same refusals again through the program
// itself when it is built.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/tools/run_tool.hpp"
#include "tools/commap-sim/options.hpp"
#include "tools/lib/cli.hpp"

namespace {

using namespace commap;
using namespace commap::sim;

struct Parsed {
  std::optional<int> code;
  SimOptions options;
};

Parsed parse(std::vector<std::string> args) {
  args.insert(args.begin(), "commap-sim");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  Parsed p;
  p.code = parse_options(static_cast<int>(argv.size()), argv.data(), &p.options);
  return p;
}

TEST(SimCli, DefaultsAreTheIssuesMainJob) {
  const Parsed p = parse({});
  EXPECT_FALSE(p.code);
  EXPECT_EQ(p.options.env, "office");
  EXPECT_EQ(p.options.robots, 4);
  EXPECT_EQ(p.options.strategy, firmware::Strategy::kPm);
  EXPECT_EQ(p.options.minutes, 30.0);
  EXPECT_EQ(p.options.out_dir, "out/sim");
  EXPECT_EQ(p.options.loss, 0.0);
  EXPECT_EQ(p.options.team_mean, estimation::MeanKind::kMapAware);
  EXPECT_TRUE(p.options.kills.empty());
}

TEST(SimCli, EveryFlagIsRead) {
  const Parsed p = parse({"--env", "cluttered", "--robots", "3", "--strategy", "rand", "--minutes", "2.5", "--seed",
                          "18446744073709551615", "--signal", "20m", "--signal", "noise_sigma_db=2", "--loss", "0.25",
                          "--kill", "2@1.5", "--kill", "0@0", "--pose-noise", "0.1", "--out", "x/y",
                          "--timing-report", "--quiet", "--fit-evaluations", "5", "--mean", "constant"});
  ASSERT_FALSE(p.code);
  const SimOptions& o = p.options;
  EXPECT_EQ(o.env, "cluttered");
  EXPECT_EQ(o.robots, 3);
  EXPECT_EQ(o.strategy, firmware::Strategy::kRand);
  EXPECT_EQ(o.minutes, 2.5);
  EXPECT_EQ(o.seed, 18446744073709551615ULL);
  EXPECT_EQ(o.signal_settings, (std::vector<std::string>{"20m", "noise_sigma_db=2"}));
  EXPECT_EQ(o.loss, 0.25);
  ASSERT_EQ(o.kills.size(), 2u);
  EXPECT_EQ(o.kills[0].robot, 2);
  EXPECT_EQ(o.kills[0].minute, 1.5);
  EXPECT_EQ(o.pose_noise_m, 0.1);
  EXPECT_EQ(o.out_dir, "x/y");
  EXPECT_TRUE(o.timing_report);
  EXPECT_TRUE(o.quiet);
  EXPECT_EQ(o.fit_evaluations, 5);
  EXPECT_EQ(o.team_mean, estimation::MeanKind::kConstant);
}

TEST(SimCli, BadValuesAreUsageErrors) {
  const std::vector<std::vector<std::string>> bad = {
      {"--robots", "0"},        {"--robots", "99"},        {"--robots", "3"},  // PM needs pairs
      {"--loss", "1.5"},        {"--loss", "nan"},         {"--loss", "-0.1"},  {"--loss", "inf"},
      {"--kill", "7@3"},        {"--kill", "1@31"},        {"--kill", "1"},     {"--kill", "x@1"},
      {"--kill", "1@2", "--kill", "1@3"},                  {"--minutes", "-1"}, {"--minutes", "0"},
      {"--minutes", "0x10"},    {"--minutes", "1e9"},      {"--seed", "-1"},    {"--strategy", "greedy"}, {"--mean", "zero"},
      {"--pose-noise", "-1"},   {"--unknown"},             {"--robots"}};
  for (const auto& args : bad) {
    const Parsed p = parse(args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    ASSERT_TRUE(p.code) << joined;
    EXPECT_EQ(*p.code, tools::kExitUsage) << joined;
  }
  EXPECT_EQ(parse({"--help"}).code, std::optional<int>(0));
}

TEST(SimCli, ChecksBetweenFlagsNameTheFlag) {
  SimOptions o;
  o.kills = {{7, 3.0}};
  EXPECT_NE(check_options(o).find("--kill 7@3: there is no robot 7 in a team of 4"), std::string::npos)
      << check_options(o);
  o.kills.clear();
  o.loss = std::nan("");
  EXPECT_NE(check_options(o).find("--loss"), std::string::npos);
  o.loss = 0.0;
  o.robots = 3;
  EXPECT_NE(check_options(o).find("even"), std::string::npos);
  o.strategy = firmware::Strategy::kRand;
  EXPECT_EQ(check_options(o), "");
  EXPECT_FALSE(parse_kill("@3"));
  EXPECT_FALSE(parse_kill("64@3"));
  EXPECT_FALSE(parse_kill("1@nan"));
  ASSERT_TRUE(parse_kill("3@0.5"));
  EXPECT_EQ(parse_kill("3@0.5")->robot, 3);
}

TEST(SimCli, OutMustBeAFolder) {
  commap::test::ScratchDir dir("sim-cli");
  commap::test::spit(dir("file"), "x");
  const std::string e = prepare_out_dir(dir("file"));
  EXPECT_NE(e.find("is not a folder"), std::string::npos) << e;
  EXPECT_EQ(prepare_out_dir(dir("new/deeper")), "");
  EXPECT_TRUE(std::filesystem::is_directory(dir("new/deeper")));
  EXPECT_EQ(prepare_out_dir(dir("new/deeper")), "");  // an existing folder is fine
  EXPECT_NE(prepare_out_dir(dir("file/sub")), "");
}

// ---- the program (skipped until it links) ----

class SimProgram : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(commap::test::tool_path("commap-sim")))
      GTEST_SKIP() << commap::test::tool_path("commap-sim")
                   << " is not built (make)";
  }
};

TEST_F(SimProgram, BadFlagsExitTwoAndNameTheFlag) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"--robots 0", "--robots"},        {"--robots 99", "--robots"}, {"--loss 1.5", "--loss"},
      {"--loss nan", "--loss"},          {"--kill 7@3", "--kill"},    {"--minutes -1", "--minutes"},
      {"--env atlantis --minutes 1", "--env"}};
  for (const auto& [args, flag] : bad) {
    const auto r = commap::test::run_tool("commap-sim", args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(flag), std::string::npos) << args << "\n" << r.out;
  }
}

TEST_F(SimProgram, OutEqualToAFileExitsOne) {
  commap::test::ScratchDir dir("sim-prog");
  commap::test::spit(dir("f"), "x");
  const auto r = commap::test::run_tool("commap-sim", "--minutes 1 --quiet --out " + dir("f"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("is not a folder"), std::string::npos) << r.out;
  EXPECT_EQ(commap::test::slurp(dir("f")), "x");
}

}  // namespace
