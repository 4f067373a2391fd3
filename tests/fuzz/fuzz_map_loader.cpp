// libFuzzer target: the map loader's parsers from memory (planning/map_image.hpp,
// planning/map_loader.hpp). The bytes are decoded as a PGM, as a PNG and by magic number, and read
// as map YAML text. Any input must give a value or an Error with a message, never a crash; a
// decoded image must be consistent and classify into a grid of its size in every mode.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "planning/map_loader.hpp"

using namespace commap::planning;
using commap::Result;  // common/result.hpp (it left planning:: for common/)

namespace {

void check_image(const Result<RasterImage>& r) {
  if (!r.ok()) {
    if (r.error().message.empty()) std::abort();
    return;
  }
  const RasterImage& img = r.value();
  if (img.width < 1 || img.height < 1 || img.channels < 1 || img.channels > 4 || img.maxval < 1 ||
      img.samples.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) *
                                 static_cast<std::size_t>(img.channels)) {
    std::abort();
  }
  for (std::uint16_t s : img.samples)
    if (s > img.maxval) std::abort();
  MapInfo info;
  for (MapMode mode : {MapMode::kTrinary, MapMode::kScale, MapMode::kRaw}) {
    info.mode = mode;
    info.negate = mode == MapMode::kScale;
    const OccupancyGrid g = grid_from_image(img, info);
    if (g.width() != img.width || g.height() != img.height) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  ImageLimits limits;
  limits.max_pixels = 1u << 20;  // keeps each run small; the checks are the same at any limit
  check_image(decode_pgm(bytes, "fuzz.pgm", limits));
  check_image(decode_png(bytes, "fuzz.png", limits));
  check_image(decode_image(bytes, "fuzz.img", limits));
  const auto info = parse_map_yaml(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz/map.yaml");
  if (info.ok()) {
    const MapInfo& i = info.value();
    if (!(i.resolution > 0) || !(i.free_thresh >= 0 && i.free_thresh <= i.occupied_thresh && i.occupied_thresh <= 1) ||
        i.image.empty()) {
      std::abort();
    }
  } else if (info.error().message.empty()) {
    std::abort();
  }
  return 0;
}
