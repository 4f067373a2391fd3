// commap-sim's command line (tools/commap-sim/options.hpp): defaults, the strict number
// parsers, the checks between flags and --out; the same refusals again through the program
// itself when it is built.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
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

// check_options's refusal, its message; it must be a usage error (commap-sim and commap-sitl
// exit 2 with it). "(accepted)" when the options pass.
std::string refusal(const SimOptions& o) {
  const Status s = check_options(o);
  if (s) return "(accepted)";
  EXPECT_EQ(s.error().kind, Error::Kind::kUsage) << s.error().message;
  return s.error().message;
}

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
  EXPECT_EQ(p.options.mean, estimation::MeanKind::kMapAware);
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
  EXPECT_EQ(o.mean, estimation::MeanKind::kConstant);
}

TEST(SimCli, BadValuesAreUsageErrors) {
  const std::vector<std::vector<std::string>> bad = {
      {"--robots", "0"},        {"--robots", "99"},        {"--robots", "3"},  // PM needs pairs
      {"--loss", "1.5"},        {"--loss", "nan"},         {"--loss", "-0.1"},  {"--loss", "inf"},
      {"--kill", "7@3"},        {"--kill", "1@31"},        {"--kill", "1"},     {"--kill", "x@1"},
      {"--kill", "1@2", "--kill", "1@3"},                  {"--minutes", "-1"}, {"--minutes", "0"}, {"--minutes", "1e-300"}, {"--minutes", "0.00099"},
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
  EXPECT_NE(refusal(o).find("--kill 7@3: there is no robot 7 in a team of 4"), std::string::npos)
      << refusal(o);
  o.kills.clear();
  o.loss = std::nan("");
  EXPECT_NE(refusal(o).find("--loss"), std::string::npos);
  o.loss = 0.0;
  o.robots = 3;
  EXPECT_NE(refusal(o).find("even"), std::string::npos);
  o.strategy = firmware::Strategy::kRand;
  EXPECT_TRUE(check_options(o).ok()) << refusal(o);
  EXPECT_FALSE(parse_kill("@3"));
  EXPECT_FALSE(parse_kill("64@3"));
  EXPECT_FALSE(parse_kill("1@nan"));
  ASSERT_TRUE(parse_kill("3@0.5"));
  EXPECT_EQ(parse_kill("3@0.5")->robot, 3);
}

TEST(SimCli, TheChecksBetweenFlagsReturnAStatusOfKindUsage) {
  // Issue 21: check_options returned a string, empty when the options passed, and each caller
  // chose the exit code. It is a Status now, its Error of kind kUsage: exit 2 through
  // tools::exit_status, in commap-sim and in commap-sitl, with the message as it was.
  SimOptions o;
  const Status ok = check_options(o);
  EXPECT_TRUE(ok.ok());
  o.robots = 3;
  const Status odd = check_options(o);
  ASSERT_FALSE(odd.ok());
  EXPECT_EQ(odd.error().kind, Error::Kind::kUsage);
  EXPECT_EQ(tools::exit_status(odd.error()), tools::kExitUsage);
  EXPECT_EQ(odd.error().message, "--robots: PM pairs a leader with a follower, so it needs an even team; got 3");
  EXPECT_EQ(parse({"--robots", "3"}).code, std::optional<int>(tools::kExitUsage));
  EXPECT_EQ(parse({"--robots", "2"}).code, std::nullopt);
}

TEST(SimCli, RmGroupsDefaultToTheSeedsAndAreChecked) {
  Parsed p = parse({"--strategy", "rm", "--robots", "6"});
  ASSERT_FALSE(p.code);
  EXPECT_EQ(p.options.strategy, firmware::Strategy::kRm);
  EXPECT_EQ(p.options.group, 0);
  EXPECT_EQ(rm_group(p.options), 3);  // RM-3: two groups of three
  p.options.robots = 4;
  EXPECT_EQ(rm_group(p.options), 2);  // RM-2: two groups of two
  p.options.robots = 3;
  EXPECT_EQ(rm_group(p.options), 3);  // up to 3 robots: one group
  EXPECT_EQ(rm_leader_of(4, 3), 3);
  EXPECT_EQ(rm_leader_of(2, 3), 0);
  p = parse({"--strategy", "rm", "--robots", "4", "--group", "4"});
  ASSERT_FALSE(p.code);
  EXPECT_EQ(rm_group(p.options), 4);  // RM-4: one leader and three followers
  SimOptions o;
  o.strategy = firmware::Strategy::kRm;
  o.robots = 6;
  o.group = 2;  // three groups: more than the seed's two leaders
  EXPECT_NE(refusal(o).find("at most 2"), std::string::npos) << refusal(o);
  o.robots = 5;
  o.group = 4;  // a last group of one robot: a leader without followers
  EXPECT_NE(refusal(o).find("the last of 1"), std::string::npos) << refusal(o);
  o.robots = 8;
  o.group = 7;
  EXPECT_NE(refusal(o).find("--group: 7 is outside 2..6"), std::string::npos) << refusal(o);
  o.robots = 1;
  o.group = 0;  // the default group: the message is about the team, not a --group not given
  EXPECT_NE(refusal(o).find("--robots: RM groups a leader with followers, so it needs 2 or more; got 1"), std::string::npos)
      << refusal(o);
  o.robots = 4;
  o.group = 5;  // more than the team: refused, not run as RM-4
  EXPECT_EQ(refusal(o), "--group: 5 is more than the team's 4 robots");
  o.strategy = firmware::Strategy::kPm;
  o.robots = 4;
  o.group = 2;
  EXPECT_EQ(refusal(o), "--group: only with --strategy rm");
  for (const auto& args : std::vector<std::vector<std::string>>{{"--strategy", "rm", "--group", "x"},
                                                                 {"--strategy", "rm", "--robots", "6", "--group", "1"},
                                                                 {"--group", "2"},
                                                                 {"--strategy", "rm", "--graph-cell", "5"},
                                                                 {"--graph-range", "20"}}) {
    const Parsed bad = parse(args);
    ASSERT_TRUE(bad.code);
    EXPECT_EQ(*bad.code, tools::kExitUsage);
  }
}

TEST(SimCli, OutMustBeAFolder) {
  commap::test::ScratchDir dir("sim-cli");
  commap::test::spit(dir("file"), "x");
  const Status e = prepare_out_dir(dir("file"));
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("is not a folder"), std::string::npos) << e.error().message;
  EXPECT_TRUE(prepare_out_dir(dir("new/deeper")));
  EXPECT_TRUE(std::filesystem::is_directory(dir("new/deeper")));
  EXPECT_TRUE(prepare_out_dir(dir("new/deeper")));  // an existing folder is fine
  const Status sub = prepare_out_dir(dir("file/sub"));
  ASSERT_FALSE(sub);
  EXPECT_NE(sub.error().message, "");
}

