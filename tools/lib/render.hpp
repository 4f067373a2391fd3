// Pictures of maps: an RGB image type, the map drawn as free white / occupied black / unknown
// grey, a heat map of per-cell values with a colour scale of labelled ticks (a tiny built-in
// bitmap font), markers, and PNG output through libpng. Used by commap-world and the map tools.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"
#include "common/result.hpp"

namespace commap::tools {

using planning::OccupancyGrid;

// The largest picture the tools draw (64 Mpixel, 192 MB of RGB): a larger --scale on a large
// map is refused before anything is allocated.
inline constexpr std::int64_t kMaxRenderPixels = std::int64_t{1} << 26;
// Pixels of `stacked` maps of the grid at `scale` pixels per cell, one above the other.
inline std::int64_t render_pixels(const OccupancyGrid& grid, int scale, int stacked = 1) {
  return static_cast<std::int64_t>(grid.width()) * scale * static_cast<std::int64_t>(grid.height()) * scale * stacked;
}

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend constexpr bool operator==(Rgb, Rgb) = default;
};

inline constexpr Rgb kFreeColour{255, 255, 255};
inline constexpr Rgb kOccupiedColour{0, 0, 0};
inline constexpr Rgb kUnknownColour{160, 160, 160};
inline constexpr Rgb kNoReadingColour{214, 222, 232};  // free, but the signal is below the cutoff

class Image {
 public:
  Image(int width, int height, Rgb fill = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb at(int x, int y) const;               // (0, 0) is the top-left pixel
  void set(int x, int y, Rgb c);            // ignores pixels outside the image
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);  // [x0, x1) x [y0, y1)
  // Text in the built-in 5x7 font (digits, A-Z, a-z drawn as capitals except d and m, and
  // - . , : ; ( ) < > = / + % _ and space), each pixel `scale` pixels square; returns the width.
  int draw_text(int x, int y, std::string_view text, Rgb c, int scale = 1);
  static int text_width(std::string_view text, int scale = 1);
  const std::vector<std::uint8_t>& rgb() const { return rgb_; }  // row-major from the top, RGB

 private:
  int width_, height_;
  std::vector<std::uint8_t> rgb_;
};

// The viridis colour map at t in [0, 1] (clamped).
Rgb viridis(double t);

// The map, `scale` pixels per cell, north (increasing y) up.
Image render_map(const OccupancyGrid& grid, int scale = 1);

// Pixel of the map-frame point p in an image from render_map (or render_heat_map) at `scale`.
struct Pixel {
  int x = 0, y = 0;
};
Pixel pixel_of(const OccupancyGrid& grid, Vec2 p, int scale);

struct HeatStyle {
  double lo = -93.0;        // value drawn with the first colour; below it: "no reading" colour
  double hi = -30.0;        // value drawn with the last colour (anything above too)
  double tick_step = 10.0;  // labelled ticks at multiples of this
  std::string unit = "dBm";
  std::string below_label = "NO READING";  // legend of the colour for values below lo
  std::string title;        // drawn above the map when not empty
  int scale = 1;            // pixels per cell
};

// The map with `values` (one per cell, index as OccupancyGrid::index; NaN = nothing to draw)
// coloured over free cells, a title line, and a colour scale on the right with ticks, the `lo`
// level marked, and a swatch for values below it.
Image render_heat_map(const OccupancyGrid& grid, const std::vector<float>& values, const HeatStyle& style);

// Where render_heat_map puts the map's top-left pixel (add it to pixel_of's result).
Pixel heat_map_offset(const HeatStyle& style);

// A ring with a cross at pixel (x, y), drawn in two colours so that it shows on any background.
void draw_marker(Image& img, int x, int y, int radius);

// PNG bytes (8-bit RGB) and writing them to a file; errors name the file.
Result<std::vector<std::uint8_t>> encode_png(const Image& img);
Status write_png(const Image& img, const std::string& path);

}  // namespace commap::tools
