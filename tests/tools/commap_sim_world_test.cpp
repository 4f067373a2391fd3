// commap-sim's world (tools/commap-sim/sim_world.hpp): where the team starts, the test pairs of
// the metrics and their truth, --signal arguments, and bad environments.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "planning/environments.hpp"
#include "planning/wall_count.hpp"
#include "tests/tools/run_tool.hpp"
#include "tools/commap-sim/sim_world.hpp"
#include "tools/lib/cli.hpp"

namespace {

using namespace commap;
using namespace commap::sim;

std::unique_ptr<SimWorld> office(int robots = 4, int pairs = 2000, std::uint64_t seed = 1) {
  auto map = planning::load_environment("office");
  EXPECT_TRUE(map.ok());
  WorldSettings s;
  s.robots = robots;
  s.test_pairs = pairs;
  s.seed = seed;
  auto w = SimWorld::create(std::move(map.value()), hal::fake::paper_signal_params(), s);
  EXPECT_TRUE(w) << w.error().message;
  return w ? std::move(w.value()) : nullptr;
}

TEST(SimWorld, RobotsStartTogetherInTheLowerLeftOneMetreApartInOneComponent) {
  const auto w = office(6);
  ASSERT_TRUE(w);
  const auto& st = w->starts();
  ASSERT_EQ(st.size(), 6u);
  const auto& fs = w->free_space();
  const auto b = w->bounds();
  for (std::size_t i = 0; i < st.size(); ++i) {
    EXPECT_TRUE(fs.is_free(Vec2{st[i].x, st[i].y})) << i;
    EXPECT_EQ(fs.component(Vec2{st[i].x, st[i].y}), w->team_component());
    EXPECT_GE(fs.clearance(fs.cell_of(Vec2{st[i].x, st[i].y})), planning::FreeSpace::kTurtlebot2Radius + 0.3) << i;
    // In the lower-left quarter of the map.
    EXPECT_LT(st[i].x, (b[0] + b[2]) / 2);
    EXPECT_LT(st[i].y, (b[1] + b[3]) / 2);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE(std::hypot(st[i].x - st[j].x, st[i].y - st[j].y), 1.0 - 1e-9) << i << " " << j;
  }
  // Together: the whole team within a few metres.
  for (std::size_t i = 1; i < st.size(); ++i) EXPECT_LT(std::hypot(st[i].x - st[0].x, st[i].y - st[0].y), 5.0);
  EXPECT_EQ(w->team_component(), 0);  // the largest component
}

TEST(SimWorld, TooSmallAComponentForTheTeamIsRefused) {
  // A 2 m x 2 m room: room for few robots 1 m apart once inflated by the footprint.
  planning::LoadedMap m;
  m.grid = planning::OccupancyGrid(20, 20, 0.1, {0, 0}, planning::Cell::kFree);
  WorldSettings s;
  s.robots = 8;
  s.test_pairs = 10;
  const auto w = SimWorld::create(std::move(m), hal::fake::paper_signal_params(), s);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("room for only"), std::string::npos) << w.error().message;
}

TEST(SimWorld, TestPairsAreFreeWithinRangeWithTheirWallsAndNoiselessTruth) {
  const auto w = office(4, 10000);
  ASSERT_TRUE(w);
  const auto& tp = w->test_pairs();
  ASSERT_EQ(tp.size(), 10000u);
  const auto& fs = w->free_space();
  double longest = 0.0;
  std::size_t with_walls = 0;
  for (const TestPair& t : tp) {
    const double d = distance(t.pair.src, t.pair.dst);
    longest = std::max(longest, d);
    ASSERT_LE(d, w->range_m());
    ASSERT_EQ(fs.component(t.pair.src), w->team_component());
    ASSERT_EQ(fs.component(t.pair.dst), w->team_component());
    ASSERT_EQ(t.pair.walls, planning::grid_wall_count(w->grid(), t.pair.src, t.pair.dst));
    ASSERT_DOUBLE_EQ(t.truth_dbm, hal::fake::mean_signal_dbm(w->params(), d, t.pair.walls));
    with_walls += t.pair.walls > 0;
  }
  EXPECT_GT(longest, 0.8 * w->range_m());  // the pairs span the range
  EXPECT_GT(with_walls, 1000u);            // and the office's walls
}

TEST(SimWorld, TestPairsAreDeterministicFromTheSeed) {
  const auto a = office(2, 500, 7), b = office(2, 500, 7), c = office(2, 500, 8);
  ASSERT_TRUE(a && b && c);
  std::size_t same_as_c = 0;
  for (std::size_t i = 0; i < 500; ++i) {
    EXPECT_EQ(a->test_pairs()[i].pair.src.x, b->test_pairs()[i].pair.src.x);
    EXPECT_EQ(a->test_pairs()[i].pair.dst.y, b->test_pairs()[i].pair.dst.y);
    same_as_c += a->test_pairs()[i].pair.src.x == c->test_pairs()[i].pair.src.x;
  }
  EXPECT_LT(same_as_c, 5u);
}

