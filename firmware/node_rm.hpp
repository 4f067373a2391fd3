// What a Node keeps for Region Mapping (seed 000, section III B): the leader's region job inputs
// and plan, its directives to each follower and their acks; the follower's directive and its
// progress along the waypoints. Part of Node::Impl (node_impl.hpp); the state machines are in
// node_mission_rm.cpp. Fixed size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "common/fixed_vector.hpp"
#include "common/vec2.hpp"
#include "firmware/mission/config.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/clock.hpp"
#include "planning/rm_planner.hpp"

namespace commap::firmware {

// The inputs and output of a leader's region job (JobKind::kPlanRegion).
struct RmJob {
  FixedVector<int, kMaxRmFollowers> follower_ids;   // the followers planned for, in order
  FixedVector<Vec2, kMaxRmFollowers> followers;     // their positions
  FixedVector<Vec2, kMaxTeam> other_centres;        // P_c, from the other leaders' states
  planning::RmPlan plan;
};

// A follower's walk through one leg (safe destination, each waypoint, the backup): ask for a
// path, drive it, done (there, or the place cannot be reached).
enum class RmLeg : std::uint8_t { kNeedPath, kAsked, kDriving, kDone };

struct RmState {
  // ---- leader ----
  FixedVector<int, kMaxRmFollowers> group;          // every follower of this leader
  FixedVector<int, kMaxRmFollowers> round;          // those of the current plan (acked)
  std::array<wire::RmDirectiveMsg, kMaxRmFollowers> directives{};  // per follower of the job
  std::array<bool, kMaxRmFollowers> acked{};
  bool have_centre = false;
  Vec2 centre{};                                    // the region being mapped (broadcast)
  hal::Nanos survey_deadline = 0;                   // step (4)'s: the longest path's estimate
  int waypoints = 2;                                // n_w for this group
  // ---- follower ----
  wire::RmDirectiveMsg directive;                   // the current plan (plan_id 0: none yet)
  std::size_t next_waypoint = 0;
  RmLeg leg = RmLeg::kNeedPath;
};

}  // namespace commap::firmware
