// The .cmap map file: a versioned little-endian binary holding the model settings, the
// hyperparameters, the inducing pairs, the sufficient statistics, the posterior and optionally
// the readings, with a CRC-32 over the payload. Layout in README.md ("Map file").
// Not hot code: encoding and decoding allocate (strings, byte buffers).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "estimation/comm_map.hpp"

namespace commap::estimation {

// What the tools record next to the model.
// Version 2 adds the censored readings after the readings (README.md, "Map file"); version 1
// files (no censored readings) are still read.
inline constexpr std::uint32_t kMapFileVersion = 2;

struct MapMeta {
  double fit_time_ms = 0.0;      // wall time of the last fit, measured by the caller
  std::string env;               // the environment the map was fitted on (name or map.yaml)
  bool has_bounds = false;       // the environment's extent, for input checks
  double bounds[4] = {0, 0, 0, 0};  // xmin, ymin, xmax, ymax (metres)
  std::uint32_t version = kMapFileVersion;  // the file's format version (set on load; a save writes kMapFileVersion)
};

inline constexpr std::size_t kMapFileHeaderSize = 32;

class MapFileCodec {
 public:
  static std::vector<std::uint8_t> encode(const CommMap& map, const MapMeta& meta, bool with_readings);
  // Replaces `map`'s whole state with the file's, or an Error saying what is wrong (with the
  // byte offset); `map` is then left empty. (A Status, not a Result: the map is the caller's,
  // filled in place, as CommMap is large and sized once.)
  static Status decode(std::span<const std::uint8_t> bytes, CommMap& map, MapMeta& meta);
};

// File wrappers: an Error's message names the path.
Status save_map_file(const std::string& path, const CommMap& map, const MapMeta& meta, bool with_readings);
Status load_map_file(const std::string& path, CommMap& map, MapMeta& meta);

}  // namespace commap::estimation
