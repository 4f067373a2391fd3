// Region Mapping's leader state machine (rm_leader.hpp).
#include "firmware/mission/rm_leader.hpp"

#include <algorithm>

namespace commap::firmware {

namespace {
constexpr hal::Nanos kDirectiveResend = 1 * kSecond;
constexpr hal::Nanos kDirectiveGiveUp = 10 * kSecond;
constexpr hal::Nanos kRetryPlan = 2 * kSecond;
}  // namespace

RmLeader::RmLeader(const MissionServices& s, std::span<const int> group, int waypoints)
    : Mission(s), waypoints_(waypoints) {
  for (const int f : group) (void)group_.push_back(f);
}

Mode RmLeader::mode() const {
  switch (state_) {
    case State::kConnect: return Mode::kConnect;
    case State::kPlanning: return Mode::kPlanning;
    case State::kDirective: return Mode::kDirective;
    case State::kDriving: return Mode::kDriving;
    case State::kAtCentre: return Mode::kArrived;
    case State::kSurvey: return Mode::kSurvey;
  }
  return Mode::kConnect;
}

Standing RmLeader::standing() const {
  switch (state_) {
    case State::kPlanning: return Standing::kPlanning;
    case State::kDriving:
    case State::kSurvey: return Standing::kOnTheWay;
    default: return Standing::kForTeammate;
  }
}

void RmLeader::fill_state(wire::StateMsg& s) const {
  // An RM leader has no single teammate: its state's teammate path carries its region's centre,
  // the one point other leaders keep their regions d_min away from.
  s.teammate_path.count = have_centre_ ? 1 : 0;
  s.teammate_path.points[0] = centre_;
  // As a PM leader's, and surveying: standing at the centre while the followers visit their
  // waypoints (read by a follower at its safe place, which then starts them).
  using F = wire::StateFacts;
  switch (state_) {
    case State::kConnect: s.facts = F::kReplanning | F::kWaitsHere; break;
    case State::kPlanning: s.facts = F::kReplanning | F::kPlanning; break;
    case State::kDirective: s.facts = F::kReplanning; break;
    case State::kAtCentre: s.facts = F::kArrived | F::kWaitsHere; break;
    case State::kSurvey: s.facts = F::kSurveying; break;
    case State::kDriving: break;
  }
}

bool RmLeader::post_region_plan(hal::Nanos t) {
  Job* job = s_.jobs->open(JobKind::kPlanRegion);
  if (job == nullptr) return false;
  job->leader = here();
  job->readings = s_.log->size();
  job->censored = s_.log->censored_size();
  job->rm.waypoints = waypoints_;
  job->rm.follower_ids.clear();
  job->rm.followers.clear();
  // The followers in touch now (step (1)); run() decides when that is enough.
  for (const int f : group_) {
    const Peer& p = s_.team->peer(f);
    if (!s_.team->connected(f, t) || p.last_state < 0) continue;
    (void)job->rm.follower_ids.push_back(f);
    (void)job->rm.followers.push_back({p.state.pose.x, p.state.pose.y});
  }
  // P_c: the centres other leaders broadcast (the last we heard of each).
  job->rm.other_centres.clear();
  for (const Member& m : config().team.members) {
    if (m.role != Role::kLeader || m.id == config().self) continue;
    const Peer& p = s_.team->peer(m.id);
    if (p.last_state >= 0 && p.state.teammate_path.count == 1) (void)job->rm.other_centres.push_back(p.state.teammate_path.points[0]);
  }
  s_.jobs->post();
  return true;
}

void RmLeader::on_ack(int from, const wire::AckMsg& a) {
  // The directives' followers are the job's (the slot keeps them until the next plan is posted,
  // and the worker only reads them).
  const RmJob& rm = s_.jobs->job().rm;
  for (std::size_t i = 0; i < rm.follower_ids.size(); ++i) {
    if (rm.follower_ids[i] != from || directives_[i].plan_id != a.plan_id || acked_[i]) continue;
    if (ended_ || state_ != State::kDirective) {
      ++s_.counters->acks_late;  // the round left without it
      continue;
    }
    acked_[i] = true;
    ++s_.counters->directives_acked;
  }
}

// (2) done: the centre, (3)'s deadline, a directive per follower.
void RmLeader::take_plan(hal::Nanos t) {
  const Job& job = s_.jobs->job();
  const planning::RmPlan& p = job.rm.plan;
  ++s_.counters->plans;
  centre_ = p.centre;
  have_centre_ = true;
  double longest_to_safe = p.leader_travel_m;
  double longest_path = 0.0;
  for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
    const planning::RmFollowerPlan& f = p.followers[i];
    longest_to_safe = std::max(longest_to_safe, f.to_safe_m);
    longest_path = std::max(longest_path, f.path_m);
  }
  // (3)'s deadline: the later of the leader at the centre and the followers at safe places.
  deadline_ = arrival_deadline(limits(), longest_to_safe, t);
  survey_deadline_ = arrival_deadline(limits(), longest_path, deadline_);  // moved on when the survey starts
  for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
    const planning::RmFollowerPlan& f = p.followers[i];
    wire::RmDirectiveMsg& d = directives_[i];
    d.plan_id = job.id;
    d.follower = static_cast<std::uint16_t>(job.rm.follower_ids[i]);
    d.centre = p.centre;
    d.safe = f.safe;
    d.backup = f.backup;
    d.deadline_ms = mission_ms(deadline_);
    d.waypoints.count = 0;
    for (const Vec2 w : f.path) d.waypoints.points[d.waypoints.count++] = w;  // <= 12 of 16
    acked_[i] = false;
    ++s_.counters->directives_sent;
    (void)s_.team->send(d);  // a failed send is counted there and resent in kDirective
  }
  directive_sent_ = directive_first_ = t;
  change(state_, State::kDirective);
}