TEST(SimCli, CountsAreStrictDecimals) {
  // CLI11's own integer parsing took 0x4 and " 4" as 4.
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--robots", "0x4"}, {"--robots", " 4"}, {"--robots", "2.5"}, {"--robots", "+4"},
           {"--fit-evaluations", "0x4"}, {"--fit-evaluations", "0"}, {"--fit-evaluations", "1001"}}) {
    const Parsed p = parse(args);
    ASSERT_TRUE(p.code) << args[0] << " '" << args[1] << "'";
    EXPECT_EQ(*p.code, tools::kExitUsage) << args[0] << " '" << args[1] << "'";
  }
  const Parsed p = parse({"--robots", "8", "--fit-evaluations", "1000"});
  ASSERT_FALSE(p.code);
  EXPECT_EQ(p.options.robots, 8);
  EXPECT_EQ(p.options.fit_evaluations, 1000);
}

TEST(SimCli, AnOutputThatWouldOverwriteAnInputIsNamed) {
  commap::test::ScratchDir dir("sim-cli");
  commap::test::spit(dir("map.png"), "image");
  commap::test::spit(dir("other.png"), "image");
  const Status e = out_dir_overwrites_input(dir("."), {dir("m.yaml"), dir("map.png"), ""});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("map.png would overwrite the input " + dir("map.png")), std::string::npos)
      << e.error().message;
  EXPECT_TRUE(out_dir_overwrites_input(dir("."), {dir("other.png")}));
  EXPECT_TRUE(out_dir_overwrites_input(dir("nonexistent"), {dir("map.png")}));
}

