// The graph strategy's mission (seed 001): each robot drives to its place of the team's plan
// step by step; at a step it waits until every teammate has reached the same step (or passed
// it), polls once (every teammate in range answers: the configuration's links are measured),
// stays a few seconds so the others' polls find it there, and goes on. The step travels in the
// state broadcast. A teammate silent or behind for too long is not waited for.
#pragma once

#include <cstdint>

#include "firmware/mission/mission.hpp"

namespace commap::firmware {

class GraphMission final : public Mission {
 public:
  enum class State : std::uint8_t {
    kDriving,  // to the step's place
    kAtStep,   // there: waiting for the team, then the poll and the dwell
    kDone,     // past the route's last step: stays
  };
  explicit GraphMission(const MissionServices& s) : Mission(s) {}

  void run(hal::Nanos t) override;
  Mode mode() const override { return state_ == State::kDriving ? Mode::kDriving : Mode::kArrived; }
  Standing standing() const override {
    return state_ == State::kDriving ? Standing::kOnTheWay : Standing::kForTeammate;
  }
  void fill_state(wire::StateMsg& s) const override;

  State state() const { return state_; }
  std::uint16_t step() const { return step_; }

 private:
  void arrive_at_step(hal::Nanos t);  // there (or it cannot get there): wait, poll, dwell

  State state_ = State::kDriving;
  std::uint16_t step_ = 0;
  bool path_posted_ = false, polled_ = false;
  hal::Nanos arrived_ = 0, leave_ = 0;
};

}  // namespace commap::firmware
