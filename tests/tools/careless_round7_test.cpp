// The careless-user review of round 7, through the built programs: outputs through symbolic
// links (files beside an output, a --out folder that is a dangling link, links inside --out),
// replaced outputs keeping their mode, and the messages and exit codes of careless arguments
// (empty file names, an option given twice, --signal settings, --kill, a signal file).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "tests/tools/run_tool.hpp"
#include "tools/commap-sim/options.hpp"

namespace {

using commap::test::run_tool;
using commap::test::slurp;
using commap::test::spit;

bool built(const std::string& name) { return std::filesystem::exists(commap::test::tool_path(name)); }

bool is_link(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

mode_t mode_of(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? st.st_mode & 0777 : 0;
}

// Finding 1: generate -o LINK wrote the YAML through the link but its .pgm beside the link, so
// the YAML the link names pointed at an image that was not beside it.
TEST(CarelessRound7, GenerateWritesTheImageBesideTheFileTheLinkNames) {
  if (!built("commap-world")) GTEST_SKIP() << "not built";
  commap::test::ScratchDir dir("r7-generate");
  std::filesystem::create_directories(dir("real"));
  std::filesystem::create_directories(dir("links"));
  ASSERT_EQ(::symlink("../real/o.yaml", dir("links/o.yaml").c_str()), 0);
  const auto r = run_tool("commap-world", "generate --env office -o " + dir("links/o.yaml"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(is_link(dir("links/o.yaml")));
  EXPECT_TRUE(std::filesystem::exists(dir("real/o.pgm"))) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir("links/o.pgm")));
  // Either name loads: the file itself, and the link (whose image is beside the file it names).
  for (const std::string& yaml : {dir("real/o.yaml"), dir("links/o.yaml")}) {
    const auto info = run_tool("commap-world", "info --env " + yaml + " --pairs 10");
    EXPECT_EQ(info.status, 0) << yaml << "\n" << info.out;
  }
}

// Finding 1: plan -o LINK put plan.tsv and runs/ beside the link; run then looks beside the
// file too.
TEST(CarelessRound7, ExperimentPlanWritesItsFilesBesideTheFileTheLinkNames) {
  if (!built("commap-experiment") || !built("commap-sim")) GTEST_SKIP() << "not built";
  commap::test::ScratchDir dir("r7-plan");
  std::filesystem::create_directories(dir("e1"));
  std::filesystem::create_directories(dir("e2"));
  ASSERT_EQ(::symlink("../e2/jobs.txt", dir("e1/jobs.txt").c_str()), 0);
  const auto r = run_tool("commap-experiment", "plan --grid small -o " + dir("e1/jobs.txt"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(is_link(dir("e1/jobs.txt")));
  EXPECT_TRUE(std::filesystem::exists(dir("e2/jobs.txt")));
  EXPECT_TRUE(std::filesystem::exists(dir("e2/plan.tsv"))) << r.out;
  EXPECT_TRUE(std::filesystem::is_directory(dir("e2/runs"))) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir("e1/plan.tsv")));
  EXPECT_FALSE(std::filesystem::exists(dir("e1/runs")));
}

// Finding 2: --out a dangling link said "cannot create the folder: File exists". commap-sitl
// prepares its --out with the same prepare_out_dir.
TEST(CarelessRound7, AnOutFolderThatIsADanglingLinkIsMadeWhereItPoints) {
  commap::test::ScratchDir dir("r7-dangling");
  ASSERT_EQ(::symlink("made/here", dir("out").c_str()), 0);
  const commap::Status s = commap::sim::prepare_out_dir(dir("out"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(is_link(dir("out")));
  EXPECT_TRUE(std::filesystem::is_directory(dir("made/here")));
  // A link to a folder that cannot be made names the link and its target.
  spit(dir("file"), "x");
  ASSERT_EQ(::symlink(dir("file/sub").c_str(), dir("bad").c_str()), 0);
  const commap::Status b = commap::sim::prepare_out_dir(dir("bad"));
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message.rfind("--out " + dir("bad") + ": cannot create " + dir("file/sub") +
                                        ", the folder the symbolic link names: ",
                                    0),
            0u)
      << b.error().message;
  if (!built("commap-sim")) return;
  ASSERT_EQ(::symlink("sim/run", dir("simout").c_str()), 0);
  const auto r = run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --out " + dir("simout"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(is_link(dir("simout")));
  EXPECT_TRUE(std::filesystem::exists(dir("sim/run/summary.json")));
}

// Findings 3 and 4: a link inside --out was replaced by a regular file, and a replaced output
// lost its mode.
TEST(CarelessRound7, OutputsInTheOutFolderAreWrittenThroughLinksAndKeepTheirMode) {
  if (!built("commap-sim")) GTEST_SKIP() << "not built";
  commap::test::ScratchDir dir("r7-inside");
  std::filesystem::create_directories(dir("out"));
  spit(dir("elsewhere.csv"), "old\n");
  ASSERT_EQ(::symlink("../elsewhere.csv", dir("out/metrics.csv").c_str()), 0);
  ASSERT_EQ(::symlink("../summary-elsewhere.json", dir("out/summary.json").c_str()), 0);  // dangling
  const std::string args = "--quiet --robots 2 --minutes 0.5 --out " + dir("out");
  auto r = run_tool("commap-sim", args);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(is_link(dir("out/metrics.csv")));
  EXPECT_TRUE(is_link(dir("out/summary.json")));
  EXPECT_EQ(slurp(dir("elsewhere.csv")).rfind("t_s,", 0), 0u) << slurp(dir("elsewhere.csv"));
  EXPECT_NE(slurp(dir("summary-elsewhere.json")).find("\"rmse_db\""), std::string::npos);
  ASSERT_EQ(::chmod(dir("out/map.png").c_str(), 0600), 0);
  ASSERT_EQ(::chmod(dir("elsewhere.csv").c_str(), 0640), 0);
  r = run_tool("commap-sim", args);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(mode_of(dir("out/map.png")), 0600u);
  EXPECT_EQ(mode_of(dir("elsewhere.csv")), 0640u);
  EXPECT_TRUE(is_link(dir("out/summary.json")));
}

// Finding 4: a single output too; one with another hard link is replaced atomically under its
// name, with a warning (README.md, "Exit codes").
TEST(CarelessRound7, ASingleOutputKeepsItsModeAndAHardLinkIsSplitWithAWarning) {
  if (!built("commap-world")) GTEST_SKIP() << "not built";
  commap::test::ScratchDir dir("r7-mode");
  spit(dir("r.csv"), "old\n");
  ASSERT_EQ(::chmod(dir("r.csv").c_str(), 0600), 0);
  auto r = run_tool("commap-world", "sample --pairs 10 -o " + dir("r.csv"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(mode_of(dir("r.csv")), 0600u);
  ASSERT_EQ(::link(dir("r.csv").c_str(), dir("other.csv").c_str()), 0);
  r = run_tool("commap-world", "sample --pairs 10 --seed 2 -o " + dir("r.csv"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("commap-world: warning: " + dir("r.csv") + " had 1 other hard link(s)"), std::string::npos) << r.out;
  EXPECT_NE(slurp(dir("r.csv")), slurp(dir("other.csv")));
}

// Findings 6, 7 and 9(d): an empty input name was ignored (--signal-file, --roadmap, --values)
// or failed with exit 1 and no option named ("commap-map: : cannot open").
TEST(CarelessRound7, AnEmptyFileNameIsBadUsageNamingTheOption) {
  commap::test::ScratchDir dir("r7-empty");
  const std::vector<std::tuple<std::string, std::string, std::string>> runs = {
      {"commap-sim", "--signal-file '' --out " + dir("o"), "--signal-file"},
      {"commap-sitl", "--signal-file '' --out " + dir("o"), "--signal-file"},
      {"commap-sitl", "--commap '' --out " + dir("o"), "--commap"},
      {"commap-world", "info --signal-file ''", "--signal-file"},
      {"commap-plan", "--roadmap ''", "--roadmap"},
      {"commap-map", "render m.cmap --env office --source 1,1 -o " + dir("m.png") + " --values ''", "--values"},
      {"commap-map", "fit --data '' -o " + dir("m.cmap"), "--data"},
      {"commap-map", "info ''", "map"},
      {"commap-map", "predict m.cmap --pairs ''", "--pairs"},
      {"commap-map", "score m.cmap --data ''", "--data"},
      {"commap-experiment", "run ''", "jobs"},
      {"commap-experiment", "report '' -o " + dir("rep"), "dir"},
      {"commap-team", "--team-key ''", "--team-key"},
      {"commap-rssi", "--replay ''", "--replay"},
      {"kobuki-dump", "''", "input"}};
  for (const auto& [name, args, option] : runs) {
    if (!built(name)) continue;
    const auto r = run_tool(name, args);
    EXPECT_EQ(r.status, 2) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(name + ": " + option + ": an empty file name", 0), 0u) << name << " " << args << "\n" << r.out;
  }
}

// Finding 9(b): CLI11's "--robots: At Most 1 required but received 2".
TEST(CarelessRound7, AnOptionGivenTwiceSaysSo) {
  const std::vector<std::tuple<std::string, std::string, std::string>> runs = {
      {"commap-sim", "--robots 2 --robots 4", "commap-sim: option --robots given twice (give it once)"},
      {"commap-map", "fit --data a.csv --data b.csv --data c.csv -o m.cmap", "commap-map: option --data given 3 times (give it once)"},
      {"commap-plan", "-o a.json --out b.json", "commap-plan: option --out given twice (give it once)"}};
  for (const auto& [name, args, expect] : runs) {
    if (!built(name)) continue;
    const auto r = run_tool(name, args);
    EXPECT_EQ(r.status, 2) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind(expect, 0), 0u) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.find("At Most"), std::string::npos) << r.out;
  }
}

// Finding 9(c): killing one of two robots at the start blamed --minutes and --loss.
TEST(CarelessRound7, AKillThatLeavesOneRobotIsNamed) {
  if (!built("commap-sim")) GTEST_SKIP() << "not built";
  commap::test::ScratchDir dir("r7-kill");
  const auto r = run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --kill 0@0 --out " + dir("o"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out.rfind("commap-sim: --kill 0@0 left 1 of the 2 robots running before the team's map merged a reading, and a "
                        "reading is the signal between two robots",
                        0),
            0u)
      << r.out;
  EXPECT_EQ(r.out.find("--minutes"), std::string::npos) << r.out;
}

// Findings 5, 9(a) and 9(e): --signal settings through the programs.
TEST(CarelessRound7, SignalSettingsAndFilesAreCheckedAndBlamedRightly) {
  if (!built("commap-sim") || !built("commap-world")) GTEST_SKIP() << "not built";
  commap::test::ScratchDir dir("r7-signal");
  // tx_offset_seed on the command line, in either order.
  for (const std::string order : {"--signal tx_offset_sigma_db=2 --signal tx_offset_seed=3",
                                  "--signal tx_offset_seed=3 --signal tx_offset_sigma_db=2"}) {
    const auto r = run_tool("commap-world", "render " + order + " --source 10,10 -o " + dir("s.png"));
    EXPECT_EQ(r.status, 0) << order << "\n" << r.out;
  }
  auto r = run_tool("commap-world", "render --signal max_dbm=-100 --signal cutoff_dbm=-110 --source 10,10 -o " + dir("s.png"));
  EXPECT_EQ(r.status, 0) << r.out;
  r = run_tool("commap-sim", "--signal path_loss --out " + dir("o"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out.rfind("commap-sim: --signal path_loss: path_loss is a setting, give path_loss=VALUE", 0), 0u) << r.out;
  // A file no robot can hear under: the file's line, bad input (exit 1), not --signal's.
  spit(dir("s.toml"), "[signal]\ncutoff_dbm = -20\n");
  r = run_tool("commap-sim", "--signal-file " + dir("s.toml") + " --out " + dir("o"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out.rfind("commap-sim: --signal-file: " + dir("s.toml") + ":2:", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("is not above cutoff_dbm -20 dBm"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--signal:"), std::string::npos) << r.out;
  // A --signal that changes what is compared is the one named.
  r = run_tool("commap-sim", "--signal-file " + dir("s.toml") + " --signal p_d0_dbm=-50 --out " + dir("o"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out.rfind("commap-sim: --signal: p_d0_dbm -50 dBm", 0), 0u) << r.out;
}

}  // namespace