TEST(SimCli, RemoveOutputsTakesOnlyTheOutputs) {
  commap::test::ScratchDir dir("sim-cli");
  for (const char* name : kOutputNames) commap::test::spit(dir(name), "old");
  commap::test::spit(dir("office.yaml"), "keep");
  remove_outputs(dir("."));
  EXPECT_EQ(dir.entries(), 1u);
  EXPECT_EQ(commap::test::slurp(dir("office.yaml")), "keep");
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

// The folder holds none of the outputs (and no temporary file: nothing at all).
void expect_empty_folder(const std::string& dir, const std::string& why) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ADD_FAILURE() << why << ": left " << e.path();
    ++n;
  }
  EXPECT_EQ(n, 0u) << why;
}

TEST_F(SimProgram, HexOrBlankCountsExitTwo) {
  for (const std::string args : {"--robots 0x4", "--robots ' 4'", "--fit-evaluations 0x4"}) {
    const auto r = commap::test::run_tool("commap-sim", args + " --quiet --minutes 0.5");
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("must be a whole decimal number"), std::string::npos) << args << "\n" << r.out;
  }
}

TEST_F(SimProgram, AMissionWithNoReadingsExitsOneInsteadOfAborting) {
  // The merged map was never fitted and saving it tripped an Eigen assertion (abort).
  commap::test::ScratchDir dir("sim-prog");
  for (const std::string args :
       {"--loss 1 --robots 2 --minutes 0.5", "--robots 2 --minutes 0.001"}) {  // the shortest mission
    const auto r = commap::test::run_tool("commap-sim", args + " --quiet --out " + dir("out"));
    EXPECT_EQ(r.status, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("the team took no readings"), std::string::npos) << args << "\n" << r.out;
    expect_empty_folder(dir("out"), args);
  }
}

TEST_F(SimProgram, AnUnwritableOutFailsBeforeTheMission) {
  // ulimit -f 0: no file in --out can take a byte; the run says so at once (a 600-minute
  // mission would otherwise run to its end before finding out).
  commap::test::ScratchDir dir("sim-prog");
  const auto r = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes 600 --out " + dir("out"),
                                        commap::test::full_disk(0));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--out " + dir("out") + ": cannot write a file there"), std::string::npos) << r.out;
  expect_empty_folder(dir("out"), "probe");
}

// An earlier run's whole set in `dir` (each file's text names it), to see that a failed or
// stopped run leaves it as it was.
void write_earlier_set(const commap::test::ScratchDir& dir) {
  std::filesystem::create_directories(dir("out"));
  for (const char* name : kOutputNames) commap::test::spit(dir("out/") + name, std::string("earlier ") + name);
}
void expect_earlier_set(const commap::test::ScratchDir& dir, const std::string& why) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir("out"))) ++n;
  EXPECT_EQ(n, kOutputNames.size()) << why << ": a file was added or removed";
  for (const char* name : kOutputNames)
    EXPECT_EQ(commap::test::slurp(dir("out/") + name), std::string("earlier ") + name) << why << ": " << name;
}

TEST_F(SimProgram, ADiskFullWhileWritingLeavesTheEarlierSetWhole) {
  // Issue 21, case 3. 4 blocks (2 KB): metrics.csv fits, map.cmap does not. The earlier set's
  // map.cmap was deleted before the mission, while the message said it was left as it was; now
  // the new set is written beside it and moved in only when whole.
  commap::test::ScratchDir dir("sim-prog");
  write_earlier_set(dir);
  const auto r = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --out " + dir("out"),
                                        commap::test::full_disk(4));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("left as it was"), std::string::npos) << r.out;
  // The failing output is named once, as itself (not its staging copy), not "PATH: cannot write: PATH: ...".
  const auto first = r.out.find(dir("out/map.cmap"));
  ASSERT_NE(first, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(dir("out/map.cmap"), first + 1), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(".commap-sim-new"), std::string::npos) << r.out;
  expect_earlier_set(dir, "full disk");
}

