// The seed's parameter tables and the config's self-check (see config.hpp).
#include "firmware/mission/config.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace commap::firmware {

const char* to_string(Strategy s) {
  switch (s) {
    case Strategy::kPm: return "pm";
    case Strategy::kRand: return "rand";
    case Strategy::kRm: return "rm";
    case Strategy::kGraph: return "graph";
  }
  return "?";
}

const char* to_string(Role r) {
  switch (r) {
    case Role::kLeader: return "leader";
    case Role::kFollower: return "follower";
    case Role::kSolo: return "solo";
  }
  return "?";
}

double seed_poll_period_s(std::size_t team_size, Strategy s) {
  const bool pm = s != Strategy::kRand;  // the seed gives RM the periods of PM
  if (team_size <= 2) return pm ? 3.0 : 3.5;
  if (team_size <= 4) return pm ? 5.0 : 10.0;
  return pm ? 10.0 : 18.0;
}

double seed_d_min_m(std::size_t team_size) {
  if (team_size <= 2) return 25.0;
  if (team_size <= 4) return 20.0;
  return 15.0;
}

int seed_rm_waypoints(std::size_t team_size, std::size_t followers) {
  const std::size_t per = team_size <= 2 ? 3 : team_size <= 4 ? 2 : 1;
  return static_cast<int>(std::clamp<std::size_t>(per * followers, 1, 12));
}

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
Error err(const std::string& what) { return Error{what}; }

// RM: leaders (at most kMaxRmLeaders) with 1..kMaxRmFollowers followers each, every follower
// naming a leader of the team.
Status check_rm_team(const Team& team) {
  std::size_t leaders = 0;
  for (const Member& m : team.members) {
    const std::string who = "robot " + std::to_string(m.id);
    if (m.role == Role::kSolo) return err(who + ": RM robots are leaders or followers");
    if (m.role == Role::kLeader) {
      ++leaders;
      std::size_t followers = 0;
      for (const Member& f : team.members) followers += f.role == Role::kFollower && f.partner == m.id ? 1 : 0;
      if (followers < 1 || followers > kMaxRmFollowers)
        return err(who + ": an RM leader needs 1 to " + std::to_string(kMaxRmFollowers) + " followers, it has " +
                   std::to_string(followers));
      continue;
    }
    const Member* l = team.find(m.partner);
    if (l == nullptr || l->role != Role::kLeader)
      return err(who + ": an RM follower names its leader as partner, and " + std::to_string(m.partner) + " is not a leader of the team");
  }
  if (leaders > kMaxRmLeaders)
    return err("RM has at most " + std::to_string(kMaxRmLeaders) + " leaders, the team has " + std::to_string(leaders));
  return Done{};
}

}  // namespace

Status check(const MissionConfig& c) {
  if (c.team.members.empty()) return err("the team has no members");
  for (std::size_t i = 0; i < c.team.members.size(); ++i) {
    const Member& m = c.team.members[i];
    if (m.id < 0 || m.id > 63) return err("robot id " + std::to_string(m.id) + " is outside 0..63");
    for (std::size_t j = 0; j < i; ++j) {
      if (c.team.members[j].id == m.id) return err("robot id " + std::to_string(m.id) + " is in the team twice");
      if (c.team.members[j].mac == m.mac) return err("robots " + std::to_string(c.team.members[j].id) + " and " +
                                                     std::to_string(m.id) + " have the same MAC");
    }
  }
  for (const Member& m : c.team.members) {
    if (c.strategy == Strategy::kRand && m.role != Role::kSolo)
      return err("robot " + std::to_string(m.id) + ": RAND robots are solo, not " + to_string(m.role));
    if (c.strategy == Strategy::kGraph && m.role != Role::kSolo)
      return err("robot " + std::to_string(m.id) + ": graph robots are solo, not " + to_string(m.role));
    if (c.strategy == Strategy::kPm) {
      if (m.role == Role::kSolo) return err("robot " + std::to_string(m.id) + ": PM robots are leaders or followers");
      const Member* p = c.team.find(m.partner);
      if (p == nullptr) return err("robot " + std::to_string(m.id) + ": partner " + std::to_string(m.partner) + " is not in the team");
      if (p->role == m.role || p->partner != m.id)
        return err("robot " + std::to_string(m.id) + " and its partner " + std::to_string(p->id) +
                   " are not a leader and a follower that name each other");
    }
  }
  if (c.strategy == Strategy::kRm) {
    if (Status s = check_rm_team(c.team); !s) return s;
  }
  if (c.team.find(c.self) == nullptr) return err("this robot's id " + std::to_string(c.self) + " is not in the team");
  const MissionLimits& l = c.limits;
  // The robot config's own bound (firmware/config/robot_config.cpp), so that a MissionConfig built
  // in code (the simulator, a test) cannot run a mission shorter than one loop period either.
  if (!std::isfinite(l.minutes) || l.minutes < kMinMissionMinutes || l.minutes > 24 * 60)
    return err("minutes must be in [0.001, 1440]");
  if (!positive(l.cruise_m_s) || l.cruise_m_s > 0.7) return err("cruise speed must be in (0, 0.7] m/s (a Kobuki's top speed)");
  if (!positive(l.max_turn_rad_s) || l.max_turn_rad_s > 3.2) return err("turn rate must be in (0, 3.2] rad/s");
  if (!std::isfinite(l.poll_period_s) || l.poll_period_s < 0 || l.poll_period_s > 600) return err("poll period must be in [0, 600] s (0: the seed's)");
  if (!positive(l.range_m) || l.range_m > 1000) return err("range must be in (0, 1000] m");
  if (!std::isfinite(l.d_min_m) || l.d_min_m < 0 || l.d_min_m > 1000) return err("d_min must be in [0, 1000] m (0: the seed's)");
  if (l.candidates < 1 || l.candidates > 10000) return err("candidates must be in 1..10000");
  if (l.rm_regions < 1 || l.rm_regions > 1000) return err("RM regions must be in 1..1000");
  if (l.rm_waypoints < 0 || l.rm_waypoints > 12) return err("RM waypoints must be in 0..12 (0: the seed's)");
  if (!std::isfinite(l.deadline_tolerance) || l.deadline_tolerance < 0 || l.deadline_tolerance > 10) return err("deadline tolerance must be in [0, 10]");
  if (!positive(l.fit_budget_s) || l.fit_budget_s > 60) return err("fit budget must be in (0, 60] s");
  if (!positive(l.plan_budget_s) || l.plan_budget_s > 60) return err("plan budget must be in (0, 60] s");
  if (!positive(l.leader_silence_s) || l.leader_silence_s > 3600) return err("leader silence must be in (0, 3600] s");
  if (!positive(l.arrive_radius_m) || l.arrive_radius_m > 10) return err("arrive radius must be in (0, 10] m");
  // The wire's range of signals: censored readings carry the cutoff to every teammate.
  if (!std::isfinite(l.link_cutoff_dbm) || l.link_cutoff_dbm < -120 || l.link_cutoff_dbm > 0)
    return err("link cutoff must be in [-120, 0] dBm");
  if (!std::isfinite(c.start.x) || !std::isfinite(c.start.y) || !std::isfinite(c.start.yaw)) return err("start pose is not finite");
  if (c.fit_evaluations < 1) return err("fit evaluations must be at least 1");
  if (c.strategy == Strategy::kGraph && c.graph_route.empty()) return err("graph strategy: the robot has no route (no plan)");
  for (const Vec2 p : c.graph_route)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return err("graph strategy: a place of the route is not finite");
  return Done{};
}

}  // namespace commap::firmware
