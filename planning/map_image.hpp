// Decoders for the images of ROS maps: PGM (P5 binary and P2 plain, 8 or 16 bit) written by
// hand, and PNG through libpng. They read from a byte buffer (so the fuzzer needs no files),
// bound every length by the bytes they have, and return an Error naming the input and the offset
// or field that is wrong.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "common/result.hpp"

namespace commap::planning {

// Pixels as they are in the file, before any map interpretation.
struct RasterImage {
  int width = 0;
  int height = 0;
  int channels = 1;   // 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA (palettes are expanded to RGB(A))
  int maxval = 255;   // every sample is in [0, maxval]: 255 for 8-bit, 65535 for 16-bit PNG
  // Row-major from the image's top row, channels interleaved: width * height * channels values.
  std::vector<std::uint16_t> samples;

  bool has_alpha() const { return channels == 2 || channels == 4; }
  std::uint16_t sample(int col, int row, int channel) const {
    return samples[(static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                    static_cast<std::size_t>(col)) * static_cast<std::size_t>(channels) +
                   static_cast<std::size_t>(channel)];
  }
};

struct ImageLimits {
  // Images with more pixels are refused before anything is allocated for them. 2^26 is a
  // 8192 x 8192 map (820 m square at 0.1 m); the fuzzer sets it lower.
  std::uint64_t max_pixels = std::uint64_t{1} << 26;
};

// `name` is only used in error messages (the file the bytes came from).
Result<RasterImage> decode_pgm(std::span<const std::uint8_t> bytes, std::string_view name,
                               ImageLimits limits = {});
Result<RasterImage> decode_png(std::span<const std::uint8_t> bytes, std::string_view name,
                               ImageLimits limits = {});
// Chooses the decoder by the file's magic bytes ("P5"/"P2" or the PNG signature), not its name.
Result<RasterImage> decode_image(std::span<const std::uint8_t> bytes, std::string_view name,
                                 ImageLimits limits = {});

}  // namespace commap::planning
