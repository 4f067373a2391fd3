// Reading store: validity checks, duplicate detection and the full policy (see the header).
#include "estimation/reading_store.hpp"

#include <cmath>

namespace commap::estimation {

bool is_valid(const LocationPair& p) {
  return std::isfinite(p.src.x) && std::isfinite(p.src.y) && std::isfinite(p.dst.x) && std::isfinite(p.dst.y);
}
bool is_valid(const Reading& r) { return is_valid(r.pair) && std::isfinite(r.rssi_dbm); }

ReadingStore::AddResult ReadingStore::add(const Reading& r) {
  if (!is_valid(r)) { ++invalid_; return AddResult::kInvalid; }
  if (ids_.contains(reading_key(r.robot, r.seq))) { ++duplicates_; return AddResult::kDuplicate; }
  auto& into = r.censored ? censored_ : readings_;
  if (into.full()) { ++full_refusals_; return AddResult::kFull; }
  (void)ids_.insert(reading_key(r.robot, r.seq));
  (void)into.push_back(r);
  return AddResult::kAdded;
}

void ReadingStore::clear() {
  readings_.clear();
  censored_.clear();
  ids_.clear();
}

}  // namespace commap::estimation
