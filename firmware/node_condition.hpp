// What the robot says it is doing, in its report, its log and its state messages: the mission's
// step, unless the base is down or the pose is lost, which the step does not say (a robot whose
// mission is "driving" may stand blind). Pure, header-only.
#pragma once

#include <cstdint>

#include "hal/motor_base.hpp"

namespace commap::firmware {

enum class Condition : std::uint8_t {
  kNominal,   // the mission's step says what the robot does
  kBaseDown,  // the serial link is down, or no feedback for 0.2 s: the base cannot be driven or read
  kPoseLost,  // the base is there, the pose is not (firmware/README.md, "Pose lost")
};

// A base that is down is the cause of any pose lost with it, so it is named first.
inline Condition condition_of(const hal::BaseState& base, bool pose_lost) {
  if (!base.connected || !base.streaming) return Condition::kBaseDown;
  if (pose_lost) return Condition::kPoseLost;
  return Condition::kNominal;
}

inline const char* to_string(Condition c) {
  switch (c) {
    case Condition::kNominal: return "nominal";
    case Condition::kBaseDown: return "base down";
    case Condition::kPoseLost: return "pose lost";
  }
  return "?";
}

}  // namespace commap::firmware
