// commap-sim's missions: whole short missions through the lockstep loop
// (tools/commap-sim/simulation.hpp) over real firmware::Node instances, and through the
// program (skipped when build/commap-sim is not built).
#include <cstdio>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "estimation/map_file.hpp"
#include "tests/tools/run_tool.hpp"

#include "planning/environments.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/heap_tripwire.hpp"
#include "tools/commap-sim/simulation.hpp"

namespace {

using namespace commap;
using namespace commap::sim;

std::unique_ptr<SimWorld> world(const SimOptions& o, int pairs = 2000) {
  WorldSettings ws;
  ws.env = o.env;
  ws.robots = o.robots;
  ws.seed = o.seed;
  ws.test_pairs = pairs;
  auto w = SimWorld::load(ws);
  EXPECT_TRUE(w) << w.error().message;
  return w ? std::move(w.value()) : nullptr;
}

TEST(SimMission, AWholeShortMissionNeverAllocatesAfterInitialisation) {
  SimOptions o;
  o.robots = 4;
  o.minutes = 2.0;
  o.quiet = true;
  o.loss = 0.1;
  o.kills = {{3, 1.0}};
  const auto w = world(o);
  ASSERT_TRUE(w);
  auto created = Simulation::create(o, *w);
  ASSERT_TRUE(created) << created.error().message;
  const std::unique_ptr<Simulation> sim = std::move(created.value());
  {
    commap::test::HeapTripwire trip;
    sim->run(nullptr);
    sim->finish();
    EXPECT_EQ(trip.violations(), 0u);
  }
  EXPECT_GE(sim->rows().size(), 4u);  // 30, 60, 90, 120 s and the final row
  EXPECT_GT(sim->team_map().readings(), 0u);
}

// A mission the firmware refuses (the CLI's range checks stand in front of this on the command
// line) is create()'s Error, naming the robot, not a simulator built half-way.
TEST(SimMission, CreateRefusesWhatTheFirmwareRefusesNamingTheRobot) {
  SimOptions o;
  o.robots = 2;
  o.quiet = true;
  const auto w = world(o, 100);
  ASSERT_TRUE(w);
  // 1e-300 is below one loop period: the robot config refuses it, and so does the firmware's
  // own check of a config built in code.
  for (const double minutes : {0.0, 1e-300, 0.000999, 1440.5}) {
    o.minutes = minutes;
    const auto created = Simulation::create(o, *w);
    ASSERT_FALSE(created) << minutes;
    EXPECT_EQ(created.error().message, "robot 0: minutes must be in [0.001, 1440]") << minutes;
  }
}

TEST(SimMission, RobotsDriveOnlyInTheFreeSpace) {
  // The firmware plans in the free space (the map inflated by the footprint) and dead reckoning
  // over the emulator is exact to centimetres in 3 minutes, so the true poses should stay in
  // it. The emulator simulates no contact: a robot whose path crosses a wall drives through it,
  // and only this check sees it.
  SimOptions o;
  o.robots = 4;
  o.minutes = 3.0;
  o.quiet = true;
  const auto w = world(o);
  ASSERT_TRUE(w);
  auto created = Simulation::create(o, *w);
  ASSERT_TRUE(created) << created.error().message;
  const std::unique_ptr<Simulation> sim = std::move(created.value());
  sim->run(nullptr);
  for (int i = 0; i < sim->robots(); ++i) {
    EXPECT_LT(sim->off_free_space_s(i), 1.0) << "robot " << i;
    const Pose2 t = sim->fleet().board(i).true_pose(), n = sim->node(i).pose();
    EXPECT_LT(std::hypot(t.x - n.x, t.y - n.y), 0.2) << "robot " << i << ": its estimate left the truth";
  }
}

TEST(SimMission, SurvivorsFinishAndNoReadingThatReachedASurvivorIsLost) {
  SimOptions o;
  o.robots = 4;
  o.minutes = 4.0;
  o.quiet = true;
  o.loss = 0.3;
  o.kills = {{1, 1.5}};
  const auto w = world(o);
  ASSERT_TRUE(w);
  auto created = Simulation::create(o, *w);
  ASSERT_TRUE(created) << created.error().message;
  const std::unique_ptr<Simulation> sim = std::move(created.value());
  sim->run(nullptr);
  sim->finish();
  const auto& store = sim->team_map().map().store();
  std::size_t survivor_readings = 0;
  for (int i = 0; i < sim->robots(); ++i) {
    if (sim->killed(i)) {
      EXPECT_EQ(sim->node(i).mode(), firmware::Mode::kStopped) << i;
      continue;
    }
    EXPECT_EQ(sim->node(i).mode(), firmware::Mode::kFinished) << "robot " << i;
    for (const estimation::Reading& r : sim->node(i).readings()) {
      ASSERT_TRUE(store.contains(r.robot, r.seq)) << "robot " << i << " holds (" << r.robot << ", " << r.seq
                                                  << ") which the final map lacks";
      ++survivor_readings;
    }
  }
  EXPECT_TRUE(sim->killed(1));
  // The killed robot stands still from its kill (1.5 min; a trajectory point a second) on.
  const auto& tr = sim->trajectories()[1];
  ASSERT_GT(tr.size(), 200u);
  for (std::size_t k = 92; k < tr.size(); ++k) {
    EXPECT_EQ(tr[k].x, tr[91].x) << k;
    EXPECT_EQ(tr[k].y, tr[91].y) << k;
  }
  EXPECT_GT(survivor_readings, 0u);
  EXPECT_GT(sim->fleet().medium().counters().lost, 0u);
}

TEST(SimMission, TheSameOptionsGiveTheSameRowsAndAnotherSeedOthers) {
  SimOptions o;
  o.robots = 2;
  o.minutes = 1.5;
  o.quiet = true;
  o.loss = 0.2;
  auto rows = [](const SimOptions& opt) {
    const auto w = world(opt, 1000);
    auto created = Simulation::create(opt, *w);
    EXPECT_TRUE(created) << created.error().message;
    if (!created) return std::string();
    const std::unique_ptr<Simulation> sim = std::move(created.value());
    sim->run(nullptr);
    sim->finish();
    return format_metrics_csv(sim->rows());
  };
  const std::string a = rows(o), b = rows(o);
  EXPECT_EQ(a, b);
  o.seed = 2;
  EXPECT_NE(rows(o), a);
}

TEST(SimMission, AShortRmMissionPlansRegionsAndMaps) {
  SimOptions o;
  o.strategy = firmware::Strategy::kRm;
  o.robots = 4;  // RM-2: leaders 0 and 2
  o.minutes = 4.0;
  o.quiet = true;
  const auto w = world(o, 1000);
  ASSERT_TRUE(w);
  auto created = Simulation::create(o, *w);
  ASSERT_TRUE(created) << created.error().message;
  const std::unique_ptr<Simulation> sim = std::move(created.value());
  sim->run(nullptr);
  sim->finish();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(sim->node(i).role(), i % 2 == 0 ? firmware::Role::kLeader : firmware::Role::kFollower) << i;
    EXPECT_EQ(sim->node(i).mode(), firmware::Mode::kFinished) << "robot " << i;
    EXPECT_GT(sim->node(i).distance_m(), 10.0) << "robot " << i;
  }
  EXPECT_GE(sim->node(0).counters().plans, 1u);
  EXPECT_GE(sim->node(2).counters().plans, 1u);
  ASSERT_GE(sim->rows().size(), 2u);
  EXPECT_GT(sim->team_map().readings(), 100u);
  // The map learnt something: the last row's error is below the first's.
  EXPECT_LT(sim->rows().back().rmse_db, sim->rows().front().rmse_db);
}

