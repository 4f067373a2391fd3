// PM's leader state machine (pm_leader.hpp).
#include "firmware/mission/pm_leader.hpp"

#include <algorithm>
#include <array>

namespace commap::firmware {

namespace {
// An unacked directive is resent every second until acked or superseded: given up (the leader
// replans) once the follower has been silent for kDirectiveGiveUp, or after kDirectiveGiveUpHeard
// while it is still heard (a link that works one way only, the ack lost each time).
constexpr hal::Nanos kDirectiveResend = 1 * kSecond;
constexpr hal::Nanos kDirectiveGiveUp = 10 * kSecond;
constexpr hal::Nanos kDirectiveGiveUpHeard = 30 * kSecond;
constexpr hal::Nanos kRetryPlan = 2 * kSecond;
// A leader standing this long without hearing its follower (at its backup, or waiting to
// reconnect) drives to find it (firmware/README.md, "When the pair loses touch"). The seed's
// backups are "guaranteed" links by distance and line of sight; through walls that lose more
// than the model's, both can stand at theirs out of touch for good.
constexpr hal::Nanos kSearchAfter = 20 * kSecond;
}  // namespace

Mode PmLeader::mode() const {
  switch (state_) {
    case State::kConnect: return Mode::kConnect;
    case State::kPlanning: return Mode::kPlanning;
    case State::kDirective: return Mode::kDirective;
    case State::kDriving: return Mode::kDriving;
    case State::kArrived: return Mode::kArrived;
    case State::kBackup: return Mode::kBackup;
  }
  return Mode::kConnect;
}

Standing PmLeader::standing() const {
  switch (state_) {
    case State::kPlanning: return Standing::kPlanning;
    case State::kBackup: return Standing::kAtBackup;
    case State::kDriving: return Standing::kOnTheWay;  // its path came with the plan: at the end
    default: return Standing::kForTeammate;
  }
}

// Waiting for its follower (1) and choosing its target (2, 3), it has a directive coming for it
// (read by the follower, which waits for it); planning, the pair's readings are discarded (read
// by the follower); at its target, it waits there for the follower.
void PmLeader::fill_state(wire::StateMsg& s) const {
  using F = wire::StateFacts;
  switch (state_) {
    case State::kConnect: s.facts = F::kReplanning | F::kWaitsHere; break;
    case State::kPlanning: s.facts = F::kReplanning | F::kPlanning; break;
    case State::kDirective: s.facts = F::kReplanning; break;
    case State::kArrived: s.facts = F::kArrived | F::kWaitsHere; break;
    case State::kDriving:
    case State::kBackup: break;
  }
}

bool PmLeader::post_plan() {
  Job* job = s_.jobs->open(JobKind::kPlanPair);
  if (job == nullptr) return false;
  const Peer& f = partner();
  job->leader = here();
  job->follower = {f.state.pose.x, f.state.pose.y};
  job->readings = s_.log->size();
  job->censored = s_.log->censored_size();
  // Algorithm 1, line 1: the joint waypoints of the other pairs, from their leaders' broadcast
  // paths (their own and their follower's), walked at constant speed.
  job->joint.clear();
  for (const Member& m : config().team.members) {
    if (m.role != Role::kLeader || m.id == config().self) continue;
    const Peer& p = s_.team->peer(m.id);
    if (p.last_state < 0) continue;
    std::array<planning::JointWaypoint, capacity::kJointPerPair> buf{};
    const std::size_t n = planning::extrapolate_joint(
        std::span<const Vec2>(p.state.own.points.data(), p.state.own.count),
        std::span<const Vec2>(p.state.teammate_path.points.data(), p.state.teammate_path.count), 5.0, buf);
    for (std::size_t i = 0; i < n; ++i) (void)job->joint.push_back(buf[i]);
  }
  s_.jobs->post();
  return true;
}

// (2) done: the targets, (3) the deadline both must meet, the directive out.
void PmLeader::take_plan(hal::Nanos t) {
  const Job& job = s_.jobs->job();
  ++s_.counters->plans;
  backup_ = job.plan.leader_backup;
  deadline_ = arrival_deadline(limits(), std::max(job.plan.leader_travel_m, job.plan.follower_travel_m), t);
  directive_.plan_id = job.id;
  directive_.follower = static_cast<std::uint16_t>(s_.partner);
  directive_.target = job.plan.follower_target;
  directive_.backup = job.plan.follower_backup;
  directive_.deadline_ms = mission_ms(deadline_);
  directive_span_ = deadline_ - t;
  directive_acked_ = false;
  ++s_.counters->directives_sent;
  (void)s_.team->send(directive_);  // a failed send is counted there and resent in kDirective
  directive_sent_ = directive_first_ = t;
  change(state_, State::kDirective);
}

void PmLeader::begin_backup(hal::Nanos t) {
  leg_.begin(t, *s_.counters, *s_.drive);
  change(state_, State::kBackup);
  searches_ = 0;
}

void PmLeader::on_ack(int from, const wire::AckMsg& a) {
  if (from != s_.partner) return;
  if (a.plan_id != directive_.plan_id || directive_acked_) return;  // older, or a resend's second ack
  if (ended_ || state_ != State::kDirective) {
    ++s_.counters->acks_late;  // the directive was given up (or the mission ended) before its ack came
    return;
  }
  directive_acked_ = true;
  ++s_.counters->directives_acked;
}

void PmLeader::run(hal::Nanos t) {
  const bool ready = s_.jobs->take_ready(t);
  const Peer& f = partner();
  switch (state_) {
    case State::kConnect:  // (1): connected to the follower (both ways), whose position we know
      stand_still();
      // Both ways now: it answered us within 2.5 s. Its last periodic reply (up to 2 polls ago)
      // is not enough: a directive planned on it went unheard in 6 of 9 give-ups measured
      // (firmware/README.md, "Directives and acks"). Heard, it is probed until it answers.
      if (s_.team->hears_us_now(s_.partner, t) && f.last_state >= 0) {
        if (t - since_ >= 0 && post_plan()) change(state_, State::kPlanning);
      } else if (s_.team->connected(s_.partner, t)) {
        s_.team->probe(s_.partner, t);
      }
      if (state_ == State::kConnect && directive_.plan_id != 0 &&
          (t - std::max(since_, f.last_heard) > seconds(limits().leader_silence_s) ||
           t - std::max(since_, f.last_heard_us) > seconds(2.0 * limits().leader_silence_s))) {
        // Out of touch (or heard one way only, for twice as long: a link near the cutoff passes
        // a poll and its reply now and then) since a directive went unacked, or since the pair
        // arrived: to the pair's meeting places (6).
        begin_backup(t);
      }
      break;
    case State::kPlanning: {  // (2): Algorithm 1 runs on the worker
      const Job& job = s_.jobs->job();
      if (!ready || job.kind != JobKind::kPlanPair) break;
      if (!job.ok || !job.plan.found) {
        change(state_, State::kConnect);
        since_ = t + kRetryPlan;
        break;
      }
      take_plan(t);
      break;
    }
    case State::kDirective:
      if (directive_acked_) {
        s_.drive->start(s_.jobs->job().path);  // the leader's path came with the plan
        change(state_, State::kDriving);
      } else if (t - directive_first_ > kDirectiveGiveUp &&
                 (t - f.last_heard > kDirectiveGiveUp || t - directive_first_ > kDirectiveGiveUpHeard)) {
        ++s_.counters->directives_given_up;
        change(state_, State::kConnect);
      } else if (t - directive_sent_ >= kDirectiveResend) {
        // Neither has set off (the leader stands until the ack): each copy carries the whole
        // travel time from now, so one that gets through late is not already past its deadline.
        deadline_ = t + directive_span_;
        directive_.deadline_ms = mission_ms(deadline_);
        if (s_.team->send(directive_)) ++s_.counters->directives_resent;
        directive_sent_ = t;
      }
      break;
    case State::kDriving:  // (4)
      if (t > deadline_) {
        ++s_.counters->deadlines_missed;
        begin_backup(t);
      } else if (!s_.drive->active()) {
        change(state_, State::kArrived);
      }
      break;
    case State::kArrived:  // (5): both there and connected before the deadline: replan
      if (s_.team->connected(s_.partner, t) && says(f, wire::StateFacts::kArrived)) {
        ++s_.counters->replans_connected;
        change(state_, State::kConnect);
      } else if (t > deadline_) {
        ++s_.counters->deadlines_missed;
        begin_backup(t);
      } else if (t - std::max(since_, f.last_heard) > seconds(limits().leader_silence_s)) {
        // At the target and the follower silent as long as a follower waits for a silent leader
        // before it leaves for its backup: it has left (or will), so go too, not at the deadline.
        ++s_.counters->follower_silences;
        begin_backup(t);
      }
      break;
    case State::kBackup: run_backup(ready, t); break;
  }
}

// (6): to the backup until reconnected; standing there out of touch, find the follower.
void PmLeader::run_backup(bool ready, hal::Nanos t) {
  const Peer& f = partner();
  if (s_.team->two_way(s_.partner, t) && f.last_state >= 0) {
    stand_still();
    change(state_, State::kConnect);
    return;
  }
  BackupLeg::take(ready, leg_.to(), *s_.jobs, *s_.drive);
  const bool idle = s_.jobs->idle();
  if (!leg_.asked()) {
    (void)leg_.ask(here(), backup_, *s_.jobs, t);
    return;
  }
  if (s_.drive->active() || !idle) {
    leg_.moving(t);
    return;
  }
  // Standing where it went, still out of touch: find the follower, which waits at the backup
  // this leader gave it, else (it never got there) where it was last heard.
  if (t - leg_.still_since() >= kSearchAfter && t - f.last_heard_us >= kSearchAfter) {
    const bool to_its_backup = (searches_ % 2 == 0);
    const Vec2 last{f.state.pose.x, f.state.pose.y};
    const Vec2 to = to_its_backup || f.last_state < 0 ? directive_.backup : last;
    if (leg_.ask(here(), to, *s_.jobs, t)) {
      ++searches_;
      ++s_.counters->partner_searches;
    }
  }
}

}  // namespace commap::firmware
