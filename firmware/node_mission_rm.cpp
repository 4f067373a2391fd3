// Region Mapping's state machines (seed 000, section III B, steps (1) to (5)): the leader plans a
// region (Algorithm 2 on the worker), directs each follower (acked, resent), drives to the
// centre, waits there for every follower at its safe destination, starts the survey and waits
// until every follower is back in touch; followers drive to their safe destination, wait for the
// leader's survey, walk their waypoints, and go to their backup when the leader is out of touch
// at the last one. The PM machinery does the rest (jobs, readings, relay, acks, discarding
// while the leader plans).
#include <algorithm>
#include <cmath>

#include "firmware/node_impl.hpp"

namespace commap::firmware {

namespace {
constexpr hal::Nanos kDirectiveResend = 1 * kSecond;
constexpr hal::Nanos kDirectiveGiveUp = 10 * kSecond;
constexpr hal::Nanos kRetryPlan = 2 * kSecond;
// A follower at its last waypoint waits this long to hear the leader before it takes its backup:
// state messages come every second, "connected" means heard within 2.5 s.
constexpr hal::Nanos kRegainWithin = 5 * kSecond;

bool same_place(Vec2 a, Vec2 b) { return distance(a, b) < 1e-6; }

bool in_mode(const Peer& p, Mode m) { return p.last_state >= 0 && p.state.mode == static_cast<std::uint8_t>(m); }
}  // namespace

// ---- leader ----

bool Node::Impl::post_region_plan(hal::Nanos t) {
  if (job.state.load(std::memory_order_acquire) != static_cast<int>(JobState::kIdle)) return false;
  job.kind = JobKind::kPlanRegion;
  job.id = ++plan_id;
  job.leader = {pose.x, pose.y};
  job.readings = log.size();
  job.censored = log.censored_size();
  job.ok = false;
  job.rm.follower_ids.clear();
  job.rm.followers.clear();
  // The followers in touch now (step (1)); mission_rm_leader decides when that is enough.
  for (const int f : rm.group) {
    const Peer& p = peers[static_cast<std::size_t>(f)];
    if (!connected(f, t) || p.last_state < 0) continue;
    (void)job.rm.follower_ids.push_back(f);
    (void)job.rm.followers.push_back({p.state.pose.x, p.state.pose.y});
  }
  // P_c: the centres other leaders broadcast (the last we heard of each).
  job.rm.other_centres.clear();
  for (const Member& m : config.team.members) {
    if (m.role != Role::kLeader || m.id == config.self) continue;
    const Peer& p = peers[static_cast<std::size_t>(m.id)];
    if (p.last_state >= 0 && p.state.teammate_path.count == 1) (void)job.rm.other_centres.push_back(p.state.teammate_path.points[0]);
  }
  ++counters.jobs;
  job.state.store(static_cast<int>(JobState::kPosted), std::memory_order_release);
  return true;
}

void Node::Impl::plan_region(planning::UtilityFn utility, void* utility_ctx, planning::StopFn stop, void* stop_ctx,
                             JobReport& r) {
  planning::RmPlanInput in;
  in.leader = job.leader;
  in.followers = job.rm.followers.span();
  in.other_centres = job.rm.other_centres.span();
  in.range_m = config.limits.range_m;
  in.d_min_m = d_min_m;
  in.regions = config.limits.rm_regions;
  in.waypoints = rm.waypoints;
  job.rm.plan = rm_planner->plan(in, rng, utility, utility_ctx, stop, stop_ctx);
  const planning::RmPlan& p = job.rm.plan;
  // Pairs scored: kRegionPoints per scored region and the region's grid (the cost model's unit).
  r.candidates_scored = p.regions_scored * static_cast<int>(planning::RmPlanner::kRegionPoints) + p.grid_points;
  job.ok = p.found() && compute_path(job.leader, p.centre, job.path);
  r.paths = 1;
}

void Node::Impl::rm_state(wire::StateMsg& s) const {
  // An RM leader has no single teammate: its state's teammate path carries its region's centre,
  // the one point other leaders keep their regions d_min away from.
  if (self->role != Role::kLeader) return;
  s.teammate_path.count = rm.have_centre ? 1 : 0;
  s.teammate_path.points[0] = rm.centre;
}

void Node::Impl::on_rm_ack(int from, const wire::AckMsg& a) {
  for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
    if (job.rm.follower_ids[i] != from || rm.directives[i].plan_id != a.plan_id || rm.acked[i]) continue;
    if (mode != Mode::kDirective) {
      ++counters.acks_late;  // the round left without it
      continue;
    }
    rm.acked[i] = true;
    ++counters.directives_acked;
  }
}

