// The mission state machines: PM's leader and follower, steps (1) to (6) of the seed (000,
// section III A), and RAND. They run at 10 Hz, post planning work to the worker and take its
// results when they have reached the loop.
#include <algorithm>
#include <cmath>

#include "firmware/node_impl.hpp"

namespace commap::firmware {

namespace {
constexpr hal::Nanos kDirectiveResend = 1 * kSecond;
// An unacked directive is resent every second until acked or superseded: given up (the leader
// replans) once the follower has been silent for kDirectiveGiveUp, or after kDirectiveGiveUpHeard
// while it is still heard (a link that works one way only, the ack lost each time).
constexpr hal::Nanos kDirectiveGiveUp = 10 * kSecond;
constexpr hal::Nanos kDirectiveGiveUpHeard = 30 * kSecond;
constexpr hal::Nanos kRetryPlan = 2 * kSecond;
// Turning on the spot and the speed ramp at the start of a path, which the travel estimate at
// cruise speed leaves out.
constexpr double kStartSlack_s = 5.0;
// A PM leader standing this long without hearing its follower (at its backup, or waiting to
// reconnect) drives to find it (firmware/README.md, "When the pair loses touch"). The seed's
// backups are "guaranteed" links by distance and line of sight; through walls that lose more
// than the model's, both can stand at theirs out of touch for good.
constexpr hal::Nanos kSearchAfter = 20 * kSecond;

// A leader's state that says it is choosing the pair's next targets: its follower, arrived and
// in touch, waits for the directive rather than for the old deadline.
bool replanning(std::uint8_t mode) {
  const auto m = static_cast<Mode>(mode);
  return m == Mode::kConnect || m == Mode::kPlanning || m == Mode::kDirective;
}
}  // namespace

void Node::Impl::set_mode(Mode m) {
  if (m == mode) return;
  mode = m;
  mode_since = now();
}

void Node::Impl::stand_still() { follower.clear(); }

void Node::Impl::account_time(hal::Nanos t) {
  const double dt = last_split >= 0 ? static_cast<double>(t - last_split) / 1e9 : 0.0;
  last_split = t;
  if (dt <= 0.0) return;
  TimeSplit& ts = time_split;
  if (safety_stop) { ts.safety_s += dt; return; }
  if (!have_pose || !pose_fresh) { ts.no_pose_s += dt; return; }
  if (follower.active()) { ts.driving_s += dt; return; }
  const bool job_busy = job.state.load(std::memory_order_acquire) != static_cast<int>(JobState::kIdle);
  switch (mode) {
    case Mode::kPlanning: ts.planning_s += dt; return;
    case Mode::kBackup: (job_busy ? ts.planning_s : ts.at_backup_s) += dt; return;
    case Mode::kDriving:  // not following yet: its path is being computed, or was just driven
    case Mode::kSurvey:   // an RM follower between waypoints; the leader waits at the centre
      (job_busy ? ts.planning_s : ts.waiting_partner_s) += dt;
      return;
    default: ts.waiting_partner_s += dt; return;  // connect, directive, waiting, arrived, safe
  }
}

hal::Nanos Node::Impl::arrival_deadline(double travel_m, hal::Nanos t) const {
  // Step (3): the longer estimated arrival time, plus the tolerance (4 % in the seed).
  const double s = travel_m / config.limits.cruise_m_s * (1.0 + config.limits.deadline_tolerance) + kStartSlack_s;
  return t + seconds(std::min(s, 3600.0));
}

// PM step (6), for the leader and the follower alike: counted, stop, then (mission_leader /
// mission_follower's kBackup) the path to the backup; the leader's search state starts over.
void Node::Impl::begin_backup(hal::Nanos t) {
  ++counters.backups_taken;
  set_mode(Mode::kBackup);
  driving_to_backup = false;
  searches = 0;
  still_since = t;
  stand_still();
}

bool Node::Impl::post_path(Vec2 to) {
  if (job.state.load(std::memory_order_acquire) != static_cast<int>(JobState::kIdle)) return false;
  job.kind = JobKind::kPath;
  job.id = ++plan_id;
  job.from = {pose.x, pose.y};
  job.to = to;
  job.ok = false;
  ++counters.jobs;
  job.state.store(static_cast<int>(JobState::kPosted), std::memory_order_release);
  return true;
}

bool Node::Impl::post_plan(hal::Nanos t) {
  if (job.state.load(std::memory_order_acquire) != static_cast<int>(JobState::kIdle)) return false;
  const Peer& f = peers[static_cast<std::size_t>(partner)];
  job.kind = JobKind::kPlanPair;
  job.id = ++plan_id;
  job.leader = {pose.x, pose.y};
  job.follower = {f.state.pose.x, f.state.pose.y};
  job.readings = log.size();
  job.censored = log.censored_size();
  job.ok = false;
  // Algorithm 1, line 1: the joint waypoints of the other pairs, from their leaders' broadcast
  // paths (their own and their follower's), walked at constant speed.
  job.joint.clear();
  for (const Member& m : config.team.members) {
    if (m.role != Role::kLeader || m.id == config.self) continue;
    const Peer& p = peers[static_cast<std::size_t>(m.id)];
    if (p.last_state < 0) continue;
    std::array<planning::JointWaypoint, capacity::kJointPerPair> buf{};
    const std::size_t n = planning::extrapolate_joint(
        std::span<const Vec2>(p.state.own.points.data(), p.state.own.count),
        std::span<const Vec2>(p.state.teammate_path.points.data(), p.state.teammate_path.count), 5.0, buf);
    for (std::size_t i = 0; i < n; ++i) (void)job.joint.push_back(buf[i]);
  }
  (void)t;
  ++counters.jobs;
  job.state.store(static_cast<int>(JobState::kPosted), std::memory_order_release);
  return true;
}

bool Node::Impl::job_ready(hal::Nanos t) {
  if (job.state.load(std::memory_order_acquire) != static_cast<int>(JobState::kReady)) return false;
  if (t < job.ready_at.load(std::memory_order_relaxed)) return false;
  job.state.store(static_cast<int>(JobState::kIdle), std::memory_order_release);
  return true;
}

void Node::Impl::on_directive(const wire::DirectiveMsg& d, hal::Nanos t) {
  wire::AckMsg a;
  a.plan_id = d.plan_id;
  a.leader = static_cast<std::uint16_t>(partner);
  (void)send(a);
  const hal::Nanos d_deadline = mission_start + d.deadline_ms * hal::kNanosPerMilli;
  if (d.plan_id == directive.plan_id && directive.plan_id != 0) {  // a resend: acked again
    // A later copy moved the deadline on (its first copies were lost): the leader's is that one.
    if (d_deadline > deadline && (mode == Mode::kDriving || mode == Mode::kArrived)) deadline = d_deadline;
    return;
  }
  if (d_deadline <= t) ++counters.directives_stale;
  directive = d;
  target = d.target;
  backup = d.backup;
  deadline = d_deadline;
  driving_to_backup = false;
  stand_still();
  set_mode(Mode::kDriving);
}

void Node::Impl::on_ack(const wire::AckMsg& a) {
  if (a.plan_id != directive.plan_id || directive_acked) return;  // older, or a resend's second ack
  if (mode != Mode::kDirective) {
    ++counters.acks_late;  // the directive was given up before its ack came
    return;
  }
  directive_acked = true;
  ++counters.directives_acked;
}

void Node::Impl::task_mission() {
  if (halted) return;
  const hal::Nanos t = now();
  if (mode != Mode::kFinished && t >= mission_end) {
    set_mode(Mode::kFinished);
    stand_still();
  }
  if (mode == Mode::kFinished) return;
  account_time(t);
  if (config.strategy == Strategy::kRm) {
    if (self->role == Role::kLeader) mission_rm_leader(t);
    else mission_rm_follower(t);
    return;
  }
  switch (self->role) {
    case Role::kLeader: mission_leader(t); break;
    case Role::kFollower: mission_follower(t); break;
    case Role::kSolo:
      if (config.strategy == Strategy::kGraph) mission_graph(t);
      else mission_solo(t);
      break;
  }
}

// Takes a finished path job for the current destination and starts driving it.
namespace {
bool same_place(Vec2 a, Vec2 b) { return distance(a, b) < 1e-6; }
}  // namespace

void Node::Impl::mission_leader(hal::Nanos t) {
  const bool ready = job_ready(t);
  switch (mode) {
    case Mode::kConnect:  // (1): connected to the follower (both ways), whose position we know
      stand_still();
      if (two_way(partner, t) && peers[static_cast<std::size_t>(partner)].last_state >= 0) {
        if (t - mode_since >= 0 && post_plan(t)) set_mode(Mode::kPlanning);
      } else if (const Peer& f = peers[static_cast<std::size_t>(partner)];
                 directive.plan_id != 0 && (t - std::max(mode_since, f.last_heard) > seconds(config.limits.leader_silence_s) ||
                                            t - std::max(mode_since, f.last_heard_us) > seconds(2.0 * config.limits.leader_silence_s))) {
        // Out of touch (or heard one way only, for twice as long: a link near the cutoff passes
        // a poll and its reply now and then) since a directive went unacked, or since the pair
        // arrived: to the pair's meeting places (6).
        begin_backup(t);
      }
      break;
    case Mode::kPlanning:  // (2): Algorithm 1 runs on the worker
      if (!ready || job.kind != JobKind::kPlanPair) break;
      if (!job.ok || !job.plan.found) {
        set_mode(Mode::kConnect);
        mode_since = t + kRetryPlan;
        break;
      }
      ++counters.plans;
      target = job.plan.leader_target;
      backup = job.plan.leader_backup;
      // (3): the deadline both must meet.
      deadline = arrival_deadline(std::max(job.plan.leader_travel_m, job.plan.follower_travel_m), t);
      directive.plan_id = job.id;
      directive.follower = static_cast<std::uint16_t>(partner);
      directive.target = job.plan.follower_target;
      directive.backup = job.plan.follower_backup;
      directive.deadline_ms = (deadline - mission_start) / hal::kNanosPerMilli;
      directive_span = deadline - t;
      directive_acked = false;
      ++counters.directives_sent;
      (void)send(directive);  // a failed send is counted there and resent below
      directive_sent = directive_first = t;
      set_mode(Mode::kDirective);
      break;
    case Mode::kDirective:
      if (directive_acked) {
        follower.start(job.path);  // the leader's path came with the plan
        driving_to_backup = false;
        set_mode(Mode::kDriving);
      } else if (t - directive_first > kDirectiveGiveUp &&
                 (t - peers[static_cast<std::size_t>(partner)].last_heard > kDirectiveGiveUp ||
                  t - directive_first > kDirectiveGiveUpHeard)) {
        ++counters.directives_given_up;
        set_mode(Mode::kConnect);
      } else if (t - directive_sent >= kDirectiveResend) {
        // Neither has set off (the leader stands until the ack): each copy carries the whole
        // travel time from now, so one that gets through late is not already past its deadline.
        deadline = t + directive_span;
        directive.deadline_ms = (deadline - mission_start) / hal::kNanosPerMilli;
        if (send(directive)) ++counters.directives_resent;
        directive_sent = t;
      }
      break;
    case Mode::kDriving:  // (4)
      if (t > deadline) {
        ++counters.deadlines_missed;
        begin_backup(t);
      } else if (!follower.active()) {
        set_mode(Mode::kArrived);
      }
      break;
    case Mode::kArrived: {  // (5): both there and connected before the deadline: replan
      const Peer& f = peers[static_cast<std::size_t>(partner)];
      if (connected(partner, t) && f.last_state >= 0 && f.state.mode == static_cast<std::uint8_t>(Mode::kArrived)) {
        ++counters.replans_connected;
        set_mode(Mode::kConnect);
      } else if (t > deadline) {
        ++counters.deadlines_missed;
        begin_backup(t);
      } else if (t - std::max(mode_since, f.last_heard) > seconds(config.limits.leader_silence_s)) {
        // At the target and the follower silent as long as a follower waits for a silent leader
        // before it leaves for its backup: it has left (or will), so go too, not at the deadline.
        ++counters.follower_silences;
        begin_backup(t);
      }
      break;
    }
    case Mode::kBackup: {  // (6): to the backup until reconnected
      const Peer& f = peers[static_cast<std::size_t>(partner)];
      if (two_way(partner, t) && f.last_state >= 0) {
        stand_still();
        set_mode(Mode::kConnect);
        break;
      }
      if (ready && job.kind == JobKind::kPath && same_place(job.to, seek_to) && job.ok) follower.start(job.path);
      const bool idle = job.state.load(std::memory_order_acquire) == static_cast<int>(JobState::kIdle);
      if (!driving_to_backup) {
        if (post_path(backup)) {
          driving_to_backup = true;
          seek_to = backup;
          still_since = t;
        }
        break;
      }
      if (follower.active() || !idle) {
        still_since = t;
        break;
      }
      // Standing where it went, still out of touch: find the follower, which waits at the
      // backup this leader gave it, else (it never got there) where it was last heard.
      if (t - still_since >= kSearchAfter && t - f.last_heard_us >= kSearchAfter) {
        const bool to_its_backup = (searches % 2 == 0);
        const Vec2 last{f.state.pose.x, f.state.pose.y};
        const Vec2 to = to_its_backup || f.last_state < 0 ? directive.backup : last;
        if (post_path(to)) {
          seek_to = to;
          still_since = t;
          ++searches;
          ++counters.partner_searches;
        }
      }
      break;
    }
    default: break;
  }
}

void Node::Impl::mission_follower(hal::Nanos t) {
  const bool ready = job_ready(t);
  const bool leader_silent = last_leader >= 0 ? t - last_leader > seconds(config.limits.leader_silence_s)
                                              : t - mission_start > seconds(config.limits.leader_silence_s);
  switch (mode) {
    case Mode::kWaiting:
      stand_still();
      break;
    case Mode::kDriving:  // (4), to the target of the current directive
      if (ready && job.kind == JobKind::kPath && same_place(job.to, target)) {
        if (job.ok) follower.start(job.path);
        else set_mode(Mode::kArrived);  // unreachable: wait there for the next directive
        break;
      }
      if (job.state.load() == static_cast<int>(JobState::kIdle) && !follower.active() && !ready) {
        // The path is not asked for yet (just directed), or it was driven to the end.
        if (distance(Vec2{pose.x, pose.y}, target) <= config.limits.arrive_radius_m || follower.path().waypoints.size() > 0) {
          set_mode(Mode::kArrived);
        } else {
          (void)post_path(target);
        }
      }
      if (t > deadline) {
        ++counters.deadlines_missed;
        begin_backup(t);
      } else if (leader_silent) {
        ++counters.leader_silences;
        begin_backup(t);
      }
      break;
    case Mode::kArrived: {
      stand_still();
      // (5): both there and in touch before the deadline, the leader replans; one heard doing so
      // is not late, whatever the clock says (its planning can outlast a deadline met early).
      // Heard within the silence limit, not only within 2.5 s: near the cutoff states get lost.
      const Peer& l = peers[static_cast<std::size_t>(partner)];
      const bool leader_replanning = l.last_state >= 0 && t - l.last_state <= seconds(config.limits.leader_silence_s) &&
                                     replanning(l.state.mode);
      if ((t > deadline && !leader_replanning) || leader_silent) {
        if (leader_silent) ++counters.leader_silences;
        else ++counters.deadlines_missed;
        begin_backup(t);
      }
      break;
    }
    case Mode::kBackup: {  // (6): a new directive (on_directive) ends it
      // In touch with a leader that is replanning: stand where the link is, so its directive
      // (resent until acked) and the ack get through; on to the backup if it goes quiet again.
      const Peer& l = peers[static_cast<std::size_t>(partner)];
      if (connected(partner, t) && l.last_state >= 0 && replanning(l.state.mode)) {
        if (follower.active() || driving_to_backup) ++counters.backup_holds;
        stand_still();
        driving_to_backup = false;
        break;
      }
      if (ready && job.kind == JobKind::kPath && same_place(job.to, backup) && job.ok) follower.start(job.path);
      if (!driving_to_backup && directive.plan_id != 0 && post_path(backup)) driving_to_backup = true;
      break;
    }
    default: break;
  }
}

void Node::Impl::mission_solo(hal::Nanos t) {
  const bool ready = job_ready(t);
  if (mode != Mode::kDriving) set_mode(Mode::kDriving);
  if (ready && job.kind == JobKind::kPath && same_place(job.to, target)) {
    if (job.ok) follower.start(job.path);
    return;
  }
  const bool idle = job.state.load(std::memory_order_acquire) == static_cast<int>(JobState::kIdle);
  if (idle && !follower.active()) {
    // RAND: the next independent random destination.
    Vec2 next;
    if (planning::random_destination(*world.free_space, {pose.x, pose.y}, rng, next)) {
      target = next;
      if (post_path(target)) ++counters.plans;
    }
  }
}

}  // namespace commap::firmware
