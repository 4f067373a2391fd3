// Tests of the shipped environments (planning/environments.hpp): the files in planning/envs are
// exactly the generators' output, their free space is one large connected piece, the FCL and
// grid geometry agree on them, and --env names resolve (with clear errors when they do not).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "hal/fake/env_generators.hpp"
#include "planning/environments.hpp"
#include "planning/free_space.hpp"
#include "planning/geometry.hpp"
#include "planning/map_loader.hpp"

namespace commap::planning {
namespace {

using namespace commap::hal::fake;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class ShippedEnvironment : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedEnvironment, FilesAreTheGeneratorsOutput) {
  OccupancyGrid g;
  ASSERT_TRUE(generate_environment(GetParam(), g));
  auto dir = find_env_dir();
  ASSERT_TRUE(dir.ok()) << dir.error().message;
  const std::string stem = dir.value() + "/" + GetParam();
  const std::vector<std::uint8_t> pgm = encode_pgm(g);
  EXPECT_EQ(slurp(stem + ".pgm"), std::string(pgm.begin(), pgm.end()))
      << "planning/envs/" << GetParam() << ".pgm differs from the generator: regenerate it with "
      << "build/commap-world generate --env " << GetParam() << " -o planning/envs/" << GetParam() << ".yaml";
  EXPECT_EQ(slurp(stem + ".yaml"), map_yaml_text(g, GetParam() + ".pgm"));
  auto loaded = load_environment(GetParam());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded.value().grid.cells(), g.cells());
  EXPECT_EQ(loaded.value().grid.width(), 800);
  EXPECT_EQ(loaded.value().grid.height(), 300);
  EXPECT_DOUBLE_EQ(loaded.value().grid.resolution(), 0.1);
}

TEST_P(ShippedEnvironment, GeneratorIsDeterministic) {
  OccupancyGrid a, b;
  ASSERT_TRUE(generate_environment(GetParam(), a));
  ASSERT_TRUE(generate_environment(GetParam(), b));
  EXPECT_EQ(a.cells(), b.cells());
}

TEST_P(ShippedEnvironment, FreeSpaceIsConnectedAndLarge) {
  OccupancyGrid g;
  ASSERT_TRUE(generate_environment(GetParam(), g));
  const FreeSpace fs(g);
  // Every room (every free cell with room for the robot) is reachable from every other.
  EXPECT_EQ(fs.component_count(), 1);
  EXPECT_GT(fs.free_area_m2(), 1500.0);  // of 2400 m^2
  std::size_t occupied = 0;
  for (Cell c : g.cells()) occupied += c == Cell::kOccupied;
  EXPECT_GT(occupied, g.cells().size() / 25);
}

TEST_P(ShippedEnvironment, FclAndGridAgreeOnRandomFreePairs) {
  OccupancyGrid g;
  ASSERT_TRUE(generate_environment(GetParam(), g));
  const FreeSpace fs(g);
  const Geometry geo(g);
  std::mt19937_64 rng(3);
  int walls = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 a = *fs.sample(rng), b = *fs.sample(rng);
    const SegmentCrossing f = geo.segment_crossing(a, b), r = grid_segment_crossing(g, a, b);
    ASSERT_EQ(f.walls, r.walls) << a.x << "," << a.y << " " << b.x << "," << b.y;
    ASSERT_EQ(f.line_of_sight, r.line_of_sight);
    // FreeSpace promises room for the robot at the centre of a free cell (a sample may lie up to
    // half a cell's diagonal off it).
    ASSERT_TRUE(geo.footprint_free(fs.centre_of(fs.cell_of(a)))) << a.x << "," << a.y;
    walls += r.walls;
  }
  EXPECT_GT(walls, 2000);  // there are walls to count: more than one per pair on average
}

INSTANTIATE_TEST_SUITE_P(Shipped, ShippedEnvironment, ::testing::Values("office", "cluttered"));

TEST(OfficeLayout, WallsAreAtLeastTwoCellsThick) {
  const OccupancyGrid g = generate_office();
  // Every run of occupied cells along every row and every column is at least 2 cells (0.2 m):
  // walls are 0.2 m, desks and pillars more; no stray single cells.
  for (int pass = 0; pass < 2; ++pass) {
    const int lines = pass == 0 ? g.height() : g.width(), length = pass == 0 ? g.width() : g.height();
    for (int i = 0; i < lines; ++i) {
      int run = 0;
      for (int j = 0; j <= length; ++j) {
        const CellIndex c = pass == 0 ? CellIndex{j, i} : CellIndex{i, j};
        if (j < length && g.is_occupied(c)) {
          ++run;
        } else {
          ASSERT_NE(run, 1) << (pass == 0 ? "row " : "column ") << i << " at " << j;
          run = 0;
        }
      }
    }
  }
  // From the middle of corridor A, a straight line up through the building crosses walls.
  EXPECT_GE(grid_wall_count(g, {40.05, 10.45}, {40.05, 25.0}), 3);
}

TEST(ResolveEnvironment, NamesAndPaths) {
  auto office = resolve_environment("office");
  ASSERT_TRUE(office.ok()) << office.error().message;
  EXPECT_TRUE(office.value().ends_with("planning/envs/office.yaml")) << office.value();
  auto path = resolve_environment("some/where/map.yaml");
  ASSERT_TRUE(path.ok());
  EXPECT_EQ(path.value(), "some/where/map.yaml");
  auto bad = resolve_environment("offfice");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("unknown environment 'offfice'"), std::string::npos);
  EXPECT_NE(bad.error().message.find("office, cluttered, willow, grass"), std::string::npos);
  auto missing = load_environment("no/such/map.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no/such/map.yaml"), std::string::npos);
}

TEST(ResolveEnvironment, RealMapsWhenPresent) {
  if (!std::filesystem::exists("../shared/maps/willow-full.yaml")) {
    GTEST_SKIP() << "../shared/maps is absent";
  }
  for (const char* name : {"willow", "grass"}) {
    auto m = load_environment(name);
    ASSERT_TRUE(m.ok()) << m.error().message;
    const FreeSpace fs(m.value().grid);
    EXPECT_GT(fs.free_area_m2(), 500.0) << name;
  }
}

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { had_ ? ::setenv(name_, old_.c_str(), 1) : ::unsetenv(name_); }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(FindEnvDir, EnvironmentVariableFirstAndClearErrorWhenNothingIsFound) {
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / ("commap-envs-" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp / "mine");
  std::ofstream(tmp / "mine" / "office.yaml") << "image: office.pgm\n";
  {
    ScopedEnv e("COMMAP_ENV_DIR", (tmp / "mine").string());
    auto d = find_env_dir();
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(std::filesystem::path(d.value()), (tmp / "mine").lexically_normal());
  }
  {
    // Nothing anywhere: run from a folder without planning/envs (the test binary's own folder
    // has none next to it either).
    ScopedEnv e("COMMAP_ENV_DIR", (tmp / "empty").string());
    const auto cwd = std::filesystem::current_path();
    std::filesystem::current_path(tmp);
    auto d = find_env_dir();
    std::filesystem::current_path(cwd);
    if (d.ok()) GTEST_SKIP() << "planning/envs found next to the test binary: " << d.value();
    EXPECT_NE(d.error().message.find((tmp / "empty").string()), std::string::npos) << d.error().message;
    EXPECT_NE(d.error().message.find("planning/envs"), std::string::npos);
    EXPECT_NE(d.error().message.find("COMMAP_ENV_DIR"), std::string::npos);
  }
  std::filesystem::remove_all(tmp);
}

}  // namespace
}  // namespace commap::planning