void Node::Impl::mission_rm_leader(hal::Nanos t) {
  const bool ready = job_ready(t);
  switch (mode) {
    case Mode::kConnect: {  // (1): connected to every follower (or to those left after a silence)
      stand_still();
      if (t - mode_since < 0) break;  // retry pause
      std::size_t in_touch = 0;
      for (const int f : rm.group)
        if (connected(f, t) && peers[static_cast<std::size_t>(f)].last_state >= 0) ++in_touch;
      const bool all = in_touch == rm.group.size();
      // A follower silent for long is planned without (the seed's "reorganizing the paths of the
      // remaining ones"); it rejoins at the next plan once heard.
      const bool enough = in_touch > 0 && t - mode_since > seconds(config.limits.leader_silence_s);
      if ((all || enough) && post_region_plan(t)) set_mode(Mode::kPlanning);
      break;
    }
    case Mode::kPlanning: {  // (2): Algorithm 2 on the worker
      if (!ready || job.kind != JobKind::kPlanRegion) break;
      const planning::RmPlan& p = job.rm.plan;
      if (!job.ok) {
        set_mode(Mode::kConnect);
        mode_since = t + kRetryPlan;
        break;
      }
      ++counters.plans;
      rm.centre = p.centre;
      rm.have_centre = true;
      target = p.centre;
      double longest_to_safe = p.leader_travel_m;
      double longest_path = 0.0;
      for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
        const planning::RmFollowerPlan& f = p.followers[i];
        longest_to_safe = std::max(longest_to_safe, f.to_safe_m);
        longest_path = std::max(longest_path, f.path_m);
      }
      // (3)'s deadline: the later of the leader at the centre and the followers at safe places.
      deadline = arrival_deadline(longest_to_safe, t);
      rm.survey_deadline = arrival_deadline(longest_path, deadline);  // moved on when the survey starts
      for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
        const planning::RmFollowerPlan& f = p.followers[i];
        wire::RmDirectiveMsg& d = rm.directives[i];
        d.plan_id = job.id;
        d.follower = static_cast<std::uint16_t>(job.rm.follower_ids[i]);
        d.centre = p.centre;
        d.safe = f.safe;
        d.backup = f.backup;
        d.deadline_ms = (deadline - mission_start) / hal::kNanosPerMilli;
        d.waypoints.count = 0;
        for (const Vec2 w : f.path) d.waypoints.points[d.waypoints.count++] = w;  // <= 12 of 16
        rm.acked[i] = false;
        ++counters.directives_sent;
        (void)send(d);  // a failed send is counted there and resent in kDirective
      }
      directive_sent = directive_first = t;
      set_mode(Mode::kDirective);
      break;
    }
    case Mode::kDirective: {
      bool all = true, any = false;
      for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
        all = all && rm.acked[i];
        any = any || rm.acked[i];
      }
      const bool give_up = t - directive_first > kDirectiveGiveUp;
      if (all || (give_up && any)) {
        // (3): to the centre, with the followers that acked (the others replan at the next round).
        rm.round.clear();
        for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i)
          if (rm.acked[i]) (void)rm.round.push_back(job.rm.follower_ids[i]);
          else ++counters.directives_given_up;
        follower.start(job.path);  // the leader's path came with the plan
        set_mode(Mode::kDriving);
      } else if (give_up) {
        counters.directives_given_up += job.rm.follower_ids.size();
        set_mode(Mode::kConnect);
      } else if (t - directive_sent >= kDirectiveResend) {
        for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i)
          if (!rm.acked[i] && send(rm.directives[i])) ++counters.directives_resent;
        directive_sent = t;
      }
      break;
    }
    case Mode::kDriving:  // (3): to the centre
      if (!follower.active()) {
        set_mode(Mode::kArrived);
      } else if (t > deadline + seconds(config.limits.leader_silence_s)) {
        // Blocked far past the deadline: the centre is where the leader stands now.
        ++counters.deadlines_missed;
        stand_still();
        set_mode(Mode::kArrived);
      }
      break;
    case Mode::kArrived: {  // (3) -> (4): at the centre, wait for every follower at its safe place
      stand_still();
      bool all = true;
      for (const int f : rm.round) all = all && connected(f, t) && in_mode(peers[static_cast<std::size_t>(f)], Mode::kSafe);
      const bool late = t > deadline + seconds(config.limits.leader_silence_s);
      if (all || late) {
        if (!all) ++counters.deadlines_missed;  // the late ones start when they get there
        double longest = 0.0;
        for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) longest = std::max(longest, job.rm.plan.followers[i].path_m);
        rm.survey_deadline = arrival_deadline(longest, t);
        set_mode(Mode::kSurvey);
      }
      break;
    }
    case Mode::kSurvey: {  // (4)-(5): standing still until every follower is back in touch
      stand_still();
      bool all = true;
      for (const int f : rm.round) all = all && connected(f, t) && in_mode(peers[static_cast<std::size_t>(f)], Mode::kArrived);
      if (all) {
        ++counters.replans_connected;
        set_mode(Mode::kConnect);
      } else if (t > rm.survey_deadline + seconds(config.limits.leader_silence_s)) {
        ++counters.deadlines_missed;
        set_mode(Mode::kConnect);
      }
      break;
    }
    default: break;
  }
}

// ---- follower ----

