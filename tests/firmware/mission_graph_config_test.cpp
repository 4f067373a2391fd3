// The mission config's checks for the graph strategy (seed 001): solo robots with a route of
// finite places; its name.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "firmware/mission/config.hpp"

namespace commap::firmware {
namespace {

MissionConfig graph_pair() {
  MissionConfig c;
  c.self = 0;
  c.strategy = Strategy::kGraph;
  (void)c.team.members.push_back({0, {2, 0, 0, 0, 0, 0}, Role::kSolo, -1});
  (void)c.team.members.push_back({1, {2, 0, 0, 0, 0, 1}, Role::kSolo, -1});
  (void)c.graph_route.push_back({1.0, 2.0});
  (void)c.graph_route.push_back({5.0, 2.0});
  return c;
}

TEST(MissionGraphConfig, AcceptsSoloRobotsWithARoute) {
  EXPECT_TRUE(check(graph_pair()).ok());
  EXPECT_STREQ(to_string(Strategy::kGraph), "graph");
}

TEST(MissionGraphConfig, RefusesPairsNoRouteAndBadPlaces) {
  auto expect_error = [](const MissionConfig& c, const char* fragment) {
    const Status e = check(c);
    ASSERT_FALSE(e.ok()) << fragment;
    EXPECT_NE(e.error().message.find(fragment), std::string::npos) << e.error().message;
  };
  MissionConfig c = graph_pair();
  c.team.members[0].role = Role::kLeader;
  c.team.members[0].partner = 1;
  expect_error(c, "graph robots are solo");
  c = graph_pair();
  c.graph_route.clear();
  expect_error(c, "has no route");
  c = graph_pair();
  c.graph_route[1].y = std::nan("");
  expect_error(c, "not finite");
}

}  // namespace
}  // namespace commap::firmware