TEST_F(SimProgram, ARunWithNoReadingsLeavesTheEarlierSetWhole) {
  // Issue 21, case 2: the earlier set was deleted and the message said "nothing written".
  commap::test::ScratchDir dir("sim-prog");
  write_earlier_set(dir);
  const auto r = commap::test::run_tool("commap-sim", "--quiet --loss 1 --robots 2 --minutes 0.5 --out " + dir("out"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("nothing written to " + dir("out") + " (what it held is left as it was)"), std::string::npos)
      << r.out;
  expect_earlier_set(dir, "no readings");
  // A run that succeeds replaces the whole set and leaves no staging folder.
  const auto ok = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --out " + dir("out"));
  ASSERT_EQ(ok.status, 0) << ok.out;
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir("out"))) ++n;
  EXPECT_EQ(n, kOutputNames.size());
  for (const char* name : kOutputNames)
    EXPECT_NE(commap::test::slurp(dir("out/") + name), std::string("earlier ") + name) << name;
}

TEST_F(SimProgram, ASignalNoRobotCanHearIsRefusedBeforeTheMission) {
  // Issue 21, case 1: the whole mission ran, then the message blamed --minutes and --loss.
  for (const std::string args : {"--signal p_d0_dbm=-100", "--signal cutoff_dbm=-30"}) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = commap::test::run_tool("commap-sim", args + " --quiet --minutes 600 --out /nonexistent/never");
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("commap-sim: --signal: p_d0_dbm"), std::string::npos) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("is not above cutoff_dbm"), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find("--minutes"), std::string::npos) << args << "\n" << r.out;
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20)) << args;
  }
  // Just above the cutoff still runs.
  commap::test::ScratchDir dir("sim-prog");
  const auto r = commap::test::run_tool(
      "commap-sim", "--signal cutoff_dbm=-39 --quiet --robots 2 --minutes 0.1 --out " + dir("out"));
  EXPECT_NE(r.status, 2) << r.out;
  EXPECT_EQ(r.out.find("not above"), std::string::npos) << r.out;
}

TEST_F(SimProgram, ValuesOutOfRangeAreQuotedAsGiven) {
  // Issue 21, case 4: "--minutes: 600 is outside (0, 600]" for 600.0001; 1e-400 "must be a
  // finite decimal number".
  auto r = commap::test::run_tool("commap-sim", "--minutes 600.0001");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-sim: --minutes: 600.0001 is outside [0.001, 600]"), std::string::npos) << r.out;
  r = commap::test::run_tool("commap-sim", "--loss 1e-400");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-sim: --loss: '1e-400' is too close to zero to represent"), std::string::npos) << r.out;
  r = commap::test::run_tool("commap-sim", "--loss 1e400");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("'1e400' is too large to represent"), std::string::npos) << r.out;
}

TEST_F(SimProgram, AMissionShorterThanOneLoopPeriodIsRefusedUpFront) {
  // Issue 21: --minutes 1e-300 was taken, ran the 10 s final merge and ended "took no readings"
  // (exit 1). The least is one 20 ms loop period rounded up, 0.001 (AMissionWithNoReadings...
  // runs it); below it the mission is refused before anything runs, as 0 is.
  commap::test::ScratchDir dir("sim-prog");
  // 0.000333: just under one 20 ms period; 0.0009 was printed 9e-04 (round 6 of the review).
  for (const std::string m : {"1e-300", "0.000333", "0.00099", "0.0009"}) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes " + m + " --out " + dir("out"));
    EXPECT_EQ(r.status, 2) << m << "\n" << r.out;
    EXPECT_EQ(r.out, "commap-sim: --minutes: " + m + " is outside [0.001, 600]\n") << m;
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5)) << m;
    EXPECT_FALSE(std::filesystem::exists(dir("out"))) << m;
  }
  SimOptions o;
  o.minutes = kMinMinutes;
  EXPECT_TRUE(check_options(o).ok()) << refusal(o);
  o.minutes = std::nextafter(kMinMinutes, 0.0);
  EXPECT_EQ(refusal(o), "--minutes: 0.0009999999999999998 is outside [0.001, 600]");
}

