// Global operator new/delete that count per thread and can fail once a HeapTripwire is armed.
// Per-thread state keeps GoogleTest's and other threads' allocations out of a test's count.
#include "tests/support/heap_tripwire.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
struct ThreadState {
  std::uint64_t count = 0;
  std::uint64_t armed_count = 0;
  bool armed = false;
  commap::test::HeapTripwire::Mode mode = commap::test::HeapTripwire::Mode::kCount;
};
thread_local ThreadState t_state;

void* counted_alloc(std::size_t n, std::size_t align) {
  ++t_state.count;
  if (t_state.armed) {
    ++t_state.armed_count;
    if (t_state.mode == commap::test::HeapTripwire::Mode::kFail) throw std::bad_alloc();
  }
  if (n == 0) n = 1;
  void* p = align <= alignof(std::max_align_t) ? std::malloc(n)
                                               : std::aligned_alloc(align, (n + align - 1) / align * align);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

namespace commap::test {
std::uint64_t allocations() { return t_state.count; }

HeapTripwire::HeapTripwire(Mode mode)
    : start_(t_state.armed_count), previous_mode_(t_state.mode), previous_armed_(t_state.armed) {
  t_state.mode = mode;
  t_state.armed = true;
}
HeapTripwire::~HeapTripwire() {
  t_state.armed = previous_armed_;
  t_state.mode = previous_mode_;
}
std::uint64_t HeapTripwire::violations() const { return t_state.armed_count - start_; }
}  // namespace commap::test

void* operator new(std::size_t n) { return counted_alloc(n, alignof(std::max_align_t)); }
void* operator new[](std::size_t n) { return counted_alloc(n, alignof(std::max_align_t)); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_alloc(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_alloc(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_alloc(n, alignof(std::max_align_t)); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return counted_alloc(n, alignof(std::max_align_t)); } catch (...) { return nullptr; }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
