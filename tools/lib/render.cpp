// Map pictures, heat maps with a labelled colour scale, and PNG output (see render.hpp).
#include "tools/lib/render.hpp"

#include "common/file_io.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

namespace commap::tools {

using namespace commap::planning;
namespace {

// 5x7 glyphs, one byte per row, bit 4 is the leftmost pixel.
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};
constexpr std::uint8_t b(const char (&s)[6]) {
  std::uint8_t v = 0;
  for (int i = 0; i < 5; ++i) v = static_cast<std::uint8_t>((v << 1) | (s[i] == '1' ? 1 : 0));
  return v;
}
#define G(ch, r0, r1, r2, r3, r4, r5, r6) Glyph{ch, {b(r0), b(r1), b(r2), b(r3), b(r4), b(r5), b(r6)}}
constexpr Glyph kFont[] = {
    G('0', "01110", "10001", "10011", "10101", "11001", "10001", "01110"),
    G('1', "00100", "01100", "00100", "00100", "00100", "00100", "01110"),
    G('2', "01110", "10001", "00001", "00010", "00100", "01000", "11111"),
    G('3', "11111", "00010", "00100", "00010", "00001", "10001", "01110"),
    G('4', "00010", "00110", "01010", "10010", "11111", "00010", "00010"),
    G('5', "11111", "10000", "11110", "00001", "00001", "10001", "01110"),
    G('6', "00110", "01000", "10000", "11110", "10001", "10001", "01110"),
    G('7', "11111", "00001", "00010", "00100", "01000", "01000", "01000"),
    G('8', "01110", "10001", "10001", "01110", "10001", "10001", "01110"),
    G('9', "01110", "10001", "10001", "01111", "00001", "00010", "01100"),
    G('A', "01110", "10001", "10001", "11111", "10001", "10001", "10001"),
    G('B', "11110", "10001", "10001", "11110", "10001", "10001", "11110"),
    G('C', "01110", "10001", "10000", "10000", "10000", "10001", "01110"),
    G('D', "11100", "10010", "10001", "10001", "10001", "10010", "11100"),
    G('E', "11111", "10000", "10000", "11110", "10000", "10000", "11111"),
    G('F', "11111", "10000", "10000", "11110", "10000", "10000", "10000"),
    G('G', "01110", "10001", "10000", "10111", "10001", "10001", "01111"),
    G('H', "10001", "10001", "10001", "11111", "10001", "10001", "10001"),
    G('I', "01110", "00100", "00100", "00100", "00100", "00100", "01110"),
    G('J', "00111", "00010", "00010", "00010", "00010", "10010", "01100"),
    G('K', "10001", "10010", "10100", "11000", "10100", "10010", "10001"),
    G('L', "10000", "10000", "10000", "10000", "10000", "10000", "11111"),
    G('M', "10001", "11011", "10101", "10101", "10001", "10001", "10001"),
    G('N', "10001", "10001", "11001", "10101", "10011", "10001", "10001"),
    G('O', "01110", "10001", "10001", "10001", "10001", "10001", "01110"),
    G('P', "11110", "10001", "10001", "11110", "10000", "10000", "10000"),
    G('Q', "01110", "10001", "10001", "10001", "10101", "10010", "01101"),
    G('R', "11110", "10001", "10001", "11110", "10100", "10010", "10001"),
    G('S', "01111", "10000", "10000", "01110", "00001", "00001", "11110"),
    G('T', "11111", "00100", "00100", "00100", "00100", "00100", "00100"),
    G('U', "10001", "10001", "10001", "10001", "10001", "10001", "01110"),
    G('V', "10001", "10001", "10001", "10001", "10001", "01010", "00100"),
    G('W', "10001", "10001", "10001", "10101", "10101", "10101", "01010"),
    G('X', "10001", "10001", "01010", "00100", "01010", "10001", "10001"),
    G('Y', "10001", "10001", "10001", "01010", "00100", "00100", "00100"),
    G('Z', "11111", "00001", "00010", "00100", "01000", "10000", "11111"),
    G('d', "00001", "00001", "01101", "10011", "10001", "10001", "01111"),
    G('m', "00000", "00000", "11010", "10101", "10101", "10001", "10001"),
    G('-', "00000", "00000", "00000", "11111", "00000", "00000", "00000"),
    G('.', "00000", "00000", "00000", "00000", "00000", "01100", "01100"),
    G(',', "00000", "00000", "00000", "00000", "01100", "00100", "01000"),
    G(':', "00000", "01100", "01100", "00000", "01100", "01100", "00000"),
    G(';', "00000", "01100", "01100", "00000", "01100", "00100", "01000"),
    G('(', "00010", "00100", "01000", "01000", "01000", "00100", "00010"),
    G(')', "01000", "00100", "00010", "00010", "00010", "00100", "01000"),
    G('<', "00010", "00100", "01000", "10000", "01000", "00100", "00010"),
    G('>', "01000", "00100", "00010", "00001", "00010", "00100", "01000"),
    G('=', "00000", "00000", "11111", "00000", "11111", "00000", "00000"),
    G('/', "00000", "00001", "00010", "00100", "01000", "10000", "00000"),
    G('+', "00000", "00100", "00100", "11111", "00100", "00100", "00000"),
    G('%', "11000", "11001", "00010", "00100", "01000", "10011", "00011"),
    G('_', "00000", "00000", "00000", "00000", "00000", "00000", "11111"),
    G(' ', "00000", "00000", "00000", "00000", "00000", "00000", "00000"),
    G('?', "01110", "10001", "00001", "00010", "00100", "00000", "00100"),
};
#undef G

const Glyph& glyph(char c) {
  if (c >= 'a' && c <= 'z' && c != 'd' && c != 'm') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kFont)
    if (g.c == c) return g;
  return kFont[sizeof kFont / sizeof kFont[0] - 1];  // '?'
}

