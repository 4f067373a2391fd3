// The job slot's handover between the loop and the worker (job_slot.hpp).
#include "firmware/mission/job_slot.hpp"

namespace commap::firmware {

Job* JobSlot::open(JobKind kind) {
  if (!idle()) return nullptr;
  job_.kind = kind;
  job_.id = ++last_id_;
  job_.ok = false;
  return &job_;
}

void JobSlot::post() {
  ++*posted_;
  state_.store(static_cast<int>(JobState::kPosted), std::memory_order_release);
}

bool JobSlot::post_path(Vec2 from, Vec2 to) {
  Job* j = open(JobKind::kPath);
  if (j == nullptr) return false;
  j->from = from;
  j->to = to;
  post();
  return true;
}

bool JobSlot::take_ready(hal::Nanos now) {
  if (state() != JobState::kReady) return false;
  if (now < ready_at_.load(std::memory_order_relaxed)) return false;
  state_.store(static_cast<int>(JobState::kIdle), std::memory_order_release);
  return true;
}

bool JobSlot::is_path_to(Vec2 to) const { return job_.kind == JobKind::kPath && distance(job_.to, to) < 1e-6; }

bool JobSlot::start() {
  int expected = static_cast<int>(JobState::kPosted);
  return state_.compare_exchange_strong(expected, static_cast<int>(JobState::kRunning), std::memory_order_acq_rel);
}

void JobSlot::finish(const JobReport& r) {
  job_.report = r;
  state_.store(static_cast<int>(JobState::kDone), std::memory_order_release);
}

void JobSlot::deliver(hal::Nanos ready_at) {
  if (state() != JobState::kDone) return;
  ready_at_.store(ready_at, std::memory_order_relaxed);
  state_.store(static_cast<int>(JobState::kReady), std::memory_order_release);
}

}  // namespace commap::firmware
