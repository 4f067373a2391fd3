// commap-world given bad input (issue 8, section 5): a source far outside the map, a map with
// no free space, seeds and sources that are not plain decimals, outputs that are inputs, a full
// disk, impossible or doubled YAML fields, and the exit codes (1 bad input or failed write, 2
// bad usage).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <utility>

#include "tests/tools/run_tool.hpp"

namespace {

using commap::test::full_disk;
using commap::test::run_tool;
using commap::test::slurp;
using commap::test::spit;
using commap::test::ToolRun;

ToolRun world(const std::string& args, const std::string& prefix = "") { return run_tool("commap-world", args, prefix); }

const std::string kYamlTail = "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

class BadInputWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(commap::test::tool_path("commap-world")))
      GTEST_SKIP() << commap::test::tool_path("commap-world") << " is not built (make builds it before the tests)";
  }
  // A 4 x 4 map with every cell occupied: no free space at all.
  std::string tiny() {
    spit(dir_("tiny.pgm"), "P2 4 4 255\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
    spit(dir_("tiny.yaml"), "image: tiny.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n" + kYamlTail);
    return dir_("tiny.yaml");
  }
  commap::test::ScratchDir dir_{"bad-input-world"};
};

TEST_F(BadInputWorld, ASourceOutsideTheMapIsRefusedAtOnce) {
  for (const char* src : {"3000,3000", "1e5,1e5", "-0.5,10", "40,30.5"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const ToolRun r = world("render --env office --source " + std::string(src) + " -o " + dir_("x.png"));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 2) << src << "\n" << r.out;
    EXPECT_NE(r.out.find("--source"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("is outside the map [0, 80] x [0, 30] m"), std::string::npos) << r.out;
    EXPECT_LT(s, 10.0) << "was minutes, growing with the source's distance";
  }
  EXPECT_FALSE(std::filesystem::exists(dir_("x.png")));
  // On the map's far edge it is inside: a warning and the picture.
  const ToolRun r = world("render --env office --source 80,30 -o " + dir_("edge.png"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: source (80, 30) is not in the free space"), std::string::npos) << r.out;
}

TEST_F(BadInputWorld, SampleWithoutFreeSpaceLeavesNoFile) {
  const ToolRun r = world("sample --env " + tiny() + " --pairs 10 -o " + dir_("r.csv"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("only 0 of 10 readings"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nothing was written"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;  // was "wrote" and a header-only file
  EXPECT_FALSE(std::filesystem::exists(dir_("r.csv")));
  EXPECT_EQ(dir_.entries(), 2u) << "only tiny.yaml and tiny.pgm; no temporary file";
}

TEST_F(BadInputWorld, SeedsAreUnsignedDecimalsBelowTwoToThe64) {
  for (const char* seed : {"-1", "99999999999999999999999", "18446744073709551616", "0x10", "1.5", "abc", "+3"}) {
    const ToolRun r = world(std::string("info --pairs 10 --seed ") + seed);
    EXPECT_EQ(r.status, 2) << seed << "\n" << r.out;  // -1 and 1e23 became 2^64 - 1
    EXPECT_NE(r.out.find("--seed: must be an unsigned decimal integer below 2^64, got '" + std::string(seed) + "'"),
              std::string::npos) << r.out;
  }
  const ToolRun r = world("info --pairs 10 --seed 18446744073709551615");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("seed 18446744073709551615"), std::string::npos) << r.out;
}

TEST_F(BadInputWorld, SourcesAreDecimalLikeTheCsvReader) {
  for (const char* src : {"0x10,5", "0x1p4,5", "inf,5", "nan,5", "10,", "10:5"}) {
    const ToolRun r = world("render --env office --source " + std::string(src) + " -o " + dir_("x.png"));
    EXPECT_EQ(r.status, 2) << src << "\n" << r.out;
    EXPECT_NE(r.out.find("--source: expected x,y in metres"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_("x.png")));
}

TEST_F(BadInputWorld, ExitCodesSeparateBadUsageFromBadFiles) {
  EXPECT_EQ(world("info --signal path_loss=-2").status, 2);  // was 1
  EXPECT_EQ(world("info --signal nonsense").status, 2);
  EXPECT_EQ(world("info --env ofice").status, 2);
  EXPECT_EQ(world("info --bogus").status, 2);
  EXPECT_EQ(world("info --pairs 0").status, 2);
  EXPECT_EQ(world("generate --env tiny -o " + dir_("g.yaml")).status, 2);
  spit(dir_("bad.toml"), "[signal]\nwall_factor = 3\n");
  EXPECT_EQ(world("info --signal-file " + dir_("bad.toml")).status, 1);
  std::filesystem::create_directories(dir_("d.toml"));
  const ToolRun d = world("info --signal-file " + dir_("d.toml"));
  EXPECT_NE(d.status, 0) << d.out;
  EXPECT_EQ(world("info --env " + dir_("missing.yaml")).status, 1);
}

TEST_F(BadInputWorld, LoadWorldErrorsKeepTheirMessagesAndExitCodesInEverySubcommand) {
  // Issue 21: load_world returns an Error whose kind is the exit code; info, render and sample
  // print it after the program's name, byte for byte as when it printed and set an int.
  const std::string unknown =
      "commap-world: --env: unknown environment 'atlantis': expected one of office, cluttered, willow, grass, or a map "
      "file ending in .yaml\n";
  const std::string missing = "commap-world: map YAML: " + dir_("missing.yaml") + ": cannot open: No such file or directory\n";
  const std::string signal = "commap-world: --signal path_loss=-2: signal.path_loss: must be a number > 0 and <= 20, got -2\n";
  for (const std::string& sub : {std::string("info"), "render -o " + dir_("o.png"), "sample --pairs 10 -o " + dir_("o.csv")}) {
    ToolRun r = world(sub + " --env atlantis");
    EXPECT_EQ(r.status, 2) << sub << "\n" << r.out;
    EXPECT_EQ(r.out, unknown) << sub;
    r = world(sub + " --env " + dir_("missing.yaml"));
    EXPECT_EQ(r.status, 1) << sub << "\n" << r.out;
    EXPECT_EQ(r.out, missing) << sub;
    r = world(sub + " --signal path_loss=-2");
    EXPECT_EQ(r.status, 2) << sub << "\n" << r.out;
    EXPECT_EQ(r.out, signal) << sub;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_("o.png")));
  EXPECT_FALSE(std::filesystem::exists(dir_("o.csv")));
}

TEST_F(BadInputWorld, AnOutputThatIsAnInputIsRefused) {
  const std::string yaml = tiny();
  const std::string text = slurp(yaml), pgm = slurp(dir_("tiny.pgm"));
  ToolRun r = world("render --env " + yaml + " -o " + yaml);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("-o " + yaml + ": is the input file"), std::string::npos) << r.out;
  r = world("render --env " + yaml + " -o " + dir_("tiny.pgm"));
  EXPECT_EQ(r.status, 1) << r.out;
  r = world("sample --env " + yaml + " -o " + dir_("./tiny.pgm"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("refusing to overwrite"), std::string::npos) << r.out;
  spit(dir_("s.toml"), "[signal]\npath_loss = 2\n");
  r = world("render --env office --signal-file " + dir_("s.toml") + " -o " + dir_("s.toml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(slurp(yaml), text);
  EXPECT_EQ(slurp(dir_("tiny.pgm")), pgm);
  EXPECT_EQ(slurp(dir_("s.toml")), "[signal]\npath_loss = 2\n");
}

TEST_F(BadInputWorld, AFullDiskLeavesTheOldFilesWhole) {
  struct Case { std::string args; std::string file; int blocks; };
  const Case cases[] = {
      {"sample --env office --pairs 400 -o " + dir_("r.csv"), dir_("r.csv"), 8},
      {"render --env office -o " + dir_("m.png"), dir_("m.png"), 4},
      {"generate --env office -o " + dir_("g.yaml"), dir_("g.pgm"), 8},
  };
  for (const Case& c : cases) {
    ASSERT_EQ(world(c.args).status, 0) << c.args;
    const std::string before = slurp(c.file);
    ASSERT_GT(before.size(), static_cast<std::size_t>(c.blocks) * 512u) << c.file;
    const std::size_t entries = dir_.entries();
    const ToolRun r = world(c.args, full_disk(c.blocks));
    EXPECT_EQ(r.status, 1) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
    EXPECT_EQ(slurp(c.file), before) << c.file << " was truncated";
    EXPECT_EQ(dir_.entries(), entries) << "a temporary file was left behind";
  }
}

TEST_F(BadInputWorld, MapsBeyondABuildingAndDoubledFieldsAreRefused) {
  spit(dir_("m.pgm"), "P2 2 2 255\n255 0 0 255\n");
  struct Case { std::string head; std::string want; };
  const Case cases[] = {
      {"image: m.pgm\nresolution: 0.1\norigin: [1e300, 0, 0]\n", "field 'origin': element 0 must be within +-100000 m"},
      {"image: m.pgm\nresolution: 1e-9\norigin: [0, 0, 0]\n", "field 'resolution': must be 0.001 to 10 metres per pixel"},
      {"image: m.pgm\nresolution: 1e9\norigin: [0, 0, 0]\n", "field 'resolution': must be 0.001 to 10 metres per pixel"},
      {"image: m.pgm\nresolution: 0.1\nresolution: 0.2\norigin: [0, 0, 0]\n", "field 'resolution' appears twice at line 3"},
      {"image: m.pgm\nimage: other.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "field 'image' appears twice at line 2"},
  };
  for (const Case& c : cases) {
    spit(dir_("m.yaml"), c.head + kYamlTail);
    const ToolRun r = world("info --pairs 10 --env " + dir_("m.yaml"));
    EXPECT_EQ(r.status, 1) << c.head << "\n" << r.out;
    EXPECT_NE(r.out.find(dir_("m.yaml") + ": " + c.want), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("0.0 m x 0.0 m"), std::string::npos) << r.out;
  }
  std::filesystem::create_directories(dir_("d.yaml"));
  const ToolRun r = world("info --env " + dir_("d.yaml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("is a directory"), std::string::npos) << r.out;
}

// Found by the careless-user review: a device as -o was replaced by a regular file, a -o not
// ending in .yaml made generate overwrite its own raster with YAML, a huge --scale aborted
// with bad_alloc, a failed stdout write exited 0, and a bad --signal-file was CLI11's usage
// error instead of bad input.
TEST_F(BadInputWorld, DevicesAsOutputAreWrittenNotReplaced) {
  ToolRun r = world("render --env office -o /dev/full");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("/dev/full: write failed"), std::string::npos) << r.out;
  r = world("sample --env office --pairs 10 -o /dev/null");
  EXPECT_EQ(r.status, 0) << r.out;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST_F(BadInputWorld, GenerateWritesOnlyToAYamlName) {
  spit(dir_("office.pgm"), "keep");
  const ToolRun r = world("generate --env cluttered -o " + dir_("office.pgm"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("must end in .yaml"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_("office.pgm")), "keep");
}

TEST_F(BadInputWorld, APictureTooLargeIsRefusedBeforeAllocating) {
  // 2000 x 2000 cells at 16 pixels each: a 32000 x 32000 picture, over the 64 Mpixel bound.
  spit(dir_("big.pgm"), "P5 2000 2000 255\n" + std::string(2000 * 2000, '\xfe'));
  spit(dir_("big.yaml"), "image: big.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n" + kYamlTail);
  const ToolRun r = world("render --env " + dir_("big.yaml") + " --scale 16 -o " + dir_("x.png"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("use a smaller scale"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir_("x.png")));
}

TEST_F(BadInputWorld, AFailedStdoutWriteAndABadSignalFileAreBadInput) {
  ToolRun r = world("info --env office", "exec 2>&1 1>/dev/full;");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("standard output: write failed"), std::string::npos) << r.out;
  r = world("info --env office --signal-file " + dir_(""));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("is a directory"), std::string::npos) << r.out;
  r = world("info --env office --signal-file " + dir_("missing.toml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("missing.toml: cannot open"), std::string::npos) << r.out;
}

// Found by the careless-user review (round 4): Ctrl-C or SIGTERM in the middle of a large
// sample killed the program with its temporary file left beside -o (1.2 GB after a minute of
// --pairs 100000000). Now the draw stops, both temporary files are removed, the old outputs
// stay, and the exit status is 128 + the signal.
TEST_F(BadInputWorld, ASignalDuringSampleLeavesTheOldFilesAndNoTemporaryOne) {
  for (const auto& [sig, status] : {std::pair<std::string, int>{"INT", 130}, {"TERM", 143}}) {
    spit(dir_("s.csv"), "old readings\n");
    spit(dir_("c.csv"), "old censored\n");
    const std::size_t before = dir_.entries();
    const ToolRun r = world("sample --env office --pairs 100000000 --censored " + dir_("c.csv") + " -o " + dir_("s.csv"),
                            // A file-size bound, so that a signal that never arrives fails
                            // the test in seconds instead of writing the 100 million pairs.
                            "ulimit -f 409600; (sleep 2; kill -" + sig + " $$) >/dev/null 2>&1 &");
    EXPECT_EQ(r.status, status) << sig << ": " << r.out;
    EXPECT_NE(r.out.find("commap-world: interrupted (SIG" + sig + ") after "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("nothing was written"), std::string::npos) << r.out;
    EXPECT_EQ(slurp(dir_("s.csv")), "old readings\n") << sig;
    EXPECT_EQ(slurp(dir_("c.csv")), "old censored\n") << sig;
    EXPECT_EQ(dir_.entries(), before) << sig << ": a temporary file was left behind";
  }
}

// Found by the careless-user review (round 4): render --tx-robot without --source drew the plain
// map and exited 0, the option silently ignored.
TEST_F(BadInputWorld, RenderTxRobotWithoutASourceIsBadUsage) {
  ToolRun r = world("render --env office --tx-robot 2 -o " + dir_("m.png"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-world: --tx-robot requires --source"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir_("m.png")));
  r = world("render --env office --tx-robot 2 --source 5,5 --scale 1 -o " + dir_("m.png"));
  EXPECT_EQ(r.status, 0) << r.out;
}

// Found by the careless-user review (round 5): a tx_offsets_db of 34 values in a --signal-file
// was refused with the array printed after "got", one value a line: a message of 36 lines.
TEST_F(BadInputWorld, ATooLongArrayInASignalFileIsDescribedOnOneLine) {
  std::string offsets;
  for (int i = 0; i < 34; ++i) offsets += (i ? ", " : "") + std::to_string(i % 5);
  spit(dir_("s.toml"), "[signal]\ntx_offsets_db = [" + offsets + "]\n");
  const ToolRun r = world("info --env office --signal-file " + dir_("s.toml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out, "commap-world: " + dir_("s.toml") +
                       ":2:17: signal.tx_offsets_db: must be an array of at most 32 numbers (dB), got an array of 34 values\n")
      << r.out;
}

}  // namespace
