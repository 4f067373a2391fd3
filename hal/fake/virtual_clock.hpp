// Virtual time for the simulator: the clock only moves when told, so a 30-minute mission runs
// in seconds and every run is reproducible.
#pragma once

#include <cstdint>

#include "hal/clock.hpp"

namespace commap::hal {

class VirtualClock final : public Clock {
 public:
  // What sleep_until does.
  //  kReturnImmediately (default): returns at once and leaves time alone; it records the
  //    deadline (latest_sleep_deadline()) so a simulator stepping several robots on one shared
  //    clock can see when each wants to run next. One robot's sleep must not move the others.
  //  kAdvance: moves time forward to the deadline (for a single loop that owns its clock).
  enum class SleepPolicy { kReturnImmediately, kAdvance };

  explicit VirtualClock(Nanos start = 0, SleepPolicy policy = SleepPolicy::kReturnImmediately)
      : now_(start), policy_(policy) {}

  Nanos now() const override { return now_; }
  void sleep_until(Nanos deadline) override;

  // Moves time forward by dt (negative dt is refused: time never goes backwards).
  // Returns false when refused.
  bool advance(Nanos dt);
  // Moves time forward to t; false (and no change) when t is in the past.
  bool advance_to(Nanos t);

  SleepPolicy policy() const { return policy_; }
  Nanos latest_sleep_deadline() const { return latest_sleep_deadline_; }
  std::uint64_t sleeps() const { return sleeps_; }

 private:
  Nanos now_;
  SleepPolicy policy_;
  Nanos latest_sleep_deadline_ = 0;
  std::uint64_t sleeps_ = 0;
};

}  // namespace commap::hal
