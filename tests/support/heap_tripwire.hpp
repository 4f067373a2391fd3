// Heap tripwire for tests: every test binary replaces the global operator new/delete with
// counting versions. Declaring initialisation over (a HeapTripwire in scope) makes each later
// allocation count as a violation, and in kFail mode also fail (std::bad_alloc), so a test can
// prove that a loop or a library call never touches the heap.
#pragma once

#include <cstdint>

namespace commap::test {

// Allocations by this thread since the program started (all sizes, all forms of new).
std::uint64_t allocations();

class HeapTripwire {
 public:
  enum class Mode { kCount, kFail };
  explicit HeapTripwire(Mode mode = Mode::kCount);
  ~HeapTripwire();
  HeapTripwire(const HeapTripwire&) = delete;
  HeapTripwire& operator=(const HeapTripwire&) = delete;

  // Allocations made on this thread while this tripwire was armed.
  std::uint64_t violations() const;

 private:
  std::uint64_t start_;
  Mode previous_mode_;
  bool previous_armed_;
};

}  // namespace commap::test
