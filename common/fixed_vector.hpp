// Fixed-capacity vector for everything that runs in the control loop: storage is inline, a full
// vector refuses the element (push_back returns false and counts the overflow), never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <type_traits>
#include <utility>

namespace commap {

template <typename T, std::size_t N>
class FixedVector {
  static_assert(N > 0, "a FixedVector needs a capacity");

 public:
  using value_type = T;
  using iterator = T*;
  using const_iterator = const T*;

  FixedVector() = default;
  FixedVector(const FixedVector& o) { for (const T& v : o) (void)emplace_back(v); }
  FixedVector& operator=(const FixedVector& o) {
    if (this != &o) { clear(); for (const T& v : o) (void)emplace_back(v); overflows_ = o.overflows_; }
    return *this;
  }
  ~FixedVector() { clear(); }

  static constexpr std::size_t capacity() { return N; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }
  // Elements refused because the vector was full, since construction or reset_overflows().
  std::uint64_t overflows() const { return overflows_; }
  void reset_overflows() { overflows_ = 0; }

  [[nodiscard]] bool push_back(const T& v) { return emplace_back(v) != nullptr; }
  [[nodiscard]] bool push_back(T&& v) { return emplace_back(std::move(v)) != nullptr; }
  // Returns the new element, or nullptr (and one more overflow) when full.
  template <typename... A>
  T* emplace_back(A&&... a) {
    if (size_ == N) { ++overflows_; return nullptr; }
    T* p = ::new (static_cast<void*>(slot(size_))) T(std::forward<A>(a)...);
    ++size_;
    return p;
  }
  void pop_back() { if (size_ > 0) { --size_; slot(size_)->~T(); } }
  void clear() { while (size_ > 0) pop_back(); }
  // Removes element i by moving the last one into its place (order is not kept; O(1)).
  void swap_remove(std::size_t i) {
    if (i >= size_) return;
    if (i + 1 != size_) *slot(i) = std::move(*slot(size_ - 1));
    pop_back();
  }
  // Shrinks to n elements (n <= size()).
  void truncate(std::size_t n) { while (size_ > n) pop_back(); }

  T& operator[](std::size_t i) { return *slot(i); }
  const T& operator[](std::size_t i) const { return *slot(i); }
  T& back() { return *slot(size_ - 1); }
  const T& back() const { return *slot(size_ - 1); }
  T* data() { return slot(0); }
  const T* data() const { return slot(0); }
  iterator begin() { return data(); }
  iterator end() { return data() + size_; }
  const_iterator begin() const { return data(); }
  const_iterator end() const { return data() + size_; }
  std::span<T> span() { return {data(), size_}; }
  std::span<const T> span() const { return {data(), size_}; }

 private:
  T* slot(std::size_t i) { return std::launder(reinterpret_cast<T*>(storage_)) + i; }
  const T* slot(std::size_t i) const { return std::launder(reinterpret_cast<const T*>(storage_)) + i; }

  alignas(T) unsigned char storage_[sizeof(T) * N];
  std::size_t size_ = 0;
  std::uint64_t overflows_ = 0;
};

}  // namespace commap
