// RAND, the seed's baseline: each robot alone drives to one independent random destination in
// the free space after another, polling and relaying on the way. It has one state, driving (to
// a destination, or asking for the path to the next), so no state enum.
#pragma once

#include "firmware/mission/mission.hpp"

namespace commap::firmware {

class RandWalk final : public Mission {
 public:
  explicit RandWalk(const MissionServices& s) : Mission(s) {}

  void run(hal::Nanos t) override;
  Mode mode() const override { return Mode::kDriving; }
  Standing standing() const override { return Standing::kOnTheWay; }

  Vec2 destination() const { return target_; }

 private:
  Vec2 target_{};
};

}  // namespace commap::firmware