TEST(SimWorld, SignalArgumentsArePresetNamesOrSettings) {
  // commap-sim reads --signal through hal/fake/signal_settings (tests/hal/signal_settings_test).
  auto apply = [](std::vector<std::string> v) {
    hal::fake::TrueSignalSettings s;
    const bool ok = hal::fake::apply_signal_settings(v, s).ok();
    return std::pair{ok, s};
  };
  auto [ok, r] = apply({"20m"});
  ASSERT_TRUE(ok);
  EXPECT_DOUBLE_EQ(r.params.range_m, 20.0);
  EXPECT_DOUBLE_EQ(r.params.path_loss, hal::fake::range20_signal_params().path_loss);
  std::tie(ok, r) = apply({"noise_sigma_db=2.5"});
  ASSERT_TRUE(ok);
  EXPECT_DOUBLE_EQ(r.params.noise_sigma_db, 2.5);
  EXPECT_FALSE(apply({"10km"}).first);
  EXPECT_FALSE(apply({"path_loss=fast"}).first);
}

TEST(SimWorld, UnknownEnvironmentIsBadUsageAndAMissingYamlIsBadInput) {
  // The Error's kind is the exit status commap-sim (and commap-sitl) give; its message follows
  // "commap-sim: " as printed.
  WorldSettings s;
  s.env = "atlantis";
  auto w = SimWorld::load(s);
  ASSERT_FALSE(w);
  EXPECT_EQ(tools::exit_status(w.error()), tools::kExitUsage);
  EXPECT_EQ(w.error().message, "--env: unknown environment 'atlantis': expected one of office, cluttered, willow, grass, "
                               "or a map file ending in .yaml");
  s.env = "/nonexistent/map.yaml";
  w = SimWorld::load(s);
  ASSERT_FALSE(w);
  EXPECT_EQ(tools::exit_status(w.error()), tools::kExitBadInput);
  EXPECT_EQ(w.error().message, "--env: map YAML: /nonexistent/map.yaml: cannot open: No such file or directory");
  s.env = "office";
  s.signal_settings = {"path_loss=-"};
  w = SimWorld::load(s);
  ASSERT_FALSE(w);
  EXPECT_EQ(tools::exit_status(w.error()), tools::kExitUsage);
  EXPECT_EQ(w.error().message.rfind("--signal path_loss=-: not valid TOML", 0), 0u) << w.error().message;
  // A signal no robot can hear is a bad argument too; a map the team does not fit in is bad input.
  s.signal_settings = {"cutoff_dbm=-38"};
  w = SimWorld::load(s);
  ASSERT_FALSE(w);
  EXPECT_EQ(tools::exit_status(w.error()), tools::kExitUsage);
  EXPECT_EQ(w.error().message.rfind("--signal: p_d0_dbm -38 dBm (the signal at d0_m = 1 m) is not above cutoff_dbm -38 dBm", 0), 0u)
      << w.error().message;
  // A 2 m x 2 m room, all free: no room for 8 robots 1 m apart.
  commap::test::ScratchDir dir("sim-world");
  std::string cells;
  for (int i = 0; i < 400; ++i) cells += "254 ";
  commap::test::spit(dir("room.pgm"), "P2 20 20 255\n" + cells + "\n");
  commap::test::spit(dir("room.yaml"), "image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  s.env = dir("room.yaml");
  s.signal_settings.clear();
  s.robots = 8;
  w = SimWorld::load(s);
  ASSERT_FALSE(w);
  EXPECT_EQ(tools::exit_status(w.error()), tools::kExitBadInput);
  EXPECT_EQ(w.error().message.rfind("--env " + dir("room.yaml") + ": the largest free component has room for only ", 0), 0u)
      << w.error().message;
}

TEST(SimWorld, StreamSeedsDifferPerStreamAndRobot) {
  std::set<std::uint64_t> seen;
  for (auto s : {Stream::kTestPairs, Stream::kLinkNoise, Stream::kMedium, Stream::kPoseNoise, Stream::kMission,
                 Stream::kEmulator})
    for (int r = 0; r < 8; ++r) seen.insert(stream_seed(1, s, r));
  EXPECT_EQ(seen.size(), 48u);
  EXPECT_NE(stream_seed(1, Stream::kMedium), stream_seed(2, Stream::kMedium));
}

}  // namespace

namespace {
TEST(SimWorld, RealisticSignalGivesTheTestPairsTheirTruthAndTheMapsWallCounts) {
  auto map = commap::planning::load_environment("office");
  ASSERT_TRUE(map.ok());
  WorldSettings s;
  s.test_pairs = 300;
  commap::hal::fake::TrueSignalSettings sig;
  const std::vector<std::string> settings = {"realistic"};
  ASSERT_TRUE(commap::hal::fake::apply_signal_settings(settings, sig).ok());
  auto created = SimWorld::create(std::move(map.value()), sig, s);
  ASSERT_TRUE(created) << created.error().message;
  auto w = std::move(created.value());
  EXPECT_TRUE(w->realistic());
  const auto* real = dynamic_cast<const commap::hal::fake::RealisticSignal*>(&w->signal());
  ASSERT_NE(real, nullptr);
  // The truth is the realistic model's mean, which differs from the seed's wall-count model.
  auto seed_world = office(4, 300);
  ASSERT_TRUE(seed_world);
  double differ = 0.0;
  for (std::size_t i = 0; i < w->test_pairs().size(); ++i) {
    const TestPair& t = w->test_pairs()[i];
    EXPECT_DOUBLE_EQ(t.truth_dbm, real->mean_dbm(t.pair.src, t.pair.dst));
    EXPECT_EQ(t.pair.walls, w->walls(t.pair.src, t.pair.dst));
    differ += std::fabs(t.truth_dbm - seed_world->signal().mean_dbm(t.pair.src, t.pair.dst));
  }
  EXPECT_GT(differ / static_cast<double>(w->test_pairs().size()), 1.0);
}
}  // namespace