TEST_F(SimProgram, WorldErrorsKeepTheirMessagesAndExitCodes) {
  // SimWorld::load returns the Error and its kind; commap-sim prints it after its name and
  // exits with the kind's code, byte for byte as when load printed and set an int.
  commap::test::ScratchDir dir("sim-prog");
  const std::string out = " --quiet --out " + dir("out");
  auto r = commap::test::run_tool("commap-sim", "--env atlantis" + out);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out,
            "commap-sim: --env: unknown environment 'atlantis': expected one of office, cluttered, willow, grass, or a "
            "map file ending in .yaml\n");
  r = commap::test::run_tool("commap-sim", "--env " + dir("missing.yaml") + out);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out, "commap-sim: --env: map YAML: " + dir("missing.yaml") + ": cannot open: No such file or directory\n");
  r = commap::test::run_tool("commap-sim", "--signal path_loss=-2" + out);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out, "commap-sim: --signal path_loss=-2: signal.path_loss: must be a number > 0 and <= 20, got -2\n");
  r = commap::test::run_tool("commap-sim", "--signal-file " + dir("missing.toml") + out);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out, "commap-sim: --signal-file: " + dir("missing.toml") +
                       ": cannot open: No such file or directory (signal parameter file)\n");
  EXPECT_FALSE(std::filesystem::exists(dir("out")));  // refused before --out is made
}

TEST_F(SimProgram, ARandTeamOfOneIsRefusedUpFront) {
  // A RAND robot alone never takes a reading (a reading is the signal between two teammates):
  // every such run failed at its end with "took no readings".
  const auto r = commap::test::run_tool("commap-sim", "--strategy rand --robots 1 --minutes 600 --quiet");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-sim: --robots: RAND measures the signal between teammates, so it needs 2 or more; got 1"),
            std::string::npos)
      << r.out;
}

TEST_F(SimProgram, KillingEveryRobotBeforeTheFirstMergeSaysSo) {
  // The message was "the team took no readings" (too short a --minutes, or --loss).
  commap::test::ScratchDir dir("sim-prog");
  const auto r = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes 1 --kill 0@0 --kill 1@0.4 --out " +
                                                          dir("out"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--kill stopped every robot (the last at minute 0.4) before the team's map merged any of their "
                       "readings (it merges every 0.5 minutes)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("took no readings"), std::string::npos) << r.out;
}

TEST_F(SimProgram, OutInTheMapsFolderMustNotOverwriteItsImage) {
  commap::test::ScratchDir dir("sim-prog");
  const auto world = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --out " + dir("w"));
  ASSERT_EQ(world.status, 0) << world.out;
  // A map whose image is called map.png, as the simulator's own picture is.
  std::filesystem::copy_file(dir("w/map.png"), dir("map.png"));
  commap::test::spit(dir("m.yaml"), "image: map.png\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const std::string before = commap::test::slurp(dir("map.png"));
  const auto r = commap::test::run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --env " + dir("m.yaml") +
                                                          " --out " + dir("."));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("would overwrite the input"), std::string::npos) << r.out;
  EXPECT_EQ(commap::test::slurp(dir("map.png")), before);
}

