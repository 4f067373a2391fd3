// The robot's reading log (see reading_log.hpp).
#include "firmware/readings/reading_log.hpp"

#include <algorithm>

namespace commap::firmware {

ReadingLog::ReadingLog(std::span<const int> takers) : arrived_(std::make_unique<std::int64_t[]>(kEntries)) {
  slot_of_.fill(-1);
  std::size_t slot = 0;
  for (int id : takers) {
    if (id < 0 || id >= kMaxTakers || slot_of_[static_cast<std::size_t>(id)] >= 0 || slot >= index_.size()) continue;
    slot_of_[static_cast<std::size_t>(id)] = static_cast<int>(slot);
    index_[slot].at = std::make_unique<std::uint32_t[]>(kEntries);
    ++slot;
  }
}

ReadingLog::AddResult ReadingLog::add(const estimation::Reading& r, std::int64_t arrived) {
  const int slot = r.robot < kMaxTakers ? slot_of_[r.robot] : -1;
  if (slot < 0) return AddResult::kInvalid;
  const AddResult res = store_.add(r);
  if (res != AddResult::kAdded) return res;
  Index& ix = index_[static_cast<std::size_t>(slot)];
  // The store routed it by its flag: it is the last of that array.
  const std::uint32_t pos = r.censored ? kCensoredEntry | static_cast<std::uint32_t>(store_.censored_size() - 1)
                                       : static_cast<std::uint32_t>(store_.size() - 1);
  arrived_[arrival_slot(pos)] = arrived;
  // Insert in sequence order (usually at the end).
  std::size_t k = ix.n;
  while (k > 0 && entry(ix.at[k - 1]).seq > r.seq) {
    ix.at[k] = ix.at[k - 1];
    --k;
  }
  ix.at[k] = pos;
  ++ix.n;
  std::uint32_t& below = held_below_[r.robot];
  while (store_.contains(r.robot, below)) ++below;
  return res;
}

std::size_t ReadingLog::count_of(int robot) const {
  if (robot < 0 || robot >= kMaxTakers || slot_of_[static_cast<std::size_t>(robot)] < 0) return 0;
  return index_[static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(robot)])].n;
}

std::size_t ReadingLog::readings_of(int robot, std::uint32_t from, std::span<estimation::Reading> out,
                                    std::int64_t arrived_before) const {
  if (robot < 0 || robot >= kMaxTakers || slot_of_[static_cast<std::size_t>(robot)] < 0) return 0;
  const Index& ix = index_[static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(robot)])];
  const std::uint32_t* begin = ix.at.get();
  const std::uint32_t* end = begin + ix.n;
  const std::uint32_t* it =
      std::lower_bound(begin, end, from, [this](std::uint32_t e, std::uint32_t seq) { return entry(e).seq < seq; });
  std::size_t n = 0;
  for (; it != end && n < out.size() && arrived_[arrival_slot(*it)] < arrived_before; ++it) out[n++] = entry(*it);
  return n;
}

std::size_t ReadingLog::takers(std::span<int> out) const {
  std::size_t n = 0;
  for (int id = 0; id < kMaxTakers && n < out.size(); ++id) {
    const int slot = slot_of_[static_cast<std::size_t>(id)];
    if (slot >= 0 && index_[static_cast<std::size_t>(slot)].n > 0) out[n++] = id;
  }
  return n;
}

}  // namespace commap::firmware