constexpr int kAdvance = 6;  // 5 pixels and a gap
constexpr int kGlyphH = 7;

}  // namespace

Image::Image(int width, int height, Rgb fill)
    : width_(std::max(0, width)), height_(std::max(0, height)),
      rgb_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3) {
  for (std::size_t i = 0; i < rgb_.size(); i += 3) {
    rgb_[i] = fill.r;
    rgb_[i + 1] = fill.g;
    rgb_[i + 2] = fill.b;
  }
}

Rgb Image::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return {};
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)) * 3;
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)) * 3;
  rgb_[i] = c.r;
  rgb_[i + 1] = c.g;
  rgb_[i + 2] = c.b;
}

void Image::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(height_, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(width_, x1); ++x) set(x, y, c);
}

int Image::text_width(std::string_view text, int scale) {
  return text.empty() ? 0 : (static_cast<int>(text.size()) * kAdvance - 1) * scale;
}

int Image::draw_text(int x, int y, std::string_view text, Rgb c, int scale) {
  int cx = x;
  for (char ch : text) {
    const Glyph& g = glyph(ch);
    for (int r = 0; r < kGlyphH; ++r)
      for (int col = 0; col < 5; ++col)
        if (g.rows[static_cast<std::size_t>(r)] & (0x10 >> col)) {
          fill_rect(cx + col * scale, y + r * scale, cx + (col + 1) * scale, y + (r + 1) * scale, c);
        }
    cx += kAdvance * scale;
  }
  return text_width(text, scale);
}

