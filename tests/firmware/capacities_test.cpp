// The layers' capacities are common/capacities.hpp's and the ones that must agree do: at compile
// time (a disagreement does not build) and, where a buffer fills at run time, by filling it.
#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <vector>

#include "common/capacities.hpp"
#include "common/fixed_vector.hpp"
#include "firmware/mission/config.hpp"
#include "firmware/readings/reading_log.hpp"
#include "firmware/wire/auth.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/fake/signal_model.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/station_cache.hpp"
#include "hal/pose/udp_pose_source.hpp"
#include "planning/pm_planner.hpp"

namespace commap {
namespace {

namespace cap = capacity;

// One team size everywhere.
static_assert(firmware::kMaxTeam == cap::kMaxTeam);
static_assert(decltype(firmware::Team::members)::capacity() == cap::kMaxTeam);
// Everything indexed by robot id covers the same ids: what the replay window accepts and the
// reading log (and the node's peers, sized by it) can index.
static_assert(firmware::wire::ReplayWindow::kMaxSenders == static_cast<int>(cap::kRobotIds));
static_assert(firmware::ReadingLog::kMaxTakers == firmware::wire::ReplayWindow::kMaxSenders);
// A readings summary names every teammate; its size is the wire format's.
static_assert(firmware::wire::kMaxSummaryPeers >= static_cast<int>(firmware::kMaxTeam));
static_assert(firmware::wire::kMaxSummaryPeers == static_cast<int>(cap::kSummaryPeers));
// nl80211: a dump lists the team, and every teammate can be asked for by name.
static_assert(hal::kMaxPeers == hal::nl::StationCache::kMaxStations);
static_assert(hal::nl::StationCache::kMaxPeers >= firmware::kMaxTeam);
// The simulated signal gives every simulated teammate (ids 0..kMaxTeam-1) its transmit offset.
static_assert(hal::fake::kMaxSignalRobots >= static_cast<int>(firmware::kMaxTeam));
static_assert(hal::UdpPoseSource::kMaxReadsPerPoll == cap::kPoseDatagramsPerPoll);
// A PM job's joint waypoints (a FixedVector of kMaxJointWaypoints, firmware/node_impl.hpp) are all
// resolved once per plan by the planner.
static_assert(planning::PmPlanner::kMaxJoint >= cap::kMaxJointWaypoints);

TEST(Capacities, EveryOtherPairsJointWaypointsFitAJob) {
  // Every other leader's two broadcast paths at their longest (kMaxPathPoints points, 100 m
  // apart), extrapolated as the mission does: the job holds all of them.
  std::vector<Vec2> path;
  for (int i = 0; i < firmware::wire::kMaxPathPoints; ++i) path.push_back({100.0 * i, (i % 2) * 100.0});
  FixedVector<planning::JointWaypoint, cap::kMaxJointWaypoints> joint;  // as the job holds them
  std::size_t total = 0;
  for (std::size_t leader = 1; leader < cap::kMaxTeam / 2; ++leader) {
    std::array<planning::JointWaypoint, cap::kJointPerPair> buf{};
    const std::size_t n = planning::extrapolate_joint(path, path, 5.0, buf);
    EXPECT_EQ(n, cap::kJointPerPair);  // the step widened to fill the buffer, not overrun it
    for (std::size_t i = 0; i < n; ++i) EXPECT_TRUE(joint.push_back(buf[i]));
    total += n;
  }
  EXPECT_EQ(joint.size(), total);
  EXPECT_LE(total, planning::PmPlanner::kMaxJoint);
}

TEST(Capacities, ReplayWindowAcceptsEveryRobotIdAndNoMore) {
  firmware::wire::ReplayWindow w;
  using V = firmware::wire::ReplayWindow::Verdict;
  EXPECT_EQ(w.check(0, 1), V::kFresh);
  EXPECT_EQ(w.check(static_cast<int>(cap::kRobotIds) - 1, 1), V::kFresh);
  EXPECT_EQ(w.check(static_cast<int>(cap::kRobotIds), 1), V::kBadSender);
}

}  // namespace
}  // namespace commap
