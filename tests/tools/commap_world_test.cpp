// End-to-end tests of build/commap-world (tools/commap-world): each subcommand run as a user runs
// it, its output and files checked, and bad arguments giving clear errors and non-zero exits.
// `make test` builds the tools before the tests; the binary is found next to the tests' folder.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "planning/environments.hpp"
#include "planning/map_image.hpp"
#include "planning/wall_count.hpp"
#include "tests/tools/run_tool.hpp"

namespace {

namespace fs = std::filesystem;

fs::path tool() { return commap::test::tool_path("commap-world"); }

using Outcome = commap::test::ToolRun;
Outcome run(const std::string& args) { return commap::test::run_tool("commap-world", args); }

class CommapWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(tool())) GTEST_SKIP() << tool() << " is not built (make builds it before the tests)";
    dir_ = fs::temp_directory_path() / ("commap-world-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CommapWorld, InfoPrintsSizeAreaComponentsAndWalls) {
  const Outcome r = run("info --env office --pairs 200");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("800 x 300 cells, 80.0 m x 30.0 m, resolution 0.100 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("after inflation by 0.18 m"), std::string::npos);
  EXPECT_NE(r.out.find("1 connected free component "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("200 random free pairs within R_c = 50 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("10+ walls"), std::string::npos);
}

TEST_F(CommapWorld, RenderWritesPngsAndWarnsAboutABadSource) {
  Outcome r = run("render --env cluttered -o " + path("c.png"));
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("render --env office --source 40,10.5 -o " + path("s.png"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  for (const char* name : {"c.png", "s.png"}) {
    std::ifstream in(path(name), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto img = commap::planning::decode_png(
        std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), name);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_GE(img.value().width, 800);
    EXPECT_GE(img.value().height, 300);
  }
  r = run("render --env office --source 0.05,0.05 -o " + path("w.png"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: source (0.05, 0.05) is not in the free space (in an occupied cell)"),
            std::string::npos)
      << r.out;
}

TEST_F(CommapWorld, SampleWritesReadingsAboveTheCutoff) {
  const Outcome r = run("sample --env office --pairs 300 --seed 4 --robots 3 --signal tx_offset_sigma_db=2 -o " +
                    path("r.csv"));
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(path("r.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "x_src,y_src,x_dst,y_dst,rssi_dbm");
  int rows = 0;
  while (std::getline(in, line)) {
    double xs, ys, xd, yd, rssi;
    char c1, c2, c3, c4;
    std::istringstream s(line);
    ASSERT_TRUE(s >> xs >> c1 >> ys >> c2 >> xd >> c3 >> yd >> c4 >> rssi) << line;
    EXPECT_GE(rssi, -93.0);
    EXPECT_LE(rssi, -10.0);
    EXPECT_LE(std::hypot(xs - xd, ys - yd), 50.0 + 1e-3);
    EXPECT_TRUE(xs >= 0 && xs <= 80 && ys >= 0 && ys <= 30) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 300);
  // The same seed gives the same file.
  ASSERT_EQ(run("sample --env office --pairs 300 --seed 4 --robots 3 --signal tx_offset_sigma_db=2 -o " +
                path("r2.csv")).status, 0);
  std::ifstream a(path("r.csv")), b(path("r2.csv"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));
}

// --walls: the same lines with the map's wall count of each pair appended (readings and test
// pairs alike), the count grid_wall_count's on the map the robots are given.
TEST_F(CommapWorld, SampleWallsAppendsTheMapsWallCountAndChangesNothingElse) {
  const auto office = commap::planning::load_environment("office");
  ASSERT_TRUE(office.ok()) << office.error().message;
  for (const std::string& kind : std::vector<std::string>{"", "--truth-pairs "}) {
    ASSERT_EQ(run("sample --env office --pairs 300 --seed 6 " + kind + "-o " + path("a.csv")).status, 0);
    const Outcome r = run("sample --env office --pairs 300 --seed 6 " + kind + "--walls -o " + path("b.csv"));
    ASSERT_EQ(r.status, 0) << r.out;
    std::ifstream a(path("a.csv")), b(path("b.csv"));
    std::string la, lb;
    ASSERT_TRUE(std::getline(a, la) && std::getline(b, lb));
    EXPECT_EQ(lb, la + ",walls");
    int rows = 0, walled = 0;
    while (std::getline(a, la)) {
      ASSERT_TRUE(std::getline(b, lb)) << kind;
      ASSERT_EQ(lb.compare(0, la.size(), la), 0) << la << " | " << lb;
      ASSERT_EQ(lb[la.size()], ',') << lb;
      const int walls = std::stoi(lb.substr(la.size() + 1));
      double xs, ys, xd, yd;
      char c;
      std::istringstream in(la);
      ASSERT_TRUE(in >> xs >> c >> ys >> c >> xd >> c >> yd) << la;
      // The file's coordinates are rounded to 1 mm: a segment grazing a wall may count one
      // differently from the exact pair it was drawn from.
      EXPECT_NEAR(walls, commap::planning::grid_wall_count(office.value().grid, {xs, ys}, {xd, yd}), 1) << la;
      walled += walls > 0 ? 1 : 0;
      ++rows;
    }
    EXPECT_FALSE(std::getline(b, lb)) << "extra line: " << lb;
    EXPECT_EQ(rows, 300);
    EXPECT_GT(walled, 30) << kind;  // the office's pairs cross walls
  }
}

// Past a file-size limit the write fails with a message (SIGXFSZ ignored), exit 1, and neither
// the output nor its temporary file is left behind.
TEST_F(CommapWorld, AFileSizeLimitIsAnErrorAndLeavesNoFile) {
  const Outcome r = commap::test::run_tool("commap-world", "sample --env office --pairs 3000 -o " + path("big.csv"),
                                           "ulimit -f 8;");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(path("big.csv")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("File too large"), std::string::npos) << r.out;
  for (const auto& e : fs::directory_iterator(dir_)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST_F(CommapWorld, BadArgumentsAreClearErrors) {
  Outcome r = run("info --env ofice");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("unknown environment 'ofice'"), std::string::npos) << r.out;
  r = run("render --env office --source 40 -o " + path("x.png"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--source: expected x,y"), std::string::npos) << r.out;
  r = run("info --signal path_loss=-2");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("signal.path_loss"), std::string::npos) << r.out;
  std::ofstream(path("bad.toml")) << "[signal]\nwall_factor = 3\n";
  r = run("info --signal-file " + path("bad.toml"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad.toml:2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("signal.wall_factor: unknown key"), std::string::npos) << r.out;
  r = run("render --env office");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--out is required"), std::string::npos) << r.out;
  r = run("render --env office -o " + path("no/such/dir/x.png"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("cannot write"), std::string::npos) << r.out;
  r = run("");
  EXPECT_NE(r.status, 0);
  r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("render"), std::string::npos);
  EXPECT_NE(r.out.find("sample"), std::string::npos);
}

}  // namespace
