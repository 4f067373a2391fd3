// commap-map given bad input (issue 8, section 5): directories, endless devices, a full disk,
// an output that is its input, readings outside the physical range, CRC-correct .cmap files
// with impossible fields, bad options. Each must end as a clear error with exit status 1 (bad
// input, failed write) or 2 (bad usage), or as a correct result with a warning.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/crc32.hpp"

#include "estimation/map_file.hpp"
#include "tests/tools/run_tool.hpp"

namespace {

using commap::test::full_disk;
using commap::test::run_tool;
using commap::test::slurp;
using commap::test::spit;
using commap::test::ToolRun;

ToolRun map_tool(const std::string& args, const std::string& prefix = "") { return run_tool("commap-map", args, prefix); }

// Readings in the office environment's 80 m x 30 m extent with a path-loss signal.
std::string readings_csv(int n, const std::string& header = "x_src,y_src,x_dst,y_dst,rssi_dbm") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> ux(1.0, 79.0), uy(1.0, 29.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::ostringstream s;
  s << header << "\n";
  for (int i = 0; i < n; ++i) {
    const double a = ux(rng), b = uy(rng), c = ux(rng), d = uy(rng);
    const double dist = std::max(std::hypot(a - c, b - d), 1.0);
    s << a << "," << b << "," << c << "," << d << "," << -38.0 - 23.0 * std::log10(dist) + g(rng) << "\n";
  }
  return s.str();
}

class BadInputMap : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(commap::test::tool_path("commap-map")))
      GTEST_SKIP() << commap::test::tool_path("commap-map") << " is not built (make builds it before the tests)";
    spit(dir_("r.csv"), readings_csv(200));
  }
  // A small fitted map of the office environment at dir_(name).
  void fit(const std::string& name, const std::string& extra = "--env office") {
    const ToolRun r = map_tool("fit --data " + dir_("r.csv") + " " + extra + " --inducing 16 --budget-ms 300 -o " + dir_(name));
    ASSERT_EQ(r.status, 0) << r.out;
  }
  commap::test::ScratchDir dir_{"bad-input-map"};
};

