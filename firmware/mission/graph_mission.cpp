// The graph strategy's state machine (graph_mission.hpp).
#include "firmware/mission/graph_mission.hpp"

namespace commap::firmware {

namespace {
// After its poll a robot stays this long: every teammate that saw the team complete the step
// (state messages at 1 Hz) polls while it is still there.
constexpr hal::Nanos kGraphDwell = 3 * kSecond;
// Waiting at a step for teammates longer than this gives up on them (a killed or lost robot).
constexpr hal::Nanos kGraphWaitLimit = 90 * kSecond;
}  // namespace

// At its step's place (or past the route) it waits there for the team (read by its teammates,
// which poll once every one is there).
void GraphMission::fill_state(wire::StateMsg& s) const {
  s.step = step_;
  if (state_ != State::kDriving) s.facts = wire::StateFacts::kArrived | wire::StateFacts::kWaitsHere;
}

// Every way into a step starts its wait afresh: an unreachable step kept the flags of the step
// before (its poll done, its dwell over), so it was left at once, unmeasured.
void GraphMission::arrive_at_step(hal::Nanos t) {
  change(state_, State::kAtStep);
  arrived_ = t;
  polled_ = false;
}

void GraphMission::run(hal::Nanos t) {
  const bool ready = s_.jobs->take_ready(t);
  const auto& route = config().graph_route;
  if (step_ >= route.size()) {  // the plan is done: stay
    stand_still();
    change(state_, State::kDone);
    return;
  }
  const Vec2 goal = route[step_];
  switch (state_) {
    case State::kDriving: {
      if (ready && s_.jobs->is_path_to(goal)) {
        if (s_.jobs->job().ok) s_.drive->start(s_.jobs->job().path);
        else arrive_at_step(t);  // unreachable: measure from here
        break;
      }
      if (s_.jobs->idle() && !s_.drive->active()) {
        if (path_posted_ || distance(here(), goal) <= limits().arrive_radius_m) {
          arrive_at_step(t);
        } else if (s_.jobs->post_path(here(), goal)) {
          path_posted_ = true;
        }
      }
      break;
    }
    case State::kAtStep: {
      stand_still();
      if (!polled_) {
        bool all_here = true;
        for (const Member& m : config().team.members) {
          if (m.id == config().self) continue;
          const Peer& p = s_.team->peer(m.id);
          const bool reached = p.last_state >= 0 && p.state.step != wire::kNoStep &&
                               (p.state.step > step_ || (p.state.step == step_ && says(p, wire::StateFacts::kArrived)));
          if (!reached) all_here = false;
        }
        if (all_here || t - arrived_ > kGraphWaitLimit) {
          s_.team->poll_now(t);
          polled_ = true;
          leave_ = t + kGraphDwell;
        }
      } else if (t >= leave_) {
        ++step_;
        ++s_.counters->configurations;
        path_posted_ = false;
        change(state_, State::kDriving);
      }
      break;
    }
    case State::kDone: break;
  }
}

}  // namespace commap::firmware
