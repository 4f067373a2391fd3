// The wall pieces of the team map's test pairs, walked once: the simulator predicts the same
// 10000 test pairs every 30 s, and walking each segment through the grid again (for the wall
// offsets, estimation/wall_offsets.hpp) was a tenth of a 6-robot mission's time. Any other pair
// (a reading, a pixel of the picture) is walked as GridWallPieces walks it.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "estimation/wall_offsets.hpp"
#include "firmware/readings/wall_piece_lookup.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/wall_pieces.hpp"

namespace commap::sim {

class TestPairPieces final : public estimation::WallPieceLookup {
 public:
  // Labels `grid`'s pieces and walks every pair of `pairs` (it allocates; lookups do not).
  TestPairPieces(const planning::OccupancyGrid& grid, std::span<const estimation::LocationPair> pairs);
  int crossed(const estimation::LocationPair& x, std::span<std::uint16_t> out) const override;
  std::size_t cached() const { return cached_; }

 private:
  // A pair's ends in the order the walk takes them (the lexicographically smaller first), so a
  // pair and its reverse are one key, as crossed() gives them one list.
  struct Key {
    double ax, ay, bx, by;
    bool operator==(const Key&) const = default;
  };
  // A slot of the table: open addressing, linear probing, at most half full (a lookup reads
  // one or two slots, inline, instead of a chain of nodes).
  struct Slot {
    Key key{};
    bool used = false;
    std::uint8_t count = 0;
    std::array<std::uint16_t, planning::WallPieces::kMaxCrossed> pieces{};
  };
  static Key key_of(const estimation::LocationPair& x);
  static std::size_t hash(const Key& k);
  // The slot holding k, or the empty slot where it would go.
  std::size_t find(const Key& k) const;

  firmware::GridWallPieces grid_pieces_;
  std::vector<Slot> table_;  // a power of two long
  std::size_t cached_ = 0;
};

}  // namespace commap::sim
