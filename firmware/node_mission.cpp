// The mission task: the mission class chosen at creation for the robot's strategy and role
// (firmware/mission/), run every mission period until the mission time is over or the robot is
// halted, and the time split of what the robot did at each period.
#include <algorithm>

#include "firmware/node_impl.hpp"

namespace commap::firmware {

void Node::Impl::choose_mission() {
  const MissionServices s{&config, self, partner, board.clock, &pose, &follower, &jobs, this, &log, &counters, &rng,
                          world.free_space};
  const std::size_t n = config.team.members.size();
  if (config.strategy == Strategy::kRm) {
    if (self->role == Role::kLeader) {
      FixedVector<int, kMaxRmFollowers> group;
      for (const Member& m : config.team.members)
        if (m.role == Role::kFollower && m.partner == config.self) (void)group.push_back(m.id);
      const int waypoints = config.limits.rm_waypoints > 0 ? config.limits.rm_waypoints : seed_rm_waypoints(n, group.size());
      mission = &mission_slot.emplace<RmLeader>(s, group.span(), waypoints);
    } else {
      mission = &mission_slot.emplace<RmFollower>(s);
    }
    return;
  }
  switch (self->role) {
    case Role::kLeader: mission = &mission_slot.emplace<PmLeader>(s); break;
    case Role::kFollower: mission = &mission_slot.emplace<PmFollower>(s); break;
    case Role::kSolo:
      if (config.strategy == Strategy::kGraph) mission = &mission_slot.emplace<GraphMission>(s);
      else mission = &mission_slot.emplace<RandWalk>(s);
      break;
  }
}

Mode Node::Impl::mode() const {
  if (halted) return Mode::kStopped;
  if (finished) return Mode::kFinished;
  return mission->mode();
}

void Node::Impl::end_mission() {
  if (!mission->ended()) mission->exit();
}

void Node::Impl::account_time(hal::Nanos t) {
  const double dt = last_split >= 0 ? static_cast<double>(t - last_split) / 1e9 : 0.0;
  last_split = t;
  if (dt <= 0.0) return;
  TimeSplit& ts = time_split;
  if (safety_stop) { ts.safety_s += dt; return; }
  if (!have_pose || !pose_fresh) { ts.no_pose_s += dt; return; }
  if (follower.active()) { ts.driving_s += dt; return; }
  const bool job_busy = !jobs.idle();
  switch (mission->standing()) {
    case Standing::kPlanning: ts.planning_s += dt; return;
    case Standing::kAtBackup: (job_busy ? ts.planning_s : ts.at_backup_s) += dt; return;
    case Standing::kOnTheWay: (job_busy ? ts.planning_s : ts.waiting_partner_s) += dt; return;
    case Standing::kForTeammate: ts.waiting_partner_s += dt; return;
  }
}

void Node::Impl::task_mission() {
  if (halted) return;
  const hal::Nanos t = now();
  if (!finished && t >= mission_end) {
    finished = true;
    end_mission();
    follower.clear();
  }
  if (finished) return;
  account_time(t);
  mission->run(t);
}

}  // namespace commap::firmware
