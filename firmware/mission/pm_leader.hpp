// PM's leader (seed 000, section III A, steps (1) to (6)): in touch with its follower, it plans
// the pair's next targets (Algorithm 1 on the worker), directs the follower (resent until acked),
// drives to its target, replans when both are there and in touch, and otherwise goes to its
// backup and, out of touch there for long, looks for its follower.
#pragma once

#include <cstdint>

#include "firmware/mission/backup_leg.hpp"
#include "firmware/mission/mission.hpp"

namespace commap::firmware {

class PmLeader final : public Mission {
 public:
  enum class State : std::uint8_t {
    kConnect,    // (1): until the follower is in touch both ways and its position known
    kPlanning,   // (2): Algorithm 1 runs on the worker; standing still
    kDirective,  // (2-3): targets and deadline sent, resent until the ack
    kDriving,    // (4): to the target
    kArrived,    // (5): there, until the follower is there too and in touch
    kBackup,     // (6): to the backup until reconnected; then the search
  };
  explicit PmLeader(const MissionServices& s) : Mission(s) {}

  void run(hal::Nanos t) override;
  Mode mode() const override;
  Standing standing() const override;
  bool discarding() const override { return !ended_ && state_ == State::kPlanning; }
  void fill_state(wire::StateMsg& s) const override;
  void on_ack(int from, const wire::AckMsg& a) override;

  State state() const { return state_; }
  hal::Nanos deadline() const { return deadline_; }
  const wire::DirectiveMsg& directive() const { return directive_; }

 private:
  bool post_plan();
  void take_plan(hal::Nanos t);
  void begin_backup(hal::Nanos t);
  void run_backup(bool ready, hal::Nanos t);

  State state_ = State::kConnect;
  Vec2 backup_{};                 // the leader's own
  hal::Nanos deadline_ = 0;       // both at their targets by then
  wire::DirectiveMsg directive_;  // the current one (resent until acked)
  hal::Nanos directive_sent_ = 0, directive_first_ = 0;
  hal::Nanos directive_span_ = 0;  // its deadline from its sending: each copy moves it on
  bool directive_acked_ = false;
  BackupLeg leg_;
  int searches_ = 0;              // since the backup began
};

}  // namespace commap::firmware
