// Region Mapping's follower (seed 000, section III B): drives to its safe destination, waits
// there for the leader's survey, walks its waypoints, and goes to its backup when the leader is
// out of touch at the last one; silent for long, it drives to where it last heard the leader.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/mission/mission.hpp"

namespace commap::firmware {

class RmFollower final : public Mission {
 public:
  enum class State : std::uint8_t {
    kWaiting,  // (1): for the first directive
    kToSafe,   // (3): to the safe destination
    kSafe,     // (3): there, until the leader stands at the centre and starts (4)
    kSurvey,   // (4): the waypoints in order
    kDone,     // (5): at the last one, in touch with the leader
    kBackup,   // (5): to the backup (or where the leader was last heard) until it is heard
  };
  explicit RmFollower(const MissionServices& s) : Mission(s) {}

  void run(hal::Nanos t) override;
  Mode mode() const override;
  Standing standing() const override;
  bool discarding() const override;
  void fill_state(wire::StateMsg& s) const override;
  void on_rm_directive(const wire::RmDirectiveMsg& d, hal::Nanos t) override;

  State state() const { return state_; }

 private:
  // One leg (safe destination, each waypoint, the backup): ask for a path, drive it, done.
  enum class Leg : std::uint8_t { kNeedPath, kAsked, kDriving, kDone };
  // Drives to target_; true when there (or it cannot be reached).
  bool leg(bool ready);

  State state_ = State::kWaiting;
  wire::RmDirectiveMsg directive_;  // the current plan (plan_id 0: none yet)
  std::size_t next_waypoint_ = 0;
  Leg leg_ = Leg::kNeedPath;
  Vec2 target_{}, backup_{};
  hal::Nanos deadline_ = 0;  // at the safe destination by then
};

}  // namespace commap::firmware
