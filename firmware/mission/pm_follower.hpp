// PM's follower (seed 000, section III A): waits for its leader's directive, acks it (every
// copy), drives to its target, waits there for the leader's replanning, and goes to its backup
// when the deadline passes or the leader falls silent; near a replanning leader it holds.
#pragma once

#include <cstdint>

#include "firmware/mission/backup_leg.hpp"
#include "firmware/mission/mission.hpp"

namespace commap::firmware {

class PmFollower final : public Mission {
 public:
  enum class State : std::uint8_t {
    kWaiting,  // for the first directive
    kDriving,  // (4): to the directive's target
    kArrived,  // (5): there (or it cannot be reached), until the leader replans
    kBackup,   // (6): to the backup; a new directive ends it
  };
  explicit PmFollower(const MissionServices& s) : Mission(s) {}

  void run(hal::Nanos t) override;
  Mode mode() const override;
  Standing standing() const override;
  bool discarding() const override;
  void fill_state(wire::StateMsg& s) const override;
  void on_directive(const wire::DirectiveMsg& d, hal::Nanos t) override;

  State state() const { return state_; }
  hal::Nanos deadline() const { return deadline_; }

 private:
  void begin_backup(hal::Nanos t);
  void send_ack(std::uint32_t plan_id);
  bool leader_silent(hal::Nanos t) const;

  State state_ = State::kWaiting;
  wire::DirectiveMsg directive_;  // the current one (plan_id 0: none yet)
  Vec2 target_{}, backup_{};
  hal::Nanos deadline_ = 0;
  hal::Nanos ack_until_ = 0, next_ack_ = 0;  // the current directive's ack is repeated until ack_until_
  BackupLeg leg_;
};

// A leader's state that says it is choosing the pair's next targets: a directive is coming.
bool leader_replanning(const Peer& leader);

}  // namespace commap::firmware
