// PM's follower state machine (pm_follower.hpp).
#include "firmware/mission/pm_follower.hpp"

namespace commap::firmware {

bool leader_replanning(const Peer& leader) { return says(leader, wire::StateFacts::kReplanning); }

Mode PmFollower::mode() const {
  switch (state_) {
    case State::kWaiting: return Mode::kWaiting;
    case State::kDriving: return Mode::kDriving;
    case State::kArrived: return Mode::kArrived;
    case State::kBackup: return Mode::kBackup;
  }
  return Mode::kWaiting;
}

Standing PmFollower::standing() const {
  switch (state_) {
    case State::kDriving: return Standing::kOnTheWay;
    case State::kBackup: return Standing::kAtBackup;
    default: return Standing::kForTeammate;
  }
}

// The seed discards what a pair measures while its leader plans.
bool PmFollower::discarding() const { return says(partner(), wire::StateFacts::kPlanning); }

// At its target it waits there for its leader's replanning (read by the leader: both there).
void PmFollower::fill_state(wire::StateMsg& s) const {
  if (state_ == State::kArrived) s.facts = wire::StateFacts::kArrived | wire::StateFacts::kWaitsHere;
}

bool PmFollower::leader_silent(hal::Nanos t) const {
  const hal::Nanos heard = partner().last_heard;  // any datagram of the leader
  const hal::Nanos silence = seconds(limits().leader_silence_s);
  return heard >= 0 ? t - heard > silence : t - start_ > silence;
}

void PmFollower::begin_backup(hal::Nanos t) {
  leg_.begin(t, *s_.counters, *s_.drive);
  change(state_, State::kBackup);
}

namespace {
// After a new directive its ack goes out again every second for this long: the follower drives
// off at once, so the leader's resends soon stop reaching it, and an ack lost near the cutoff
// left the leader standing while the follower drove (3 of 9 give-ups measured; README.md).
constexpr hal::Nanos kAckRepeatFor = 10 * kSecond;
constexpr hal::Nanos kAckRepeatEvery = 1 * kSecond;
}  // namespace

void PmFollower::send_ack(std::uint32_t plan_id) {
  wire::AckMsg a;
  a.plan_id = plan_id;
  a.leader = static_cast<std::uint16_t>(s_.partner);
  (void)s_.team->send(a);
}

void PmFollower::on_directive(const wire::DirectiveMsg& d, hal::Nanos t) {
  send_ack(d.plan_id);
  const hal::Nanos d_deadline = mission_time(d.deadline_ms);
  if (d.plan_id == directive_.plan_id && directive_.plan_id != 0) {  // a resend: acked again
    // A later copy moved the deadline on (its first copies were lost): the leader's is that one.
    if (d_deadline > deadline_ && !ended_ && (state_ == State::kDriving || state_ == State::kArrived)) deadline_ = d_deadline;
    return;
  }
  if (d_deadline <= t) ++s_.counters->directives_stale;
  directive_ = d;
  ack_until_ = t + kAckRepeatFor;
  next_ack_ = t + kAckRepeatEvery;
  target_ = d.target;
  backup_ = d.backup;
  deadline_ = d_deadline;
  leg_.hold();
  stand_still();
  change(state_, State::kDriving);
}

void PmFollower::run(hal::Nanos t) {
  if (directive_.plan_id != 0 && t < ack_until_ && t >= next_ack_) {
    send_ack(directive_.plan_id);
    ++s_.counters->acks_repeated;
    next_ack_ = t + kAckRepeatEvery;
  }
  const bool ready = s_.jobs->take_ready(t);
  const bool silent = leader_silent(t);
  switch (state_) {
    case State::kWaiting:
      stand_still();
      break;
    case State::kDriving:  // (4), to the target of the current directive
      if (ready && s_.jobs->is_path_to(target_)) {
        if (s_.jobs->job().ok) s_.drive->start(s_.jobs->job().path);
        else change(state_, State::kArrived);  // unreachable: wait there for the next directive
        break;
      }
      if (s_.jobs->idle() && !s_.drive->active() && !ready) {
        // The path is not asked for yet (just directed), or it was driven to the end.
        if (distance(here(), target_) <= limits().arrive_radius_m || s_.drive->path().waypoints.size() > 0) {
          change(state_, State::kArrived);
        } else {
          (void)s_.jobs->post_path(here(), target_);
        }
      }
      if (t > deadline_) {
        ++s_.counters->deadlines_missed;
        begin_backup(t);
      } else if (silent) {
        ++s_.counters->leader_silences;
        begin_backup(t);
      }
      break;
    case State::kArrived: {
      stand_still();
      // (5): both there and in touch before the deadline, the leader replans; one heard doing so
      // is not late, whatever the clock says (its planning can outlast a deadline met early).
      // Heard within the silence limit, not only within 2.5 s: near the cutoff states get lost.
      const Peer& l = partner();
      const bool replanning = l.last_state >= 0 && t - l.last_state <= seconds(limits().leader_silence_s) &&
                              leader_replanning(l);
      if ((t > deadline_ && !replanning) || silent) {
        if (silent) ++s_.counters->leader_silences;
        else ++s_.counters->deadlines_missed;
        begin_backup(t);
      }
      break;
    }
    case State::kBackup: {  // (6): a new directive (on_directive) ends it
      // In touch with a leader that is replanning: stand where the link is, so its directive
      // (resent until acked) and the ack get through; on to the backup if it goes quiet again.
      if (s_.team->connected(s_.partner, t) && leader_replanning(partner())) {
        if (s_.drive->active() || leg_.asked()) ++s_.counters->backup_holds;
        stand_still();
        leg_.hold();
        break;
      }
      BackupLeg::take(ready, backup_, *s_.jobs, *s_.drive);
      if (!leg_.asked() && directive_.plan_id != 0) (void)leg_.ask(here(), backup_, *s_.jobs, t);
      break;
    }
  }
}

}  // namespace commap::firmware
