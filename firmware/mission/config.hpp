// What a robot's mission is told before it starts: who it is, its team (ids, MACs, roles,
// pairs), the strategy, and the limits. The robot's config file (firmware/config/) and the
// simulator (tools/commap-sim) both fill this in; the seed's parameters are the defaults.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/capacities.hpp"
#include "common/fixed_vector.hpp"
#include "common/pose.hpp"
#include "common/result.hpp"
#include "estimation/types.hpp"
#include "hal/rssi_source.hpp"

namespace commap::firmware {

// Robots in one team (common/capacities.hpp); ids are 0..capacity::kRobotIds-1.
inline constexpr std::size_t kMaxTeam = capacity::kMaxTeam;

// kGraph: seed 001's roadmap-graph plan, driven configuration by configuration
// (firmware/mission/graph_mission.cpp); its robots are solo.
enum class Strategy : std::uint8_t { kPm, kRand, kRm, kGraph };
// PM pairs a leader with one follower; RAND and graph robots are solo; RM (Region Mapping, seed
// 000 III B) gives each of at most kMaxRmLeaders leaders 1..kMaxRmFollowers followers. Only
// leaders hold and fit a GP.
enum class Role : std::uint8_t { kLeader, kFollower, kSolo };

const char* to_string(Strategy s);
const char* to_string(Role r);

struct Member {
  int id = 0;                 // 0..63, the radio and wire sender id
  hal::MacAddress mac{};      // its WiFi MAC: the RSSI source names peers by MAC
  Role role = Role::kSolo;
  int partner = -1;           // PM: the follower of a leader, the leader of a follower;
                              // RM: a follower's leader (a leader's followers name it; its own is -1)
};

// RM: the seed allows at most 2 leaders; MinMaxAssigner takes up to 5 followers.
inline constexpr std::size_t kMaxRmLeaders = capacity::kMaxRmLeaders;
inline constexpr std::size_t kMaxRmFollowers = capacity::kMaxRmFollowers;

struct Team {
  FixedVector<Member, kMaxTeam> members;
  const Member* find(int id) const {
    for (const Member& m : members) if (m.id == id) return &m;
    return nullptr;
  }
  int find_mac(const hal::MacAddress& mac) const {
    for (const Member& m : members) if (m.mac == mac) return m.id;
    return hal::kUnknownRobot;
  }
};

// The seed's parameters by team size and strategy (../shared/reference/simulation.md).
// Polling period: 2 robots 3 s (PM) / 3.5 s (RAND); 4 robots 5 / 10 s; 6 robots 10 / 18 s.
double seed_poll_period_s(std::size_t team_size, Strategy s);
// d_min: 25, 20, 15 m for 2, 4, 6 robots.
double seed_d_min_m(std::size_t team_size);
// RM's n_w: 3 |R_f|, 2 |R_f|, |R_f| waypoints for 2, 4, 6 robots (at most 12).
int seed_rm_waypoints(std::size_t team_size, std::size_t followers);

// The shortest mission a robot's config (mission.limits.minutes) and commap-sim's --minutes
// accept: 0.001 minutes (60 ms), one period of the 20 ms loop (firmware/loop/scheduler.hpp)
// rounded up to a number that prints as typed. Anything shorter (1e-300) is a mistyped value,
// not a mission.
inline constexpr double kMinMissionMinutes = 0.001;

struct MissionLimits {
  double minutes = 30.0;          // mission length; then the final merge (kMinMissionMinutes..1440 in a config)
  double cruise_m_s = 0.45;       // a TurtleBot 2's cruise speed (the seed authors' 0.45 m/s)
  double max_turn_rad_s = 1.2;
  double poll_period_s = 0.0;     // 0: the seed's table for this team size and strategy
  double range_m = 50.0;          // R_c
  double d_min_m = 0.0;           // 0: the seed's table
  int candidates = 10000;         // n_s^PM
  int rm_regions = 100;           // n_s^RM
  int rm_waypoints = 0;           // n_w; 0: the seed's table for the team size and group
  double deadline_tolerance = 0.04;  // 4 % over the longer estimated arrival
  double fit_budget_s = 0.25;     // a leader's GP refit at replanning
  double plan_budget_s = 0.25;    // the PM planner after the fit
  double leader_silence_s = 15.0; // a follower that hears nothing from its leader for this long goes to its backup
  double arrive_radius_m = 0.4;   // a target is reached within this distance
  // The weakest signal the radio reports (the seed's -93 dBm): a poll a teammate does not answer
  // says the link was below this, and that is the censored reading's rssi_dbm.
  double link_cutoff_dbm = -93.0;
};

// Strategy::kGraph: this robot's place at each step of the team's plan (planning/graph_plan.hpp),
// step 0 first. At every step the robot waits for the team, polls once and moves on.
inline constexpr std::size_t kMaxGraphSteps = 1024;
using GraphRoute = FixedVector<Vec2, kMaxGraphSteps>;

struct MissionConfig {
  int self = 0;
  Team team;
  Strategy strategy = Strategy::kPm;
  MissionLimits limits;
  std::uint64_t seed = 1;         // RAND's destinations, PM's candidates
  Pose2 start;                    // where the robot starts, in the map frame
  estimation::ModelConfig model;  // the leaders' GP
  // Budgets: on a robot the fit and the planner stop at their time limits (fit_budget_s,
  // plan_budget_s, measured with the board's clock). The simulator, whose results must not
  // depend on the machine, bounds them by work instead: at most fit_evaluations data passes and
  // every candidate scored.
  bool wall_clock_budgets = true;
  std::uint32_t fit_evaluations = 12;
  GraphRoute graph_route;         // Strategy::kGraph only
};

// Checks a config against itself (ids, roles, partners, limits): an Error saying what is wrong
// when it is not sound.
Status check(const MissionConfig& config);

}  // namespace commap::firmware
