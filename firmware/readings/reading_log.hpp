// Every reading a robot holds, its own and those relayed to it, each once by its (robot, seq)
// id, censored readings (polls without a reply) among them in the same id space; and what
// relay needs: for each taker, the sequence below which every reading is held (the
// summary a robot sends), and the readings of a taker from a given sequence on (what a peer with
// that summary lacks). Fixed memory; add and lookups never allocate.
#pragma once

#include <array>
#include <cstddef>
#include <climits>
#include <cstdint>
#include <memory>
#include <span>

#include "common/capacities.hpp"
#include "estimation/reading_store.hpp"
#include "estimation/types.hpp"
#include "firmware/mission/config.hpp"

namespace commap::firmware {

class ReadingLog {
 public:
  static constexpr std::size_t kCapacity = estimation::ReadingStore::kCapacity;
  static constexpr std::size_t kCensoredCapacity = estimation::ReadingStore::kCensoredCapacity;
  // Entries of both kinds, which the per-taker index and the arrival times cover.
  static constexpr std::size_t kEntries = kCapacity + kCensoredCapacity;
  // Takers are robot ids 0..kMaxTakers-1 (the wire's range).
  static constexpr int kMaxTakers = static_cast<int>(capacity::kRobotIds);

  // The robots whose readings it keeps (the team; at most kMaxTeam): their indices are sized
  // here, once.
  explicit ReadingLog(std::span<const int> takers);
  using AddResult = estimation::ReadingStore::AddResult;
  // kInvalid also for a taker outside the team. `arrived` is when it reached this robot
  // (any monotonic unit; relay compares it with when a teammate's summary came).
  AddResult add(const estimation::Reading& r, std::int64_t arrived = 0);

  // The readings with a signal (the store's readings(); what size() counts).
  std::size_t size() const { return store_.size(); }
  std::span<const estimation::Reading> readings() const { return store_.readings(); }
  // The censored readings, in arrival order (both arrays only grow, so a count taken earlier
  // still bounds a valid prefix).
  std::size_t censored_size() const { return store_.censored_size(); }
  std::span<const estimation::Reading> censored() const { return store_.censored(); }
  bool contains(std::uint16_t robot, std::uint32_t seq) const { return store_.contains(robot, seq); }
  // Every reading of `robot` with seq below this is held (censored or not).
  std::uint32_t held_below(int robot) const {
    return robot >= 0 && robot < kMaxTakers ? held_below_[static_cast<std::size_t>(robot)] : 0;
  }
  // Readings of `robot` held, censored ones included.
  std::size_t count_of(int robot) const;
  // Writes into out the readings of `robot` (censored ones included, with their flag) with
  // seq >= from, in sequence order, starting at the
  // first such, and stopping before the first that arrived at or after `arrived_before`;
  // returns how many.
  std::size_t readings_of(int robot, std::uint32_t from, std::span<estimation::Reading> out,
                          std::int64_t arrived_before = INT64_MAX) const;
  // Takers of which at least one reading is held, ascending.
  std::size_t takers(std::span<int> out) const;

  const estimation::ReadingStore& store() const { return store_; }

 private:
  estimation::ReadingStore store_;
  // An entry names a reading in either of the store's arrays: the index into readings(), or
  // kCensoredEntry plus the index into censored(). Arrival times are kept per entry at
  // arrival_slot(entry): readings first, then censored ones.
  static constexpr std::uint32_t kCensoredEntry = 0x8000'0000u;
  static_assert(kCapacity < kCensoredEntry && kCensoredCapacity < kCensoredEntry);
  const estimation::Reading& entry(std::uint32_t e) const {
    return (e & kCensoredEntry) != 0 ? store_.censored()[e & ~kCensoredEntry] : store_[e];
  }
  static std::size_t arrival_slot(std::uint32_t e) {
    return (e & kCensoredEntry) != 0 ? kCapacity + (e & ~kCensoredEntry) : e;
  }
  // Per taker, entries in sequence order (a reading arriving out of order is inserted: relays
  // deliver mostly in order, so the shift is short).
  struct Index {
    std::unique_ptr<std::uint32_t[]> at;  // kEntries entries, allocated at construction
    std::size_t n = 0;
  };
  std::array<Index, kMaxTeam> index_;
  std::array<int, kMaxTakers> slot_of_;  // taker id -> index_ slot, -1 not in the team
  std::array<std::uint32_t, kMaxTakers> held_below_{};
  std::unique_ptr<std::int64_t[]> arrived_;  // kEntries, at arrival_slot(entry)
};

}  // namespace commap::firmware
