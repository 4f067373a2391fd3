// Tests of the map pictures (planning/render.hpp): cell colours and orientation, the font, the
// heat map with its colour scale, and PNG output read back through the project's PNG decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "planning/map_image.hpp"
#include "tools/lib/render.hpp"

namespace commap::tools {
namespace {

using namespace commap::planning;

OccupancyGrid small_map() {
  OccupancyGrid g(6, 4, 0.5, {-1.0, 2.0}, Cell::kFree);
  g.set({0, 0}, Cell::kOccupied);  // bottom-left
  g.set({5, 3}, Cell::kUnknown);   // top-right
  return g;
}

TEST(RenderMap, ColoursAndNorthUp) {
  const Image img = render_map(small_map(), 2);
  ASSERT_EQ(img.width(), 12);
  ASSERT_EQ(img.height(), 8);
  EXPECT_EQ(img.at(0, 7), kOccupiedColour);  // map row 0 is the image's last row
  EXPECT_EQ(img.at(1, 6), kOccupiedColour);
  EXPECT_EQ(img.at(2, 7), kFreeColour);
  EXPECT_EQ(img.at(11, 0), kUnknownColour);
  EXPECT_EQ(img.at(5, 3), kFreeColour);
  // The centre of cell (0, 0) is at (-0.75, 2.25) in the map frame.
  const Pixel p = pixel_of(small_map(), {-0.75, 2.25}, 2);
  EXPECT_EQ(p.x, 1);
  EXPECT_EQ(p.y, 7);
}

TEST(RenderText, GlyphPixels) {
  Image img(20, 10);
  const Rgb ink{1, 2, 3};
  EXPECT_EQ(img.draw_text(1, 1, "1", ink), 5);
  // "1": 00100 on the first row, 01110 on the last.
  EXPECT_EQ(img.at(3, 1), ink);
  EXPECT_EQ(img.at(2, 1), kFreeColour);
  EXPECT_EQ(img.at(2, 7), ink);
  EXPECT_EQ(img.at(4, 7), ink);
  EXPECT_EQ(img.at(5, 7), kFreeColour);
  EXPECT_EQ(Image::text_width("-93 dBm", 2), (7 * 6 - 1) * 2);
  // Unknown characters draw as '?', lower case as capitals.
  Image a(10, 10), q(10, 10), upper(10, 10), lower(10, 10);
  a.draw_text(0, 0, "~", ink);
  q.draw_text(0, 0, "?", ink);
  EXPECT_EQ(a.rgb(), q.rgb());
  upper.draw_text(0, 0, "K", ink);
  lower.draw_text(0, 0, "k", ink);
  EXPECT_EQ(upper.rgb(), lower.rgb());
}

TEST(Viridis, EndsAndClamping) {
  EXPECT_EQ(viridis(0.0), (Rgb{68, 1, 84}));
  EXPECT_EQ(viridis(1.0), (Rgb{253, 231, 37}));
  EXPECT_EQ(viridis(-3.0), viridis(0.0));
  EXPECT_EQ(viridis(7.0), viridis(1.0));
  EXPECT_EQ(viridis(NAN), viridis(0.0));
  EXPECT_EQ(viridis(0.5), (Rgb{33, 144, 141}));
}

TEST(RenderHeatMap, CellsScaleAndLegend) {
  OccupancyGrid g(40, 30, 0.1, {0, 0}, Cell::kFree);
  g.set({3, 3}, Cell::kOccupied);
  std::vector<float> v(g.cells().size(), NAN);
  v[g.index({10, 10})] = -30.0f;  // top of the scale
  v[g.index({11, 10})] = -93.0f;  // exactly the cutoff: first colour
  v[g.index({12, 10})] = -95.0f;  // below: no reading
  v[g.index({3, 3})] = -50.0f;    // occupied: stays black
  HeatStyle style;
  style.lo = -93;
  style.hi = -30;
  style.scale = 4;
  style.title = "TEST";
  const Image img = render_heat_map(g, v, style);
  const Pixel at = heat_map_offset(style);
  auto cell_px = [&](int col, int row) {
    return img.at(at.x + col * 4 + 1, at.y + (g.height() - 1 - row) * 4 + 1);
  };
  EXPECT_EQ(cell_px(10, 10), viridis(1.0));
  EXPECT_EQ(cell_px(11, 10), viridis(0.0));
  EXPECT_EQ(cell_px(12, 10), kNoReadingColour);
  EXPECT_EQ(cell_px(3, 3), kOccupiedColour);
  EXPECT_EQ(cell_px(20, 20), kFreeColour);
  // The colour bar right of the map: a column that runs from the top colour down to (nearly,
  // the cutoff tick covers the last rows) the bottom colour.
  auto near = [](Rgb a, Rgb b) {
    return std::abs(a.r - b.r) <= 4 && std::abs(a.g - b.g) <= 4 && std::abs(a.b - b.b) <= 4;
  };
  const int map_right = at.x + g.width() * 4;
  bool found = false;
  for (int x = map_right; x < img.width() && !found; ++x) {
    int top = -1, bottom = -1;
    for (int y = 0; y < img.height(); ++y) {
      if (img.at(x, y) == viridis(1.0) && top < 0) top = y;
      if (near(img.at(x, y), viridis(0.0))) bottom = y;
    }
    found = top >= 0 && bottom > top + 100;
  }
  EXPECT_TRUE(found) << "no colour bar";
  // Labels: dark pixels to the right of the bar.
  int dark = 0;
  for (int x = map_right + 60; x < img.width(); ++x)
    for (int y = 0; y < img.height(); ++y) dark += img.at(x, y) == Rgb{0, 0, 0};
  EXPECT_GT(dark, 200);
}

TEST(Png, RoundTripThroughTheDecoder) {
  Image img(7, 5, {10, 20, 30});
  img.set(6, 4, {200, 100, 50});
  auto bytes = encode_png(img);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  auto back = decode_png(bytes.value(), "mem.png");
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back.value().width, 7);
  ASSERT_EQ(back.value().height, 5);
  ASSERT_EQ(back.value().channels, 3);
  EXPECT_EQ(back.value().sample(0, 0, 2), 30);
  EXPECT_EQ(back.value().sample(6, 4, 0), 200);
  EXPECT_EQ(back.value().sample(6, 4, 1), 100);
}

TEST(Png, WriteErrorsNameTheFile) {
  const Status s = write_png(Image(2, 2), "no/such/dir/x.png");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("no/such/dir/x.png"), std::string::npos) << s.error().message;
  EXPECT_FALSE(encode_png(Image(0, 3)).ok());
  const std::string path = (std::filesystem::temp_directory_path() / "commap-render-test.png").string();
  ASSERT_TRUE(write_png(render_map(small_map()), path).ok());
  EXPECT_GT(std::filesystem::file_size(path), 20u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace commap::tools
