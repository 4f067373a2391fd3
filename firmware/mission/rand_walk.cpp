// RAND's destinations (rand_walk.hpp).
#include "firmware/mission/rand_walk.hpp"

#include "planning/pm_planner.hpp"

namespace commap::firmware {

void RandWalk::run(hal::Nanos t) {
  const bool ready = s_.jobs->take_ready(t);
  if (ready && s_.jobs->is_path_to(target_)) {
    if (s_.jobs->job().ok) s_.drive->start(s_.jobs->job().path);
    return;
  }
  if (s_.jobs->idle() && !s_.drive->active()) {
    Vec2 next;
    if (planning::random_destination(*s_.free_space, here(), *s_.rng, next)) {
      target_ = next;
      if (s_.jobs->post_path(here(), target_)) ++s_.counters->destinations;
    }
  }
}

}  // namespace commap::firmware
