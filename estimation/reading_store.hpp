// The readings a robot keeps for refits and relays: a fixed-capacity store (kCapacity readings)
// with a fixed-size hash set of (robot, seq) ids, so a reading that arrives twice (relayed by
// two teammates, or in two merged maps) is never counted twice.
//
// Censored readings (polls without a reply, Reading::censored) are kept apart, up to
// kCensoredCapacity, in the same id space: readings() is the readings with a signal,
// censored() the others.
//
// Full policy: when the store holds kCapacity readings (or kCensoredCapacity censored ones) a
// new one is refused (add returns kFull and full_refusals() counts it); entries already stored
// are never replaced, so every map built from the store is the map of exactly the readings it
// reports. 32768 readings is six times what 6 robots collect in the seed paper's 30-minute
// mission; a poll goes unanswered about as often as it is answered there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "common/fixed_vector.hpp"
#include "common/rng.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

// Open-addressing set of 64-bit keys, capacity fixed at compile time (a power of two, kept at
// most half full by the store's capacity).
template <std::size_t N>
class FixedKeySet {
  static_assert((N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  // False if the key was already present (or the set is full, which the store prevents).
  bool insert(std::uint64_t key) {
    const std::uint64_t stored = key + 1;  // 0 marks an empty slot
    std::size_t i = hash(key) & (N - 1);
    for (std::size_t probe = 0; probe < N; ++probe, i = (i + 1) & (N - 1)) {
      if (slots_[i] == stored) return false;
      if (slots_[i] == 0) { slots_[i] = stored; ++size_; return true; }
    }
    return false;
  }
  bool contains(std::uint64_t key) const {
    const std::uint64_t stored = key + 1;
    std::size_t i = hash(key) & (N - 1);
    for (std::size_t probe = 0; probe < N; ++probe, i = (i + 1) & (N - 1)) {
      if (slots_[i] == stored) return true;
      if (slots_[i] == 0) return false;
    }
    return false;
  }
  void clear() { for (auto& s : slots_) s = 0; size_ = 0; }
  std::size_t size() const { return size_; }

 private:
  static std::size_t hash(std::uint64_t x) { return static_cast<std::size_t>(splitmix64_mix(x)); }
  std::uint64_t slots_[N] = {};
  std::size_t size_ = 0;
};

class ReadingStore {
 public:
  static constexpr std::size_t kCapacity = 32768;
  static constexpr std::size_t kCensoredCapacity = 32768;
  enum class AddResult { kAdded, kDuplicate, kFull, kInvalid };

  // kInvalid: a coordinate or the rssi (a censored reading's cutoff) is not finite.
  AddResult add(const Reading& r);
  bool contains(std::uint16_t robot, std::uint32_t seq) const { return ids_.contains(reading_key(robot, seq)); }
  void clear();

  std::size_t size() const { return readings_.size(); }
  bool empty() const { return readings_.empty(); }
  const Reading& operator[](std::size_t i) const { return readings_[i]; }
  std::span<const Reading> readings() const { return readings_.span(); }
  // The censored readings, in arrival order.
  std::size_t censored_size() const { return censored_.size(); }
  std::span<const Reading> censored() const { return censored_.span(); }

  std::uint64_t full_refusals() const { return full_refusals_; }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t invalid() const { return invalid_; }

 private:
  FixedVector<Reading, kCapacity> readings_;
  FixedVector<Reading, kCensoredCapacity> censored_;
  FixedKeySet<2 * (kCapacity + kCensoredCapacity)> ids_;
  std::uint64_t full_refusals_ = 0;
  std::uint64_t duplicates_ = 0;
  std::uint64_t invalid_ = 0;
};

bool is_valid(const Reading& r);
bool is_valid(const LocationPair& p);

}  // namespace commap::estimation
