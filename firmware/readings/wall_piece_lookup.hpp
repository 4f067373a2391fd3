// The communication map's view of the known map's wall pieces: estimation::WallPieceLookup
// implemented with planning::WallPieces (estimation/ may not include planning/, so the firmware
// joins the two, for the leaders' maps and for the tools above it). Built once from the grid
// the robots are given; crossed() allocates nothing.
#pragma once

#include <cstdint>
#include <span>

#include "estimation/wall_offsets.hpp"
#include "planning/wall_pieces.hpp"

namespace commap::firmware {

class GridWallPieces final : public estimation::WallPieceLookup {
 public:
  explicit GridWallPieces(const planning::OccupancyGrid& grid) : pieces_(grid) {}
  int crossed(const estimation::LocationPair& x, std::span<std::uint16_t> out) const override {
    return pieces_.crossed(x.src, x.dst, out);
  }
  const planning::WallPieces& pieces() const { return pieces_; }

 private:
  planning::WallPieces pieces_;
};

}  // namespace commap::firmware
