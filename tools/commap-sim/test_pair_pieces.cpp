// The test pairs' wall pieces, walked once (test_pair_pieces.hpp).
#include "tools/commap-sim/test_pair_pieces.hpp"

#include <algorithm>
#include <bit>
#include <tuple>

#include "common/rng.hpp"

namespace commap::sim {

std::size_t TestPairPieces::hash(const Key& k) {
  // The bits of the four coordinates, mixed (splitmix64's finaliser after each).
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  for (const double v : {k.ax, k.ay, k.bx, k.by})
    h = splitmix64_mix(h ^ (std::bit_cast<std::uint64_t>(v) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2)));
  return static_cast<std::size_t>(h);
}

std::size_t TestPairPieces::find(const Key& k) const {
  const std::size_t mask = table_.size() - 1;
  std::size_t i = hash(k) & mask;
  while (table_[i].used && !(table_[i].key == k)) i = (i + 1) & mask;
  return i;
}
TestPairPieces::Key TestPairPieces::key_of(const estimation::LocationPair& x) {
  const bool keep = std::tie(x.src.x, x.src.y) <= std::tie(x.dst.x, x.dst.y);
  const Vec2 a = keep ? x.src : x.dst, b = keep ? x.dst : x.src;
  return {a.x, a.y, b.x, b.y};
}

TestPairPieces::TestPairPieces(const planning::OccupancyGrid& grid, std::span<const estimation::LocationPair> pairs)
    : grid_pieces_(grid) {
  std::size_t size = 16;
  while (size < 2 * pairs.size()) size *= 2;
  table_.resize(size);
  for (const auto& p : pairs) {
    const Key k = key_of(p);
    Slot& s = table_[find(k)];
    if (s.used) continue;  // a pair given twice (or with its reverse)
    s.used = true;
    s.key = k;
    s.count = static_cast<std::uint8_t>(grid_pieces_.crossed(p, s.pieces));
    ++cached_;
  }
}

int TestPairPieces::crossed(const estimation::LocationPair& x, std::span<std::uint16_t> out) const {
  const Slot& s = table_[find(key_of(x))];
  if (!s.used) return grid_pieces_.crossed(x, out);
  // As the walk does: at most out.size() entries, the first along the segment.
  const int n = std::min(static_cast<int>(s.count), static_cast<int>(out.size()));
  std::copy_n(s.pieces.begin(), n, out.begin());
  return n;
}

}  // namespace commap::sim
