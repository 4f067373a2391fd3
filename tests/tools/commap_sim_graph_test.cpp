// commap-sim's graph strategy (seed 001): a short mission through the lockstep loop over real
// firmware nodes (the robots go through the plan's configurations together, each step measured
// with a poll, nothing allocated after initialisation), the routes against the plan, and the
// flags' refusals.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "tests/support/heap_tripwire.hpp"
#include "tests/tools/run_tool.hpp"
#include "tools/commap-sim/graph_routes.hpp"
#include "tools/commap-sim/simulation.hpp"

namespace {

using namespace commap;
using namespace commap::sim;

// check_options's refusal, its message; it must be a usage error (commap-sim and commap-sitl
// exit 2 with it). "(accepted)" when the options pass.
std::string refusal(const SimOptions& o) {
  const Status s = check_options(o);
  if (s) return "(accepted)";
  EXPECT_EQ(s.error().kind, Error::Kind::kUsage) << s.error().message;
  return s.error().message;
}

std::unique_ptr<SimWorld> world(const SimOptions& o) {
  WorldSettings ws;
  ws.env = o.env;
  ws.robots = o.robots;
  ws.seed = o.seed;
  ws.test_pairs = 500;
  auto w = SimWorld::load(ws);
  EXPECT_TRUE(w) << w.error().message;
  return w ? std::move(w.value()) : nullptr;
}

TEST(SimGraph, RoutesFollowThePlanFromTheStarts) {
  SimOptions o;
  o.robots = 3;
  o.strategy = firmware::Strategy::kGraph;
  const auto w = world(o);
  ASSERT_TRUE(w);
  auto r = graph_routes(o, *w);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const GraphRoutes& g = r.value();
  EXPECT_EQ(g.method, "greedy");
  ASSERT_EQ(g.routes.size(), 3u);
  EXPECT_GT(g.links, 10u);
  for (const auto& route : g.routes) {
    EXPECT_EQ(route.size(), std::min<std::size_t>(g.steps, firmware::kMaxGraphSteps));
    for (const Vec2 p : route) EXPECT_TRUE(w->free_space().is_free(p));
    // Step 0 is the node nearest the robot's start (the starts are 1 m apart; squares of 8 m).
  }
  for (int i = 0; i < 3; ++i) EXPECT_LT(distance(g.routes[static_cast<std::size_t>(i)][0], Vec2{w->starts()[static_cast<std::size_t>(i)].x, w->starts()[static_cast<std::size_t>(i)].y}), 12.0);
  // At every step the robots stand on distinct nodes.
  for (std::size_t s = 0; s < g.routes[0].size(); ++s)
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b)
        EXPECT_GT(distance(g.routes[static_cast<std::size_t>(a)][s], g.routes[static_cast<std::size_t>(b)][s]), 0.1);
}

TEST(SimGraph, AShortMissionGoesThroughConfigurationsTogether) {
  SimOptions o;
  o.robots = 2;
  o.strategy = firmware::Strategy::kGraph;
  o.minutes = 3.0;
  o.quiet = true;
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
  const auto& c0 = sim->node(0).counters();
  const auto& c1 = sim->node(1).counters();
  // Configurations measured: several in 3 minutes, and the robots in step (one at most ahead).
  EXPECT_GE(c0.configurations, 4u);
  EXPECT_LE(c0.configurations > c1.configurations ? c0.configurations - c1.configurations
                                                  : c1.configurations - c0.configurations,
            1u);
  EXPECT_EQ(c0.plans + c1.plans + c0.destinations + c1.destinations, 0u);  // counted as configurations only
  // One poll per configuration on top of the periodic ones, every one answered in range.
  EXPECT_GT(c0.polls_sent, c0.configurations);
  EXPECT_GT(c0.readings_taken + c1.readings_taken, 2 * c0.configurations);
  EXPECT_GT(sim->team_map().readings(), 0u);
}

TEST(SimGraph, FlagsAreChecked) {
  SimOptions o;
  o.strategy = firmware::Strategy::kGraph;
  o.robots = 1;
  EXPECT_NE(refusal(o).find("--robots"), std::string::npos);
  o.robots = 2;
  EXPECT_TRUE(check_options(o).ok()) << refusal(o);
  o.graph_cell_m = 0.1;
  EXPECT_NE(refusal(o).find("--graph-cell"), std::string::npos);
  o.graph_cell_m = 8;
  o.graph_range_m = 0;
  EXPECT_NE(refusal(o).find("--graph-range"), std::string::npos);
}

TEST(SimGraph, TheProgramRunsAGraphMissionAndRefusesBadFlags) {
  if (!std::filesystem::exists(commap::test::tool_path("commap-sim"))) GTEST_SKIP() << "commap-sim is not built";
  commap::test::ScratchDir dir("simgraph");
  const auto ok = commap::test::run_tool("commap-sim", "--strategy graph --robots 2 --minutes 1 --quiet --out " + dir(""));
  EXPECT_EQ(ok.status, 0) << ok.out;
  const std::string summary = commap::test::slurp(dir("summary.json"));
  EXPECT_NE(summary.find("\"strategy\": \"graph\""), std::string::npos) << summary.substr(0, 400);
  const auto one = commap::test::run_tool("commap-sim", "--strategy graph --robots 1 --out " + dir(""));
  EXPECT_EQ(one.status, 2) << one.out;
  EXPECT_NE(one.out.find("graph strategy"), std::string::npos) << one.out;
  const auto far = commap::test::run_tool("commap-sim", "--strategy graph --graph-range 100 --robots 2 --minutes 1 --out " + dir(""));
  EXPECT_EQ(far.status, 1) << far.out;
  EXPECT_NE(far.out.find("--graph-range"), std::string::npos) << far.out;
}

}  // namespace