void Node::Impl::on_rm_directive(const wire::RmDirectiveMsg& d, hal::Nanos t) {
  wire::AckMsg a;
  a.plan_id = d.plan_id;
  a.leader = static_cast<std::uint16_t>(partner);
  (void)send(a);
  if (d.plan_id == rm.directive.plan_id && rm.directive.plan_id != 0) return;  // a resend: acked again
  rm.directive = d;
  rm.next_waypoint = 0;
  rm.leg = RmLeg::kNeedPath;
  target = d.safe;
  backup = d.backup;
  deadline = mission_start + d.deadline_ms * hal::kNanosPerMilli;
  driving_to_backup = false;
  stand_still();
  set_mode(Mode::kDriving);
  (void)t;
}

bool Node::Impl::rm_leg(bool ready) {
  switch (rm.leg) {
    case RmLeg::kNeedPath:
      if (distance(Vec2{pose.x, pose.y}, target) <= config.limits.arrive_radius_m) break;
      if (post_path(target)) rm.leg = RmLeg::kAsked;
      return false;
    case RmLeg::kAsked:
      if (ready && job.kind == JobKind::kPath && same_place(job.to, target)) {
        if (!job.ok) break;  // unreachable: this leg ends where the robot is
        follower.start(job.path);
        rm.leg = RmLeg::kDriving;
      } else if (job.state.load(std::memory_order_acquire) == static_cast<int>(JobState::kIdle) && !ready) {
        rm.leg = RmLeg::kNeedPath;  // the job went to something else: ask again
      }
      return false;
    case RmLeg::kDriving:
      if (follower.active()) return false;
      break;
    case RmLeg::kDone: break;
  }
  rm.leg = RmLeg::kDone;
  return true;
}

void Node::Impl::mission_rm_follower(hal::Nanos t) {
  const bool ready = job_ready(t);
  const Peer& leader = peers[static_cast<std::size_t>(partner)];
  // Regrouping: a lost ack or a lost directive can leave the leader standing where the follower
  // does not hear it (it waits for its followers to be in touch) while the follower waits for
  // it elsewhere. A follower that has not heard its leader for twice the silence timeout, while
  // it waits at its safe place (once the leader should be at the centre) or at its backup (for
  // as long again), drives to where it last heard the leader stand; it stops as soon as it hears
  // it (kBackup below). The backup comes first: from kArrived the 5 s rule sends it there.
  const hal::Nanos silence = seconds(config.limits.leader_silence_s);
  const bool waiting = (mode == Mode::kSafe && t > deadline + silence) ||
                       (mode == Mode::kBackup && rm.leg == RmLeg::kDone && t - mode_since > 2 * silence);
  if (waiting && leader.last_state >= 0 && last_leader >= 0 && t - last_leader > 2 * silence &&
      !same_place(target, {leader.state.pose.x, leader.state.pose.y})) {
    ++counters.leader_silences;
    target = {leader.state.pose.x, leader.state.pose.y};
    rm.leg = RmLeg::kNeedPath;
    stand_still();
    set_mode(Mode::kBackup);
  }
  switch (mode) {
    case Mode::kWaiting:  // (1): for the first directive
      stand_still();
      break;
    case Mode::kDriving:  // (3): to the safe destination
      if (rm_leg(ready)) {
        if (t > deadline) ++counters.deadlines_missed;
        stand_still();
        set_mode(Mode::kSafe);
      }
      break;
    case Mode::kSafe:  // (3): wait there until the leader stands at the centre and starts (4)
      stand_still();
      if (connected(partner, t) && in_mode(leader, Mode::kSurvey)) {
        rm.next_waypoint = 0;
        rm.leg = RmLeg::kNeedPath;
        if (rm.directive.waypoints.count == 0) {
          set_mode(Mode::kArrived);
        } else {
          target = rm.directive.waypoints.points[0];
          set_mode(Mode::kSurvey);
        }
      }
      break;
    case Mode::kSurvey:  // (4): the waypoints in order
      if (rm_leg(ready)) {
        ++rm.next_waypoint;
        rm.leg = RmLeg::kNeedPath;
        if (rm.next_waypoint >= rm.directive.waypoints.count) {
          stand_still();
          set_mode(Mode::kArrived);
        } else {
          target = rm.directive.waypoints.points[rm.next_waypoint];
        }
      }
      break;
    case Mode::kArrived:  // (5): in touch with the leader, or to the backup
      stand_still();
      if (!connected(partner, t) && t - mode_since > kRegainWithin) {
        ++counters.backups_taken;
        target = backup;
        rm.leg = RmLeg::kNeedPath;
        set_mode(Mode::kBackup);
      }
      break;
    case Mode::kBackup:  // (5): to the backup until the leader is heard again
      if (connected(partner, t)) {
        stand_still();
        set_mode(Mode::kArrived);
        break;
      }
      if (rm_leg(ready)) stand_still();  // there: wait for the leader (the backup's link is guaranteed)
      break;
    default: break;
  }
}

}  // namespace commap::firmware
