// Region Mapping's leader (seed 000, section III B, steps (1) to (5)): in touch with its
// followers, it plans a region (Algorithm 2 on the worker), directs each follower (acked,
// resent), drives to the region's centre, waits there for every follower at its safe
// destination, starts the survey and waits until every follower is back in touch.
#pragma once

#include <array>
#include <cstdint>

#include "common/fixed_vector.hpp"
#include "firmware/mission/mission.hpp"

namespace commap::firmware {

class RmLeader final : public Mission {
 public:
  enum class State : std::uint8_t {
    kConnect,    // (1): until every follower is in touch (or those left after a silence)
    kPlanning,   // (2): Algorithm 2 runs on the worker
    kDirective,  // (2-3): a directive to each follower, resent until acked
    kDriving,    // (3): to the centre
    kAtCentre,   // (3): there, until every follower stands at its safe destination
    kSurvey,     // (4)-(5): standing while the followers walk their waypoints and come back in touch
  };
  // `group`: this leader's followers; `waypoints`: n_w for the group.
  RmLeader(const MissionServices& s, std::span<const int> group, int waypoints);

  void run(hal::Nanos t) override;
  Mode mode() const override;
  Standing standing() const override;
  bool discarding() const override { return !ended_ && state_ == State::kPlanning; }
  void on_ack(int from, const wire::AckMsg& a) override;
  void fill_state(wire::StateMsg& s) const override;

  State state() const { return state_; }

 private:
  bool post_region_plan(hal::Nanos t);
  void take_plan(hal::Nanos t);

  State state_ = State::kConnect;
  FixedVector<int, kMaxRmFollowers> group_;   // every follower of this leader
  FixedVector<int, kMaxRmFollowers> round_;   // those of the current plan that acked
  int waypoints_ = 2;
  // Per follower of the job (the job slot's follower_ids, in order).
  std::array<wire::RmDirectiveMsg, kMaxRmFollowers> directives_{};
  std::array<bool, kMaxRmFollowers> acked_{};
  bool have_centre_ = false;
  Vec2 centre_{};                  // the region being mapped (broadcast)
  hal::Nanos deadline_ = 0;        // (3): the leader at the centre, the followers at their safe places
  hal::Nanos survey_deadline_ = 0; // (4): the longest path's estimate
  hal::Nanos directive_sent_ = 0, directive_first_ = 0;
};

}  // namespace commap::firmware