Rgb viridis(double t) {
  static constexpr Rgb kAnchors[] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                     {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                     {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  constexpr int n = sizeof kAnchors / sizeof kAnchors[0];
  if (!(t > 0.0)) return kAnchors[0];  // also NaN
  if (t >= 1.0) return kAnchors[n - 1];
  const double s = t * (n - 1);
  const int i = static_cast<int>(s);
  const double f = s - i;
  auto mix = [f](std::uint8_t a, std::uint8_t bb) {
    return static_cast<std::uint8_t>(std::lround(a + (bb - a) * f));
  };
  return {mix(kAnchors[i].r, kAnchors[i + 1].r), mix(kAnchors[i].g, kAnchors[i + 1].g),
          mix(kAnchors[i].b, kAnchors[i + 1].b)};
}

namespace {

Rgb cell_colour(Cell c) {
  switch (c) {
    case Cell::kFree: return kFreeColour;
    case Cell::kOccupied: return kOccupiedColour;
    default: return kUnknownColour;
  }
}

// Draws the grid (with optional per-cell colours for free cells) at (ox, oy) in img.
template <class FreeColour>
void draw_grid(Image& img, const OccupancyGrid& grid, int scale, int ox, int oy, FreeColour&& free_colour) {
  for (int row = 0; row < grid.height(); ++row) {
    const int y = oy + (grid.height() - 1 - row) * scale;
    for (int col = 0; col < grid.width(); ++col) {
      const Cell c = grid.at({col, row});
      const Rgb colour = c == Cell::kFree ? free_colour(grid.index({col, row})) : cell_colour(c);
      img.fill_rect(ox + col * scale, y, ox + (col + 1) * scale, y + scale, colour);
    }
  }
}

}  // namespace

Image render_map(const OccupancyGrid& grid, int scale) {
  scale = std::max(1, scale);
  Image img(grid.width() * scale, grid.height() * scale);
  draw_grid(img, grid, scale, 0, 0, [](std::size_t) { return kFreeColour; });
  return img;
}

Pixel pixel_of(const OccupancyGrid& grid, Vec2 p, int scale) {
  const double fx = (p.x - grid.origin().x) / grid.resolution();
  const double fy = (p.y - grid.origin().y) / grid.resolution();
  return {static_cast<int>(std::floor(fx * scale)), static_cast<int>(std::floor((grid.height() - fy) * scale))};
}

namespace {
constexpr int kTextScale = 2;  // heat-map text: 10 x 14 pixel characters
constexpr int kMargin = 10;
int title_height(const HeatStyle& style) { return style.title.empty() ? 0 : kGlyphH * kTextScale + kMargin; }
}  // namespace

Pixel heat_map_offset(const HeatStyle& style) { return {kMargin, kMargin + title_height(style)}; }

Image render_heat_map(const OccupancyGrid& grid, const std::vector<float>& values, const HeatStyle& style) {
  const int scale = std::max(1, style.scale);
  constexpr int ts = kTextScale;
  constexpr int text_h = kGlyphH * ts;
  const int map_w = grid.width() * scale, map_h = grid.height() * scale;
  const int margin = kMargin;
  const int title_h = title_height(style);
  const int bar_w = 24;
  const int bar_top = margin + title_h + text_h + 14;  // the unit is written above the bar
  const int bar_h = std::max(160, map_h - text_h - 14 - (text_h + 16));
  const int legend_y = bar_top + bar_h + 12;
  const double lo = style.lo, hi = style.hi > style.lo ? style.hi : style.lo + 1.0;
  char buf[32];
  auto label = [&](double v) {
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  int label_w = Image::text_width(style.unit + "  ", ts);
  for (double v : {lo, hi, -100.0}) label_w = std::max(label_w, Image::text_width(label(v) + " CUTOFF", ts));
  const int bar_x = margin + map_w + 2 * margin;
  const int legend_w = bar_w + 8 + Image::text_width(style.below_label, ts);
  const int width = bar_x + std::max(bar_w + 8 + label_w, legend_w) + margin;
  const int height = std::max(margin + title_h + map_h, legend_y + text_h) + margin;
  Image img(width, height);

  if (!style.title.empty()) img.draw_text(margin, margin, style.title, {0, 0, 0}, ts);
  const int map_x = heat_map_offset(style).x, map_y = heat_map_offset(style).y;
  auto colour_of = [&](double v) { return viridis((v - lo) / (hi - lo)); };
  draw_grid(img, grid, scale, map_x, map_y, [&](std::size_t i) {
    const float v = i < values.size() ? values[i] : NAN;
    if (std::isnan(v)) return kFreeColour;
    if (v < lo) return kNoReadingColour;
    return colour_of(v);
  });
  // A thin frame around the map, so its edge shows where free cells touch it.
  img.fill_rect(map_x - 1, map_y - 1, map_x + map_w + 1, map_y, {90, 90, 90});
  img.fill_rect(map_x - 1, map_y + map_h, map_x + map_w + 1, map_y + map_h + 1, {90, 90, 90});
  img.fill_rect(map_x - 1, map_y, map_x, map_y + map_h, {90, 90, 90});
  img.fill_rect(map_x + map_w, map_y, map_x + map_w + 1, map_y + map_h, {90, 90, 90});

  // The colour scale: hi at the top, lo at the bottom.
  img.draw_text(bar_x, bar_top - text_h - 14, style.unit, {0, 0, 0}, ts);
  for (int y = 0; y < bar_h; ++y) {
    const double v = hi - (hi - lo) * y / (bar_h - 1);
    img.fill_rect(bar_x, bar_top + y, bar_x + bar_w, bar_top + y + 1, colour_of(v));
  }
  auto y_of = [&](double v) { return bar_top + static_cast<int>(std::lround((hi - v) / (hi - lo) * (bar_h - 1))); };
  const Rgb ink{0, 0, 0};
  const int lo_y = y_of(lo);
  if (style.tick_step > 0) {
    for (double v = std::ceil(lo / style.tick_step) * style.tick_step; v <= hi + 1e-9; v += style.tick_step) {
      const int y = y_of(v);
      if (std::abs(y - lo_y) < text_h + 2) continue;  // would overlap the lo label
      img.fill_rect(bar_x + bar_w, y, bar_x + bar_w + 6, y + 1, ink);
      img.draw_text(bar_x + bar_w + 8, y - text_h / 2, label(v), ink, ts);
    }
  }
  // The lo level (the cutoff): a heavier tick across the bar.
  img.fill_rect(bar_x - 3, lo_y - 1, bar_x + bar_w + 6, lo_y + 1, ink);
  img.draw_text(bar_x + bar_w + 8, lo_y - text_h / 2, label(lo) + " CUTOFF", ink, ts);
  // Swatch for values below lo.
  img.fill_rect(bar_x, legend_y, bar_x + bar_w, legend_y + text_h, kNoReadingColour);
  img.fill_rect(bar_x, legend_y, bar_x + bar_w, legend_y + 1, ink);
  img.fill_rect(bar_x, legend_y + text_h - 1, bar_x + bar_w, legend_y + text_h, ink);
  img.fill_rect(bar_x, legend_y, bar_x + 1, legend_y + text_h, ink);
  img.fill_rect(bar_x + bar_w - 1, legend_y, bar_x + bar_w, legend_y + text_h, ink);
  img.draw_text(bar_x + bar_w + 8, legend_y, style.below_label, ink, ts);
  return img;
}

void draw_marker(Image& img, int x, int y, int radius) {
  auto ring = [&](double half_width, Rgb c) {
    const int r = radius + 2;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (std::fabs(std::hypot(dx, dy) - radius) <= half_width) img.set(x + dx, y + dy, c);
  };
  auto cross = [&](int half_width, Rgb c) {
    for (int t = -radius; t <= radius; ++t)
      for (int k = -half_width; k <= half_width; ++k) {
        img.set(x + t, y + k, c);
        img.set(x + k, y + t, c);
      }
  };
  const Rgb halo{255, 255, 255}, red{220, 20, 60};
  ring(1.5, halo);
  cross(1, halo);
  ring(0.6, red);
  cross(0, red);
}

namespace {

struct PngSink {
  std::vector<std::uint8_t>* out;
};

void png_write_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  sink->out->insert(sink->out->end(), data, data + n);
}
void png_flush_nothing(png_structp) {}

// libpng reports errors by longjmp: nothing with a destructor is created after setjmp here.
bool encode_png_raw(const Image& img, std::vector<std::uint8_t>& out, std::vector<png_bytep>& rows, char* err,
                    std::size_t err_size) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) {
    std::snprintf(err, err_size, "libpng: cannot create a write struct");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(err, err_size, "libpng: cannot create an info struct");
    return false;
  }
  PngSink sink{&out};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::snprintf(err, err_size, "libpng failed while encoding");
    return false;
  }
  png_set_write_fn(png, &sink, &png_write_bytes, &png_flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width()), static_cast<png_uint_32>(img.height()), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

Result<std::vector<std::uint8_t>> encode_png(const Image& img) {
  if (img.width() <= 0 || img.height() <= 0) return Error{"cannot encode an empty image as PNG"};
  std::vector<std::uint8_t> out;
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.height()));
  auto* base = const_cast<std::uint8_t*>(img.rgb().data());
  for (int y = 0; y < img.height(); ++y) rows[static_cast<std::size_t>(y)] = base + static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width()) * 3;
  char err[128] = {};
  if (!encode_png_raw(img, out, rows, err, sizeof err)) return Error{err};
  return out;
}

Status write_png(const Image& img, const std::string& path) {
  auto bytes = encode_png(img);
  if (!bytes.ok()) return Error{path + ": " + bytes.error().message};
  // Through a temporary file and a rename: a full disk leaves the old picture, not half a PNG.
  if (Status s = write_file_atomic(path, bytes.value()); !s) return Error{"cannot write: " + s.error().message};
  return Done{};
}

}  // namespace commap::tools
