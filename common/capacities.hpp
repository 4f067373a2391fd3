// The system's capacities in one place: each bound with the reason for its value, and
// static_asserts where two must agree; the layers' own names (kMaxTeam, kMaxSenders, ...) are these.
#pragma once

#include <cstddef>

namespace commap::capacity {

// ---- robots -------------------------------------------------------------------------------
// Robots in one team. The seed runs 2, 4 and 6; 8 leaves room for a spare pair while keeping the
// per-teammate buffers (reading-log indices, peer states) small.
inline constexpr std::size_t kMaxTeam = 8;
// Robot ids are 0..kRobotIds-1: the wire's sender ids. Arrays indexed by id (the replay window,
// the reading log's takers, the node's peers) have this many entries, so ids need not be dense.
inline constexpr std::size_t kRobotIds = 64;
static_assert(kMaxTeam <= kRobotIds, "every teammate needs its own robot id");
// RM (seed 000 III B): at most 2 leaders, each with at least one follower.
inline constexpr std::size_t kMaxRmLeaders = 2;
// MinMaxAssigner's exact assignment takes up to 5 followers per leader.
inline constexpr std::size_t kMaxRmFollowers = 5;
static_assert(2 * kMaxRmLeaders <= kMaxTeam, "a team must fit every RM leader with one follower");

// ---- the simulated signal -----------------------------------------------------------------
// Robot ids a signal parameter set can give a transmit offset to. The simulator and the bench
// number their robots 0..kMaxTeam-1; 32 leaves room for commap-world's --robots of a larger team.
inline constexpr std::size_t kSignalRobots = 32;
static_assert(kSignalRobots >= kMaxTeam, "every simulated teammate needs its transmit offset");

// ---- WiFi stations (nl80211) --------------------------------------------------------------
// Stations one nl80211 dump reports: the teammates and whatever else shares the network (an
// access point, laptops); more are left out of that dump. A MAC-to-robot table is as large.
inline constexpr std::size_t kMaxStations = 32;
static_assert(kMaxStations >= kMaxTeam, "a station dump must list every teammate");
// Teammates asked for one by one when a dump leaves them out: the team's MACs, with room to spare
// for a config that lists a robot twice under two MACs.
inline constexpr std::size_t kAskedPeers = 16;
static_assert(kAskedPeers >= kMaxTeam, "every teammate can be asked for by name");

// ---- the wire -----------------------------------------------------------------------------
// Teammates a readings message summarises (what each holds): 6 bytes each on the wire
// (wire version 2), so changing it changes the format.
inline constexpr std::size_t kSummaryPeers = 16;
static_assert(kSummaryPeers >= kMaxTeam, "a readings summary must name every teammate");

// ---- reads per poll (each bounds how long one HAL poll can take) ---------------------------
// Serial reads of 256 bytes per base poll: 16 x 256 bytes is 0.35 s of the Kobuki's 11.5 KB/s
// stream, so a poll at any sane rate drains the port, and a flood cannot hold the loop longer.
inline constexpr int kSerialReadsPerPoll = 16;
// Simulated-signal datagrams per poll: one per teammate's reply per loop period, with room for a
// backlog of a few periods.
inline constexpr int kSignalDatagramsPerPoll = 32;
static_assert(kSignalDatagramsPerPoll >= static_cast<int>(kMaxTeam), "a poll must take every teammate's reading");
// Pose datagrams per poll: a localiser sends at 10-50 Hz against the loop's 50 Hz, so 32 drains a
// second's backlog after a stall; only the newest is kept.
inline constexpr int kPoseDatagramsPerPoll = 32;

// ---- PM planning ----------------------------------------------------------------------------
// Joint waypoints one other pair contributes (Algorithm 1, line 1): its two broadcast paths
// walked every 5 m; extrapolate_joint widens the step to fit a longer path.
inline constexpr std::size_t kJointPerPair = 32;
// Joint waypoints a PM plan job carries: every other pair's (at most kMaxTeam / 2 pairs).
inline constexpr std::size_t kMaxJointWaypoints = kMaxTeam / 2 * kJointPerPair;
static_assert(kMaxJointWaypoints >= (kMaxTeam / 2 - 1) * kJointPerPair, "a job must hold every other pair's waypoints");

}  // namespace commap::capacity