TEST_F(BadInputMap, DirectoriesAreNamedNotCrashedOn) {
  std::filesystem::create_directories(dir_("d"));
  for (const std::string& args : {"info " + dir_("d"), "predict " + dir_("d") + " --pairs " + dir_("r.csv"),
                                 "render " + dir_("d") + " --env office --source 20,15 -o " + dir_("x.png"),
                                 "fit --data " + dir_("d") + " -o " + dir_("x.cmap")}) {
    const ToolRun r = map_tool(args);
    EXPECT_EQ(r.status, 1) << args << "\n" << r.out;  // was an abort (std::__ios_failure, 134)
    EXPECT_NE(r.out.find(dir_("d") + ": is a directory, not a file"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("empty file"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_("x.png")));
  EXPECT_FALSE(std::filesystem::exists(dir_("x.cmap")));
}

TEST_F(BadInputMap, EndlessDevicesStopAtTheSizeLimit) {
  for (const std::string& args : {std::string("info /dev/zero"), "fit --data /dev/zero -o " + dir_("x.cmap"),
                                 "predict /dev/zero --pairs " + dir_("r.csv")}) {
    const ToolRun r = map_tool(args);
    EXPECT_EQ(r.status, 1) << args << "\n" << r.out;  // was std::bad_alloc
    EXPECT_NE(r.out.find("/dev/zero: larger than the limit of"), std::string::npos) << r.out;
  }
}

TEST_F(BadInputMap, AFullDiskLeavesTheOldMapWhole) {
  fit("m.cmap");
  const std::string before = slurp(dir_("m.cmap"));
  ASSERT_GT(before.size(), 8u * 512u) << "the map must be larger than the full disk's room";
  const std::size_t entries = dir_.entries();
  const ToolRun r = map_tool("fit --data " + dir_("r.csv") + " --env office --inducing 16 --budget-ms 300 -o " + dir_("m.cmap"),
                             full_disk(8));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(dir_("m.cmap") + ": write failed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_("m.cmap")), before);
  EXPECT_EQ(dir_.entries(), entries) << "a temporary file was left behind";
  // The picture too.
  ASSERT_EQ(map_tool("render " + dir_("m.cmap") + " --env office --source 20,15 -o " + dir_("m.png")).status, 0);
  const std::string png = slurp(dir_("m.png"));
  ASSERT_GT(png.size(), 4u * 512u);
  const ToolRun p = map_tool("render " + dir_("m.cmap") + " --env office --source 30,15 -o " + dir_("m.png"), full_disk(4));
  EXPECT_EQ(p.status, 1) << p.out;
  EXPECT_EQ(slurp(dir_("m.png")), png);
  EXPECT_EQ(dir_.entries(), entries + 1);
}

TEST_F(BadInputMap, AnOutputThatIsAnInputIsRefused) {
  const std::string csv = slurp(dir_("r.csv"));
  ToolRun r = map_tool("fit --data " + dir_("r.csv") + " -o " + dir_("r.csv"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("-o " + dir_("r.csv") + ": is the input file"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_("r.csv")), csv);
  // However spelt: through a symlink, and the map a picture would replace.
  std::filesystem::create_symlink(dir_("r.csv"), dir_("link.cmap"));
  r = map_tool("fit --data " + dir_("r.csv") + " -o " + dir_("link.cmap"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(slurp(dir_("r.csv")), csv);
  fit("m.cmap");
  const std::string cmap = slurp(dir_("m.cmap"));
  r = map_tool("render " + dir_("m.cmap") + " --env office --source 20,15 -o " + dir_("m.cmap"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("refusing to overwrite"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_("m.cmap")), cmap);
}

TEST_F(BadInputMap, ReadingsOutsideThePhysicalRangeAreRefusedWithTheirLines) {
  std::string csv = readings_csv(50);
  csv += "1,2,3,4,1e308\n1,2,3,4,20\n1,2,3,4,-1000\n1e308,2,3,4,-50\n1,2,3,-2e5,-50\n";
  spit(dir_("bad.csv"), csv);
  const ToolRun r = map_tool("fit --data " + dir_("bad.csv") + " -o " + dir_("b.cmap"));
  EXPECT_EQ(r.status, 1) << r.out;  // was a fit with beta -inf and bound -nan, and a file written
  EXPECT_NE(r.out.find("line 52: rssi_dbm (field 5) '1e308' is outside the physical range -120..0 dBm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 53: rssi_dbm (field 5) '20' is outside"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 54: rssi_dbm (field 5) '-1000' is outside"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 55: x_src (field 1) '1e308' is outside +-100000 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 56: y_dst (field 4) '-2e5' is outside"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("fitted"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir_("b.cmap")));
  // The limits themselves are readings.
  spit(dir_("edge.csv"), readings_csv(50) + "1,2,3,4,0\n1,2,3,4,-120\n");
  EXPECT_EQ(map_tool("fit --data " + dir_("edge.csv") + " --budget-ms 200 -o " + dir_("e.cmap")).status, 0);
}

TEST_F(BadInputMap, ASpreadsheetHeaderWithBomAndQuotesIsRead) {
  spit(dir_("bom.csv"), readings_csv(200, "\xEF\xBB\xBF\"x_src\",\"y_src\",\"x_dst\",\"y_dst\",\"rssi_dbm\""));
  const ToolRun r = map_tool("fit --data " + dir_("bom.csv") + " --budget-ms 200 -o " + dir_("b.cmap"));
  EXPECT_EQ(r.status, 0) << r.out;  // was "header has no column x_src"
  EXPECT_NE(r.out.find("fitted 200 readings"), std::string::npos) << r.out;
}

// A .cmap whose checksum is right but whose values are not: a field of the payload replaced
// and the CRC made to match (the payload starts at byte 32; layout in estimation/README.md).
std::string patched(std::string bytes, std::size_t payload_offset, double v) {
  std::memcpy(bytes.data() + 32 + payload_offset, &v, sizeof v);  // little-endian hosts only, as the format
  const std::span<const std::uint8_t> body(reinterpret_cast<const std::uint8_t*>(bytes.data()) + 32, bytes.size() - 32);
  const std::uint32_t crc = commap::crc32(body);
  for (int i = 0; i < 4; ++i) bytes[24 + static_cast<std::size_t>(i)] = static_cast<char>((crc >> (8 * i)) & 0xff);
  return bytes;
}

TEST_F(BadInputMap, CrcCorrectMapsWithImpossibleFieldsAreRefused) {
  fit("m.cmap");
  const std::string good = slurp(dir_("m.cmap"));
  struct Case { std::size_t offset; double value; const char* want; };
  const Case cases[] = {
      {48, 5e-324, "lengthscale (m) 4.94066e-324 is outside [0.001, 100000]"},
      {56, 1e9, "lengthscale (m) 1e+09 is outside"},
      {64, 1e308, "signal variance (dB^2) 1e+308 is outside"},
      {72, 0.0, "lengthscales and variances must be positive"},
      {80, 1e308, "mean parameter beta 1e+308 is outside [-300, 300]"},
      {88, -1e30, "mean parameter beta -1e+30 is outside [-100, 100]"},
      {104, std::numeric_limits<double>::quiet_NaN(), "fit time is not finite"},
      {104, -5.0, "fit time (ms) -5 is outside"},
      {8, 0.0, "d0 (m) 0 is outside"},
  };
  for (const Case& c : cases) {
    spit(dir_("p.cmap"), patched(good, c.offset, c.value));
    for (const std::string& sub : {"info " + dir_("p.cmap"), "predict " + dir_("p.cmap") + " --pairs " + dir_("r.csv"),
                                  "render " + dir_("p.cmap") + " --env office --source 20,15 -o " + dir_("p.png")}) {
      const ToolRun r = map_tool(sub);
      EXPECT_EQ(r.status, 1) << sub << "\n" << r.out;  // was accepted: NaN predictions, blank maps
      EXPECT_NE(r.out.find(dir_("p.cmap") + ": " + c.want), std::string::npos) << c.want << "\n" << r.out;
      EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir_("p.png")));
  spit(dir_("p.cmap"), good);
  EXPECT_EQ(map_tool("info " + dir_("p.cmap")).status, 0);
}

TEST_F(BadInputMap, BadOptionsExitWithTwo) {
  fit("m.cmap");
  for (const std::string& args : {std::string("fit --data ") + dir_("r.csv") + " --bogus -o " + dir_("x.cmap"),
                                 std::string("fit --data ") + dir_("r.csv") + " --kernel nope -o " + dir_("x.cmap"),
                                 std::string("fit --data ") + dir_("r.csv") + " --inducing 0 -o " + dir_("x.cmap"),
                                 std::string("fit --data ") + dir_("r.csv") + " --budget-ms abc -o " + dir_("x.cmap"),
                                 std::string("fit -o ") + dir_("x.cmap"), std::string("frobnicate"), std::string(""),
                                 "render " + dir_("m.cmap") + " --env office --source 0x10,5 -o " + dir_("x.png"),
                                 "render " + dir_("m.cmap") + " --env office --source 1e5,1e5 -o " + dir_("x.png"),
                                 "render " + dir_("m.cmap") + " --env ofice --source 20,15 -o " + dir_("x.png")}) {
    const ToolRun r = map_tool(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;  // CLI11 gave 105, 106, 109
  }
  EXPECT_FALSE(std::filesystem::exists(dir_("x.cmap")));
  EXPECT_FALSE(std::filesystem::exists(dir_("x.png")));
  EXPECT_EQ(map_tool("--help").status, 0);
}

TEST_F(BadInputMap, LoadEnvErrorsKeepTheirMessagesAndExitCodesInEverySubcommand) {
  // Issue 21: load_env returns an Error whose kind is the exit code; fit, render, predict and
  // score print it after the program's name, byte for byte as when it printed and set an int.
  // commap-map takes no --signal. serve says, in addition, that the map cannot be served, and
  // exits as the others do (2; it exited 1 before issue 21's last items).
  fit("m.cmap");
  spit(dir_("p.csv"), "x_src,y_src,x_dst,y_dst\n1,1,2,2\n");
  const std::string missing = dir_("missing.yaml");
  for (const std::string& sub : {"fit --data " + dir_("r.csv") + " -o " + dir_("o.cmap"),
                                 "render " + dir_("m.cmap") + " --source 5,5 -o " + dir_("o.png"),
                                 "predict " + dir_("m.cmap") + " --pairs " + dir_("p.csv"),
                                 "score " + dir_("m.cmap") + " --data " + dir_("r.csv")}) {
    ToolRun r = map_tool(sub + " --env atlantis");
    EXPECT_EQ(r.status, 2) << sub << "\n" << r.out;
    EXPECT_EQ(r.out,
              "commap-map: --env atlantis: unknown environment 'atlantis': expected one of office, cluttered, willow, "
              "grass, or a map file ending in .yaml\n")
        << sub;
    r = map_tool(sub + " --env " + missing);
    EXPECT_EQ(r.status, 1) << sub << "\n" << r.out;
    EXPECT_EQ(r.out, "commap-map: --env " + missing + ": map YAML: " + missing + ": cannot open: No such file or directory\n")
        << sub;
  }
  const ToolRun r = map_tool("serve " + dir_("m.cmap") + " --env atlantis", "exec </dev/null;");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out,
            "commap-map: --env atlantis: unknown environment 'atlantis': expected one of office, cluttered, willow, grass, "
            "or a map file ending in .yaml\n"
            "commap-map: --env atlantis: cannot be loaded (the message above says why)\n");
  EXPECT_FALSE(std::filesystem::exists(dir_("o.cmap")));
  EXPECT_FALSE(std::filesystem::exists(dir_("o.png")));
}

TEST_F(BadInputMap, AnotherEnvironmentOrFarPairsGiveAWarningAndAResult) {
  fit("m.cmap");
  ToolRun r = map_tool("render " + dir_("m.cmap") + " --env cluttered --source 20,15 -o " + dir_("c.png"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: " + dir_("m.cmap") + " was fitted on environment 'office'"), std::string::npos) << r.out;
  r = map_tool("render " + dir_("m.cmap") + " --env office --source 20,15 -o " + dir_("o.png"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  // Without an environment the only region is the readings' (the inducing pairs').
  fit("free.cmap", "");
  spit(dir_("far.csv"), "x_src,y_src,x_dst,y_dst\n20,15,30,15\n5000,5000,20,15\n");
  r = map_tool("predict " + dir_("free.cmap") + " --pairs " + dir_("far.csv"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: " + dir_("far.csv") + ": 1 of 2 pairs (the first is pair 2) lie more than"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mean_dbm,std_db"), std::string::npos) << r.out;
  r = map_tool("predict " + dir_("free.cmap") + " --pairs " + dir_("r.csv"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
}

// Found by the careless-user review: -o /dev/full replaced the device and reported success; a
// failed stdout write (info, fit's summary) exited 0.
TEST_F(BadInputMap, DevicesAsOutputAndAFailedStdoutAreWriteFailures) {
  fit("m.cmap");
  ToolRun r = map_tool("fit --data " + dir_("r.csv") + " --env office --inducing 16 --budget-ms 300 -o /dev/full");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("/dev/full: write failed"), std::string::npos) << r.out;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/full was replaced by a file";
  r = map_tool("info " + dir_("m.cmap"), "exec 2>&1 1>/dev/full;");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("commap-map: standard output: write failed"), std::string::npos) << r.out;
  r = map_tool("info " + dir_("m.cmap"));
  EXPECT_EQ(r.status, 0) << r.out;
}

// Found by the careless-user review (round 4): render --values onto -o, both new files, wrote
// the CSV and then the PNG over it (exit 0, the values lost); onto an existing -o, or onto the
// map, the refusal named -o instead of --values.
TEST_F(BadInputMap, RenderValuesOntoTheOutputOrAnInputIsRefusedNamingValues) {
  fit("m.cmap");
  const std::string render = "render " + dir_("m.cmap") + " --env office --source 5,5 ";
  ToolRun r = map_tool(render + "-o " + dir_("new.png") + " --values " + dir_("./new.png"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-map: --values " + dir_("./new.png") + ": is also -o; give two files"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir_("new.png")));
  // Careless-user review, round 6: --values a link to -o's file, neither written yet. A write
  // through a dangling link makes the file it names, so both would be one file.
  ASSERT_EQ(::symlink("linked.png", dir_("values-link").c_str()), 0);
  r = map_tool(render + "-o " + dir_("linked.png") + " --values " + dir_("values-link"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("commap-map: --values " + dir_("values-link") + ": is also -o; give two files"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir_("linked.png")));
  const std::string map_bytes = slurp(dir_("m.cmap"));
  r = map_tool(render + "-o " + dir_("o.png") + " --values " + dir_("m.cmap"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("commap-map: --values " + dir_("m.cmap") + ": is the input file"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_("m.cmap")), map_bytes);
  EXPECT_FALSE(std::filesystem::exists(dir_("o.png")));
}

// Found by the careless-user review (round 4): render renamed the --values CSV into place before
// writing the PNG, so an -o that could not be written (a full disk, a folder that does not
// exist) left new values beside the old picture. Now neither replaces its file until both are
// written.
TEST_F(BadInputMap, RenderReplacesNeitherOutputWhenOneCannotBeWritten) {
  fit("m.cmap");
  spit(dir_("v.csv"), "old values\n");
  const ToolRun r = map_tool("render " + dir_("m.cmap") + " --env office --source 5,5 -o " + dir_("no/such/dir/m.png") +
                             " --values " + dir_("v.csv"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("no/such/dir/m.png: cannot create a file there"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(--values " + dir_("v.csv") + " was not written either)"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_("v.csv")), "old values\n");
  EXPECT_EQ(dir_.entries(), 3u) << "a temporary file was left behind";  // r.csv, m.cmap, v.csv
}

// Found by the careless-user review (round 4): one bad row (a header without rssi_dbm, the
// test pairs given to fit) was counted as "1 bad rows".
TEST_F(BadInputMap, OneBadRowIsCountedInTheSingular) {
  spit(dir_("t.csv"), "x_src,y_src,x_dst,y_dst,truth_dbm\n1,1,5,5,-50\n");
  const ToolRun r = map_tool("fit --data " + dir_("t.csv") + " --env office -o " + dir_("m.cmap"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("line 1: header has no column rssi_dbm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("commap-map: " + dir_("t.csv") + ": 1 bad row; nothing was used"), std::string::npos) << r.out;
}

}  // namespace
