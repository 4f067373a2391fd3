// Virtual clock: time moves only through advance(), advance_to() or (kAdvance) sleep_until().
#include "hal/fake/virtual_clock.hpp"

namespace commap::hal {

void VirtualClock::sleep_until(Nanos deadline) {
  ++sleeps_;
  latest_sleep_deadline_ = deadline;
  if (policy_ == SleepPolicy::kAdvance && deadline > now_) now_ = deadline;
}

bool VirtualClock::advance(Nanos dt) {
  if (dt < 0) return false;
  now_ += dt;
  return true;
}

bool VirtualClock::advance_to(Nanos t) {
  if (t < now_) return false;
  now_ = t;
  return true;
}

}  // namespace commap::hal
