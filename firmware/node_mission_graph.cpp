// The graph strategy's mission (seed 001): each robot drives to its place of the team's plan
// step by step; at a step it waits until every teammate has reached the same step (or passed
// it), polls once (every teammate in range answers: the configuration's links are measured),
// stays a few seconds so the others' polls find it there, and goes on. The step travels in the
// state broadcast. A teammate silent or behind for too long is not waited for.
#include <cmath>

#include "firmware/node_impl.hpp"

namespace commap::firmware {

namespace {
// After its poll a robot stays this long: every teammate that saw the team complete the step
// (state messages at 1 Hz) polls while it is still there.
constexpr hal::Nanos kGraphDwell = 3 * kSecond;
// Waiting at a step for teammates longer than this gives up on them (a killed or lost robot).
constexpr hal::Nanos kGraphWaitLimit = 90 * kSecond;
}  // namespace

void Node::Impl::mission_graph(hal::Nanos t) {
  const bool ready = job_ready(t);
  const auto& route = config.graph_route;
  if (graph_step >= route.size()) {  // the plan is done: stay
    stand_still();
    if (mode != Mode::kArrived) set_mode(Mode::kArrived);
    return;
  }
  const Vec2 goal = route[graph_step];
  switch (mode) {
    case Mode::kDriving: {
      if (ready && job.kind == JobKind::kPath && distance(job.to, goal) < 1e-6) {
        if (job.ok) follower.start(job.path);
        else set_mode(Mode::kArrived);  // unreachable: measure from here
        break;
      }
      const bool idle = job.state.load(std::memory_order_acquire) == static_cast<int>(JobState::kIdle);
      if (idle && !follower.active()) {
        if (graph_path_posted || distance(Vec2{pose.x, pose.y}, goal) <= config.limits.arrive_radius_m) {
          set_mode(Mode::kArrived);
        } else if (post_path(goal)) {
          graph_path_posted = true;
        }
      }
      if (mode == Mode::kArrived) {
        graph_arrived = t;
        graph_polled = false;
      }
      break;
    }
    case Mode::kArrived: {
      stand_still();
      if (!graph_polled) {
        bool all_here = true;
        for (const Member& m : config.team.members) {
          if (m.id == config.self) continue;
          const Peer& p = peers[static_cast<std::size_t>(m.id)];
          const bool reached = p.last_state >= 0 && p.state.teammate != wire::kToAll &&
                               (p.state.teammate > graph_step ||
                                (p.state.teammate == graph_step && p.state.mode == static_cast<std::uint8_t>(Mode::kArrived)));
          if (!reached) all_here = false;
        }
        if (all_here || t - graph_arrived > kGraphWaitLimit) {
          send_poll(t);
          graph_polled = true;
          graph_leave = t + kGraphDwell;
        }
      } else if (t >= graph_leave) {
        ++graph_step;
        ++counters.plans;  // configurations measured
        graph_path_posted = false;
        set_mode(Mode::kDriving);
      }
      break;
    }
    default: set_mode(Mode::kDriving); break;
  }
}

}  // namespace commap::firmware
