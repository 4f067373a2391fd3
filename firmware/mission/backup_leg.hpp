// PM step (6), written once for the leader and the follower: on a missed deadline or a silent
// teammate the robot counts the backup and stops, then asks for a path to its backup (a leader's
// search may send it elsewhere later) and drives the path when it comes.
#pragma once

#include "common/vec2.hpp"
#include "firmware/drive/path_follower.hpp"
#include "firmware/mission/job_slot.hpp"
#include "firmware/node_status.hpp"
#include "hal/clock.hpp"

namespace commap::firmware {

class BackupLeg {
 public:
  // Step (6) begins: counted, the robot stands, no path asked for yet.
  void begin(hal::Nanos t, NodeCounters& counters, PathFollower& drive) {
    ++counters.backups_taken;
    asked_ = false;
    still_since_ = t;
    drive.clear();
  }
  // Asks for a path to `to`; true if the job slot took it.
  bool ask(Vec2 from, Vec2 to, JobSlot& jobs, hal::Nanos t) {
    if (!jobs.post_path(from, to)) return false;
    asked_ = true;
    to_ = to;
    still_since_ = t;
    return true;
  }
  // The job the loop took this period (`ready`) is a path found to `to`: drive it.
  static void take(bool ready, Vec2 to, const JobSlot& jobs, PathFollower& drive) {
    if (ready && jobs.is_path_to(to) && jobs.job().ok) drive.start(jobs.job().path);
  }
  // Stops where it is (a follower whose leader is replanning in reach); asks again later.
  void hold() { asked_ = false; }
  bool asked() const { return asked_; }
  Vec2 to() const { return to_; }  // where the last path asked for goes (kept across backups)
  hal::Nanos still_since() const { return still_since_; }
  void moving(hal::Nanos t) { still_since_ = t; }  // driving or waiting for its path: not standing

 private:
  bool asked_ = false;
  Vec2 to_{};
  hal::Nanos still_since_ = 0;
};

}  // namespace commap::firmware
