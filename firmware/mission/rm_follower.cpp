// Region Mapping's follower state machine (rm_follower.hpp).
#include "firmware/mission/rm_follower.hpp"

namespace commap::firmware {

namespace {
// A follower at its last waypoint waits this long to hear the leader before it takes its backup:
// state messages come every second, "connected" means heard within 2.5 s.
constexpr hal::Nanos kRegainWithin = 5 * kSecond;

bool same_place(Vec2 a, Vec2 b) { return distance(a, b) < 1e-6; }
}  // namespace

Mode RmFollower::mode() const {
  switch (state_) {
    case State::kWaiting: return Mode::kWaiting;
    case State::kToSafe: return Mode::kDriving;
    case State::kSafe: return Mode::kSafe;
    case State::kSurvey: return Mode::kSurvey;
    case State::kDone: return Mode::kArrived;
    case State::kBackup: return Mode::kBackup;
  }
  return Mode::kWaiting;
}

Standing RmFollower::standing() const {
  switch (state_) {
    case State::kToSafe:
    case State::kSurvey: return Standing::kOnTheWay;
    case State::kBackup: return Standing::kAtBackup;
    default: return Standing::kForTeammate;
  }
}

// The seed discards what a group measures while its leader plans.
bool RmFollower::discarding() const { return says(partner(), wire::StateFacts::kPlanning); }

// At its safe place it waits for the leader at the centre (read by the leader: the survey can
// start); at its last waypoint, for the leader's next round (read by the leader: the survey ends).
void RmFollower::fill_state(wire::StateMsg& s) const {
  if (state_ == State::kSafe) s.facts = wire::StateFacts::kAtSafePlace | wire::StateFacts::kWaitsHere;
  if (state_ == State::kDone) s.facts = wire::StateFacts::kArrived | wire::StateFacts::kWaitsHere;
}

void RmFollower::on_rm_directive(const wire::RmDirectiveMsg& d, hal::Nanos t) {
  wire::AckMsg a;
  a.plan_id = d.plan_id;
  a.leader = static_cast<std::uint16_t>(s_.partner);
  (void)s_.team->send(a);
  if (d.plan_id == directive_.plan_id && directive_.plan_id != 0) return;  // a resend: acked again
  directive_ = d;
  next_waypoint_ = 0;
  leg_ = Leg::kNeedPath;
  target_ = d.safe;
  backup_ = d.backup;
  deadline_ = mission_time(d.deadline_ms);
  stand_still();
  change(state_, State::kToSafe);
  (void)t;
}

bool RmFollower::leg(bool ready) {
  switch (leg_) {
    case Leg::kNeedPath:
      if (distance(here(), target_) <= limits().arrive_radius_m) break;
      if (s_.jobs->post_path(here(), target_)) leg_ = Leg::kAsked;
      return false;
    case Leg::kAsked:
      if (ready && s_.jobs->is_path_to(target_)) {
        if (!s_.jobs->job().ok) break;  // unreachable: this leg ends where the robot is
        s_.drive->start(s_.jobs->job().path);
        leg_ = Leg::kDriving;
      } else if (s_.jobs->idle() && !ready) {
        leg_ = Leg::kNeedPath;  // the job went to something else: ask again
      }
      return false;
    case Leg::kDriving:
      if (s_.drive->active()) return false;
      break;
    case Leg::kDone: break;
  }
  leg_ = Leg::kDone;
  return true;
}

void RmFollower::run(hal::Nanos t) {
  const bool ready = s_.jobs->take_ready(t);
  const Peer& leader = partner();
  const hal::Nanos last_leader = leader.last_heard;  // any datagram of the leader
  // Regrouping: a lost ack or a lost directive can leave the leader standing where the follower
  // does not hear it (it waits for its followers to be in touch) while the follower waits for
  // it elsewhere. A follower that has not heard its leader for twice the silence timeout, while
  // it waits at its safe place (once the leader should be at the centre) or at its backup (for
  // as long again), drives to where it last heard the leader stand; it stops as soon as it hears
  // it (kBackup below). The backup comes first: from kDone the 5 s rule sends it there.
  const hal::Nanos silence = seconds(limits().leader_silence_s);
  const bool waiting = (state_ == State::kSafe && t > deadline_ + silence) ||
                       (state_ == State::kBackup && leg_ == Leg::kDone && t - since_ > 2 * silence);
  if (waiting && leader.last_state >= 0 && last_leader >= 0 && t - last_leader > 2 * silence &&
      !same_place(target_, {leader.state.pose.x, leader.state.pose.y})) {
    ++s_.counters->leader_silences;
    target_ = {leader.state.pose.x, leader.state.pose.y};
    leg_ = Leg::kNeedPath;
    stand_still();
    change(state_, State::kBackup);
  }
  switch (state_) {
    case State::kWaiting:  // (1): for the first directive
      stand_still();
      break;
    case State::kToSafe:  // (3): to the safe destination
      if (leg(ready)) {
        if (t > deadline_) ++s_.counters->deadlines_missed;
        stand_still();
        change(state_, State::kSafe);
      }
      break;
    case State::kSafe:  // (3): wait there until the leader stands at the centre and starts (4)
      stand_still();
      if (s_.team->connected(s_.partner, t) && says(leader, wire::StateFacts::kSurveying)) {
        next_waypoint_ = 0;
        leg_ = Leg::kNeedPath;
        if (directive_.waypoints.count == 0) {
          change(state_, State::kDone);
        } else {
          target_ = directive_.waypoints.points[0];
          change(state_, State::kSurvey);
        }
      }
      break;
    case State::kSurvey:  // (4): the waypoints in order
      if (leg(ready)) {
        ++next_waypoint_;
        leg_ = Leg::kNeedPath;
        if (next_waypoint_ >= directive_.waypoints.count) {
          stand_still();
          change(state_, State::kDone);
        } else {
          target_ = directive_.waypoints.points[next_waypoint_];
        }
      }
      break;
    case State::kDone:  // (5): in touch with the leader, or to the backup
      stand_still();
      if (!s_.team->connected(s_.partner, t) && t - since_ > kRegainWithin) {
        ++s_.counters->backups_taken;
        target_ = backup_;
        leg_ = Leg::kNeedPath;
        change(state_, State::kBackup);
      }
      break;
    case State::kBackup:  // (5): to the backup until the leader is heard again
      if (s_.team->connected(s_.partner, t)) {
        stand_still();
        change(state_, State::kDone);
        break;
      }
      if (leg(ready)) stand_still();  // there: wait for the leader (the backup's link is guaranteed)
      break;
  }
}

}  // namespace commap::firmware