void RmLeader::run(hal::Nanos t) {
  const bool ready = s_.jobs->take_ready(t);
  const Job& job = s_.jobs->job();
  switch (state_) {
    case State::kConnect: {  // (1): connected to every follower (or to those left after a silence)
      stand_still();
      if (t - since_ < 0) break;  // retry pause
      std::size_t in_touch = 0;
      for (const int f : group_)
        if (s_.team->connected(f, t) && s_.team->peer(f).last_state >= 0) ++in_touch;
      const bool all = in_touch == group_.size();
      // A follower silent for long is planned without (the seed's "reorganizing the paths of the
      // remaining ones"); it rejoins at the next plan once heard.
      const bool enough = in_touch > 0 && t - since_ > seconds(limits().leader_silence_s);
      if ((all || enough) && post_region_plan(t)) change(state_, State::kPlanning);
      break;
    }
    case State::kPlanning:  // (2): Algorithm 2 on the worker
      if (!ready || job.kind != JobKind::kPlanRegion) break;
      if (!job.ok) {
        change(state_, State::kConnect);
        since_ = t + kRetryPlan;
        break;
      }
      take_plan(t);
      break;
    case State::kDirective: {
      bool all = true, any = false;
      for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) {
        all = all && acked_[i];
        any = any || acked_[i];
      }
      const bool give_up = t - directive_first_ > kDirectiveGiveUp;
      if (all || (give_up && any)) {
        // (3): to the centre, with the followers that acked (the others replan at the next round).
        round_.clear();
        for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i)
          if (acked_[i]) (void)round_.push_back(job.rm.follower_ids[i]);
          else ++s_.counters->directives_given_up;
        s_.drive->start(job.path);  // the leader's path came with the plan
        change(state_, State::kDriving);
      } else if (give_up) {
        s_.counters->directives_given_up += job.rm.follower_ids.size();
        change(state_, State::kConnect);
      } else if (t - directive_sent_ >= kDirectiveResend) {
        for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i)
          if (!acked_[i] && s_.team->send(directives_[i])) ++s_.counters->directives_resent;
        directive_sent_ = t;
      }
      break;
    }
    case State::kDriving:  // (3): to the centre
      if (!s_.drive->active()) {
        change(state_, State::kAtCentre);
      } else if (t > deadline_ + seconds(limits().leader_silence_s)) {
        // Blocked far past the deadline: the centre is where the leader stands now.
        ++s_.counters->deadlines_missed;
        stand_still();
        change(state_, State::kAtCentre);
      }
      break;
    case State::kAtCentre: {  // (3) -> (4): wait for every follower at its safe place
      stand_still();
      bool all = true;
      for (const int f : round_)
        all = all && s_.team->connected(f, t) && says(s_.team->peer(f), wire::StateFacts::kAtSafePlace);
      const bool late = t > deadline_ + seconds(limits().leader_silence_s);
      if (all || late) {
        if (!all) ++s_.counters->deadlines_missed;  // the late ones start when they get there
        double longest = 0.0;
        for (std::size_t i = 0; i < job.rm.follower_ids.size(); ++i) longest = std::max(longest, job.rm.plan.followers[i].path_m);
        survey_deadline_ = arrival_deadline(limits(), longest, t);
        change(state_, State::kSurvey);
      }
      break;
    }
    case State::kSurvey: {  // (4)-(5): standing still until every follower is back in touch
      stand_still();
      bool all = true;
      for (const int f : round_) all = all && s_.team->connected(f, t) && says(s_.team->peer(f), wire::StateFacts::kArrived);
      if (all) {
        ++s_.counters->replans_connected;
        change(state_, State::kConnect);
      } else if (t > survey_deadline_ + seconds(limits().leader_silence_s)) {
        ++s_.counters->deadlines_missed;
        change(state_, State::kConnect);
      }
      break;
    }
  }
}

}  // namespace commap::firmware