// ---- the program ----

class SimRun : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(commap::test::tool_path("commap-sim")))
      GTEST_SKIP() << commap::test::tool_path("commap-sim")
                   << " is not built (make)";
  }
};

TEST_F(SimRun, TheSameSeedGivesTheSameMetricsCsvByteForByte) {
  commap::test::ScratchDir dir("sim-det");
  const std::string common = "--robots 2 --minutes 2 --seed 5 --loss 0.1 --quiet --out ";
  auto a = commap::test::run_tool("commap-sim", common + dir("a"));
  ASSERT_EQ(a.status, 0) << a.out;
  auto b = commap::test::run_tool("commap-sim", common + dir("b"));
  ASSERT_EQ(b.status, 0) << b.out;
  const std::string ca = commap::test::slurp(dir("a/metrics.csv")), cb = commap::test::slurp(dir("b/metrics.csv"));
  EXPECT_EQ(ca.substr(0, ca.find('\n')), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier");
  EXPECT_GE(std::count(ca.begin(), ca.end(), '\n'), 5);
  EXPECT_EQ(ca, cb);
  // Another seed, another mission.
  auto c = commap::test::run_tool("commap-sim", "--robots 2 --minutes 2 --seed 6 --loss 0.1 --quiet --out " + dir("c"));
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_NE(commap::test::slurp(dir("c/metrics.csv")), ca);
  for (const char* f : {"summary.json", "map.cmap", "metrics.png", "map.png", "trajectories.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir(std::string("a/") + f))) << f;
  // trajectories.csv: both robots' true poses once a second, from 0 to the end (2 min and the
  // final merge), by time then robot; the same bytes for the same seed.
  const std::string tr = commap::test::slurp(dir("a/trajectories.csv"));
  EXPECT_EQ(tr, commap::test::slurp(dir("b/trajectories.csv")));
  std::stringstream lines(tr);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "t_s,robot,x,y,yaw");
  int rows = 0;
  double last_t = -1.0;
  while (std::getline(lines, line)) {
    double t = 0, x = 0, y = 0, yaw = 0;
    int robot = -1;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%d,%lf,%lf,%lf", &t, &robot, &x, &y, &yaw), 5) << line;
    EXPECT_EQ(robot, rows % 2) << line;
    EXPECT_GE(t, last_t) << line;
    EXPECT_TRUE(std::isfinite(x) && std::isfinite(y) && std::fabs(yaw) <= 3.1416) << line;
    last_t = t;
    ++rows;
  }
  EXPECT_GE(rows, 2 * 121);
  EXPECT_GE(last_t, 120.0);
  // map.cmap is the merged map of the last row, with its readings.
  commap::estimation::MapMeta meta;
  auto map = commap::estimation::CommMap::create(commap::estimation::ModelConfig{});
  ASSERT_EQ(commap::test::error_text(commap::estimation::load_map_file(dir("a/map.cmap"), *map, meta)), "");
  const std::string last = ca.substr(ca.rfind('\n', ca.size() - 2) + 1);
  std::stringstream row(last);
  std::string field;
  for (int k = 0; k < 5; ++k) std::getline(row, field, ',');
  EXPECT_EQ(std::to_string(map->store().size()), field) << last;
  EXPECT_GT(map->store().size(), 0u);
  EXPECT_TRUE(map->ready());
  EXPECT_EQ(meta.env, "office");
}

TEST_F(SimRun, KillAndLossRunToTheEndAndTheSummarySaysWho) {
  commap::test::ScratchDir dir("sim-kill");
  auto r = commap::test::run_tool("commap-sim", "--robots 4 --minutes 3 --loss 0.3 --kill 2@1 --timing-report --out " +
                                                    dir("o"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("== robot 3"), std::string::npos) << r.out;  // --timing-report
  EXPECT_NE(r.out.find("metrics.png"), std::string::npos) << r.out;
  const std::string j = commap::test::slurp(dir("o/summary.json"));
  EXPECT_NE(j.find("\"killed\": true"), std::string::npos) << j;
  EXPECT_NE(j.find("\"mode\": \"finished\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"speedup\""), std::string::npos) << j;
}

}  // namespace
