// Fixed-capacity FIFO ring buffer for streams in the control loop (bytes, readings, messages).
// When full, the policy chosen at compile time either refuses the new element or drops the
// oldest; both are counted. Never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>

namespace commap {

enum class WhenFull { kRefuseNew, kDropOldest };

template <typename T, std::size_t N, WhenFull Policy = WhenFull::kRefuseNew>
class RingBuffer {
  static_assert(N > 0, "a RingBuffer needs a capacity");
  static_assert(std::is_default_constructible_v<T> && std::is_copy_assignable_v<T>,
                "RingBuffer holds plain values");

 public:
  static constexpr std::size_t capacity() { return N; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }
  // Elements refused (kRefuseNew) or overwritten (kDropOldest) because the buffer was full.
  std::uint64_t overflows() const { return overflows_; }

  // False only under kRefuseNew when full; under kDropOldest the oldest element is replaced.
  [[nodiscard]] bool push(const T& v) {
    if (size_ == N) {
      ++overflows_;
      if constexpr (Policy == WhenFull::kRefuseNew) {
        return false;
      } else {
        head_ = (head_ + 1) % N;
        --size_;
      }
    }
    items_[(head_ + size_) % N] = v;
    ++size_;
    return true;
  }
  std::optional<T> pop() {
    if (size_ == 0) return std::nullopt;
    T v = items_[head_];
    head_ = (head_ + 1) % N;
    --size_;
    return v;
  }
  // i = 0 is the oldest element.
  const T& operator[](std::size_t i) const { return items_[(head_ + i) % N]; }
  T& operator[](std::size_t i) { return items_[(head_ + i) % N]; }
  const T& front() const { return items_[head_]; }
  const T& back() const { return items_[(head_ + size_ - 1) % N]; }
  void drop_front(std::size_t n) {
    if (n > size_) n = size_;
    head_ = (head_ + n) % N;
    size_ -= n;
  }
  void clear() { head_ = 0; size_ = 0; }

 private:
  T items_[N]{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint64_t overflows_ = 0;
};

}  // namespace commap