// Runs the program, sends `sig` (`times` times in a row) once it has printed its first progress
// line (the mission is running), and gives its exit status and output.
commap::test::ToolRun run_interrupted(int sig, const std::vector<std::string>& args, int times = 1) {
  commap::test::ToolRun r;
  int fds[2];
  if (::pipe(fds) != 0) return r;
  const std::string exe = commap::test::tool_path("commap-sim").string();
  std::vector<std::string> argv_s = {exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // A SIGINT ignored by whoever started the tests (a background job) would stay ignored in
    // the program, by design; the test wants the default, which the program then catches.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  char buf[4096];
  bool sent = false;
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) {
    r.out.append(buf, static_cast<std::size_t>(n));
    if (!sent && r.out.find("\nt ") != std::string::npos) {
      for (int i = 0; i < times; ++i) ::kill(pid, sig);
      sent = true;
    }
  }
  ::close(fds[0]);
  int st = 0;
  ::waitpid(pid, &st, 0);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST_F(SimProgram, CtrlCStopsTheMissionAndLeavesTheEarlierSetAsItWas) {
  // A 120-minute mission runs for tens of seconds; the signal comes at its first minute. Issue
  // 21, case 2: the earlier set was deleted while the message said "nothing written".
  for (const auto& [sig, code] : {std::pair<int, int>{SIGINT, 130}, {SIGTERM, 143}}) {
    commap::test::ScratchDir dir("sim-prog");
    write_earlier_set(dir);
    const auto r = run_interrupted(sig, {"--robots", "2", "--minutes", "120", "--out", dir("out")});
    EXPECT_EQ(r.status, code) << sig << "\n" << r.out;  // exited, not killed (that gives -1)
    EXPECT_NE(r.out.find("interrupted at"), std::string::npos) << sig << "\n" << r.out;
    EXPECT_NE(r.out.find("nothing written"), std::string::npos) << sig << "\n" << r.out;
    EXPECT_NE(r.out.find("left as it was"), std::string::npos) << sig << "\n" << r.out;
    expect_earlier_set(dir, std::to_string(sig));
  }
  // Into an empty folder: nothing at all.
  commap::test::ScratchDir dir("sim-prog");
  std::filesystem::create_directories(dir("out"));
  const auto r = run_interrupted(SIGINT, {"--robots", "2", "--minutes", "120", "--out", dir("out")});
  EXPECT_EQ(r.status, 130) << r.out;
  expect_empty_folder(dir("out"), "empty");
}

TEST_F(SimProgram, AnInterruptDeliveredTwiceStopsItAsOnceDoes) {
  // `timeout -s INT` and GNU parallel signal the program and its process group: two SIGINTs
  // at once. The second ended the program at once (killed by the signal, no message) and could
  // leave the staging folder (careless-user review, round 10).
  commap::test::ScratchDir dir("sim-prog");
  write_earlier_set(dir);
  const auto r = run_interrupted(SIGINT, {"--robots", "2", "--minutes", "120", "--out", dir("out")}, 2);
  EXPECT_EQ(r.status, 130) << r.out;  // exited (killed would be -1)
  EXPECT_NE(r.out.find("nothing written"), std::string::npos) << r.out;
  expect_earlier_set(dir, "twice");
  EXPECT_FALSE(std::filesystem::exists(dir("out/.commap-sim-new")));
}

TEST_F(SimProgram, AClosedStdoutStillWritesTheOutputsAndSaysSo) {
  // `commap-sim | head -c 1`: SIGPIPE killed the run before it wrote anything.
  commap::test::ScratchDir dir("sim-prog");
  const std::string cmd = "{ " + commap::test::tool_path("commap-sim").string() + " --robots 2 --minutes 0.5 --out " +
                          dir("out") + " 2>" + dir("err") + "; echo $? >" + dir("rc") + "; } | head -c 1 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(commap::test::slurp(dir("rc")), "1\n");
  EXPECT_NE(commap::test::slurp(dir("err")).find("standard output: write failed"), std::string::npos)
      << commap::test::slurp(dir("err"));
  for (const char* name : kOutputNames)
    EXPECT_TRUE(std::filesystem::exists(dir("out/") + name)) << name;
}
TEST_F(SimProgram, TheProgressLineShowsNoScoreBeforeTheFirstFit) {
  // Every robot off at once: the team never fits a map, and the progress line said
  // "RMSE 0.00 dB", a perfect score.
  commap::test::ScratchDir dir("sim-prog");
  const auto r = commap::test::run_tool(
      "commap-sim", "--robots 2 --minutes 0.5 --kill 0@0 --kill 1@0 --out " + dir("out"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("RMSE      - dB  mean std     - dB"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("RMSE   0.00"), std::string::npos) << r.out;
}

TEST_F(SimProgram, ABadSignalSettingIsNamedOnce) {
  const auto r = commap::test::run_tool("commap-sim", "--quiet --signal foo=1 --minutes 0.5");
  EXPECT_EQ(r.status, 2) << r.out;
  const auto first = r.out.find("--signal foo=1");
  ASSERT_NE(first, std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--signal foo=1", first + 1), std::string::npos) << r.out;
}

TEST_F(SimProgram, TheRealisticSignalRunsAndTheSummaryCarriesCoverageAndBrier) {
  commap::test::ScratchDir dir("sim-prog");
  const auto r = commap::test::run_tool(
      "commap-sim", "--quiet --robots 2 --minutes 1.5 --signal realistic --signal shadow_sd_db=5 --out " + dir("out"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string csv = commap::test::slurp(dir("out/metrics.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier");
  const std::string summary = commap::test::slurp(dir("out/summary.json"));
  for (const char* key : {"\"cover95\": 0.", "\"brier\": 0.", "\"realistic\"", "\"shadow_sd_db=5\""})
    EXPECT_NE(summary.find(key), std::string::npos) << key << "\n" << summary;
  // A realistic key without the preset is named, with what to do.
  const auto bad = commap::test::run_tool("commap-sim", "--quiet --signal shadow_sd_db=5 --minutes 0.5");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("give --signal realistic first"), std::string::npos) << bad.out;
}

}  // namespace
