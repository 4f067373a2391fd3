// Tests of the ROS map loader and writer: the hand-made maps in tests/planning/data, PGM and PNG
// variants made here, every bad input, and the real maps of ../shared/maps when present.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "planning/map_loader.hpp"

namespace commap::planning {
namespace {

namespace fs = std::filesystem;
const std::string kData = "tests/planning/data/";

// A scratch folder for files a test writes, removed at the end.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / ("commap_map_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~TempDir() { std::error_code ec; fs::remove_all(path_, ec); }
  std::string file(const std::string& name, const std::string& content) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  std::string file(const std::string& name, const std::vector<std::uint8_t>& bytes) const {
    return file(name, std::string(bytes.begin(), bytes.end()));
  }
  std::string path(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

std::string yaml_for(const std::string& image, const std::string& extra = "", double occ = 0.65, double fre = 0.196) {
  return "image: " + image + "\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: " +
         std::to_string(occ) + "\nfree_thresh: " + std::to_string(fre) + "\n" + extra;
}

// PNG bytes through libpng's simplified writer; `format` is a PNG_FORMAT_* value.
std::vector<std::uint8_t> make_png(int w, int h, png_uint_32 format, const void* pixels,
                                   const void* colormap = nullptr, int colormap_entries = 0) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(w);
  image.height = static_cast<png_uint_32>(h);
  image.format = format;
  image.colormap_entries = static_cast<png_uint_32>(colormap_entries);
  png_alloc_size_t size = 0;
  EXPECT_TRUE(png_image_write_get_memory_size(image, size, 0, pixels, 0, colormap));
  std::vector<std::uint8_t> out(size);
  EXPECT_TRUE(png_image_write_to_memory(&image, out.data(), &size, 0, pixels, 0, colormap)) << image.message;
  out.resize(size);
  return out;
}

std::string cells_of(const OccupancyGrid& g) {  // top row first, '.' free '#' occupied '?' unknown
  std::string s;
  for (int row = g.height() - 1; row >= 0; --row) {
    for (int col = 0; col < g.width(); ++col) {
      const Cell c = g.at({col, row});
      s += c == Cell::kFree ? '.' : c == Cell::kOccupied ? '#' : '?';
    }
    s += '\n';
  }
  return s;
}

Result<LoadedMap> load_image(const TempDir& dir, const std::vector<std::uint8_t>& image, const std::string& extra = "",
                             double occ = 0.65, double fre = 0.196) {
  dir.file("m.img", image);
  return load_map(dir.file("m.yaml", yaml_for("m.img", extra, occ, fre)));
}

TEST(MapLoader, LoadsHandMadePgmWithRowFlipThresholdsAndUnknown) {
  auto m = load_map(kData + "tiny.yaml");
  ASSERT_TRUE(m.ok()) << m.error().message;
  const OccupancyGrid& g = m.value().grid;
  EXPECT_EQ(g.width(), 4);
  EXPECT_EQ(g.height(), 3);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.5);
  EXPECT_DOUBLE_EQ(g.origin().x, 1.0);
  EXPECT_DOUBLE_EQ(g.origin().y, -2.0);
  // Image top row (0 254 205 254) is map row 2; 100 gives occ 0.61: between the thresholds.
  EXPECT_EQ(cells_of(g), "#.?.\n...#\n?...\n");
  EXPECT_EQ(g.at({0, 2}), Cell::kOccupied);
  EXPECT_EQ(g.at({0, 0}), Cell::kUnknown);
  EXPECT_EQ(m.value().info.image_path, kData + "tiny.pgm");
  EXPECT_EQ(m.value().info.mode, MapMode::kTrinary);
}

TEST(MapLoader, NegateInvertsBeforeThresholds) {
  auto m = load_map(kData + "tiny_negate.yaml");
  ASSERT_TRUE(m.ok()) << m.error().message;
  // 0 -> 255 free; 254 -> 1 occupied; 205 -> 50, occ 0.80 occupied; 100 -> 155, occ 0.39 unknown.
  EXPECT_EQ(cells_of(m.value().grid), ".###\n###.\n?###\n");
}

TEST(MapLoader, BinaryAndPlainPgmAgree) {
  TempDir dir;
  const std::string p5 = std::string("P5 4 3 255\n") + std::string("\x00\xfe\xcd\xfe\xfe\xfe\xfe\x00\x64\xfe\xfe\xfe", 12);
  auto m = load_image(dir, std::vector<std::uint8_t>(p5.begin(), p5.end()));
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(cells_of(m.value().grid), "#.?.\n...#\n?...\n");
}

TEST(MapLoader, SixteenBitAndSmallMaxvalPgmAreScaled) {
  TempDir dir;
  // 16-bit big-endian: 0 occupied, 65535 free, 52685 (= 205 * 257) unknown.
  const std::string p16 = std::string("P5\n3 1\n65535\n") + std::string("\x00\x00\xff\xff\xcd\xcd", 6);
  auto m = load_image(dir, std::vector<std::uint8_t>(p16.begin(), p16.end()));
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(cells_of(m.value().grid), "#.?\n");
  // maxval 15: 15 is white (free), 0 black, 8 is 136/255 -> occ 0.47 unknown.
  const std::string p4 = "P2\n3 1\n15\n15 0 8\n";
  auto m2 = load_image(dir, std::vector<std::uint8_t>(p4.begin(), p4.end()));
  ASSERT_TRUE(m2.ok()) << m2.error().message;
  EXPECT_EQ(cells_of(m2.value().grid), ".#?\n");
}

TEST(MapLoader, ThresholdsAreStrict) {
  TempDir dir;
  // occ = 1 is not > 1, occ = 0 is not < 0: with thresholds 1 and 0 both extremes are unknown.
  const std::string pgm = "P2 2 1 255 0 255\n";
  auto m = load_image(dir, std::vector<std::uint8_t>(pgm.begin(), pgm.end()), "", 1.0, 0.0);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(cells_of(m.value().grid), "??\n");
  // 0.5 exactly between two pixel values: 127 -> occ 0.502 occupied, 128 -> occ 0.498 free.
  const std::string pgm2 = "P2 2 1 255 127 128\n";
  auto m2 = load_image(dir, std::vector<std::uint8_t>(pgm2.begin(), pgm2.end()), "", 0.5, 0.5);
  ASSERT_TRUE(m2.ok()) << m2.error().message;
  EXPECT_EQ(cells_of(m2.value().grid), "#.\n");
}

TEST(MapLoader, PngColourTypesAverageTheChannels) {
  TempDir dir;
  // Row: white, black, gray 205, mixed colour averaging to 170 (occ 0.33, unknown).
  const std::uint8_t gray[] = {255, 0, 205, 170};
  const std::uint8_t ga[] = {255, 255, 0, 255, 205, 255, 170, 255};  // opaque
  const std::uint8_t rgb[] = {255, 255, 255, 0, 0, 0, 205, 205, 205, 255, 0, 255};
  const std::uint8_t rgba[] = {255, 255, 255, 255, 0, 0, 0, 255, 205, 205, 205, 255, 255, 0, 255, 255};
  const std::uint8_t palette[] = {255, 255, 255, 0, 0, 0, 205, 205, 205, 255, 0, 255};
  const std::uint8_t indices[] = {0, 1, 2, 3};
  // Trinary mode averages alpha in (map_server does), so with opaque alpha = 255 the averages
  // shift. Both map_servers count a grey sample as three colours, so GA averages as (3g + a)/4,
  // the same as RGBA: black (0+0+0+255)/4 -> occ 0.75 occupied, gray 205 -> 217.5 free, 170 (or
  // the colour) -> 191.25 unknown.
  struct Case { const char* name; std::vector<std::uint8_t> png; std::string want; std::string mode; };
  const Case cases[] = {
      {"gray", make_png(4, 1, PNG_FORMAT_GRAY, gray), ".#??\n", ""},
      {"rgb", make_png(4, 1, PNG_FORMAT_RGB, rgb), ".#??\n", ""},
      {"palette", make_png(4, 1, PNG_FORMAT_RGB_COLORMAP, indices, palette, 4), ".#??\n", ""},
      {"gray+alpha trinary", make_png(4, 1, PNG_FORMAT_GA, ga), ".#.?\n", ""},
      {"rgba trinary", make_png(4, 1, PNG_FORMAT_RGBA, rgba), ".#.?\n", ""},
      {"gray+alpha scale", make_png(4, 1, PNG_FORMAT_GA, ga), ".#??\n", "mode: scale\n"},
      {"rgba scale", make_png(4, 1, PNG_FORMAT_RGBA, rgba), ".#??\n", "mode: scale\n"},
  };
  for (const Case& c : cases) {
    auto m = load_image(dir, c.png, c.mode);
    ASSERT_TRUE(m.ok()) << c.name << ": " << m.error().message;
    EXPECT_EQ(cells_of(m.value().grid), c.want) << c.name;
  }
}

TEST(MapLoader, SixteenBitPngAndTransparencyInScaleMode) {
  TempDir dir;
  const std::uint16_t gray16[] = {65535, 0, 52685};
  auto m = load_image(dir, make_png(3, 1, PNG_FORMAT_LINEAR_Y, gray16));
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(cells_of(m.value().grid), ".#?\n");
  // A fully transparent white pixel: trinary averages alpha in (191 -> occ 0.25, unknown); scale
  // ignores alpha for the value (255, free).
  const std::uint8_t rgba[] = {255, 255, 255, 0};
  auto t = load_image(dir, make_png(1, 1, PNG_FORMAT_RGBA, rgba));
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(cells_of(t.value().grid), "?\n");
  auto s = load_image(dir, make_png(1, 1, PNG_FORMAT_RGBA, rgba), "mode: scale\n");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(cells_of(s.value().grid), ".\n");
}

TEST(MapLoader, RawModeReadsOccupancyPercent) {
  TempDir dir;
  // 0 free, 100 occupied, 50 between thresholds, 101 and 255 (ROS's -1) unknown.
  const std::string pgm = "P2 5 1 255 0 100 50 101 255\n";
  auto m = load_image(dir, std::vector<std::uint8_t>(pgm.begin(), pgm.end()), "mode: raw\n");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m.value().info.mode, MapMode::kRaw);
  EXPECT_EQ(cells_of(m.value().grid), ".#???\n");
}

// Each bad input: the error names the file and the field (or the image and its problem).
struct BadCase {
  const char* file;
  std::vector<std::string> must_mention;
};

TEST(MapLoader, EveryBadHandMadeFileIsAClearError) {
  const BadCase cases[] = {
      {"missing_image.yaml", {"missing_image.yaml", "'image'", "no_such_image.pgm", "No such file"}},
      {"bad_syntax.yaml", {"bad_syntax.yaml", "bad YAML", "line"}},
      {"missing_resolution.yaml", {"missing_resolution.yaml", "'resolution'", "missing"}},
      {"negative_resolution.yaml", {"negative_resolution.yaml", "'resolution'", "> 0", "-0.5"}},
      {"thresholds_out_of_order.yaml", {"thresholds_out_of_order.yaml", "'free_thresh'", "occupied_thresh"}},
      {"threshold_above_one.yaml", {"threshold_above_one.yaml", "'occupied_thresh'", "[0, 1]", "1.5"}},
      {"bad_mode.yaml", {"bad_mode.yaml", "'mode'", "unsupported", "trinery"}},
      {"truncated.yaml", {"truncated.yaml", "'image'", "truncated.pgm", "truncated", "12 bytes"}},
      {"malformed.yaml", {"malformed.yaml", "'image'", "malformed.pgm", "maxval"}},
      {"no_such_map.yaml", {"no_such_map.yaml", "cannot open"}},
  };
  for (const BadCase& c : cases) {
    auto m = load_map(kData + c.file);
    ASSERT_FALSE(m.ok()) << c.file;
    for (const std::string& s : c.must_mention) {
      EXPECT_NE(m.error().message.find(s), std::string::npos) << c.file << ": '" << m.error().message
                                                              << "' does not mention '" << s << "'";
    }
  }
}

TEST(MapLoader, MoreBadYamlFieldsAreNamed) {
  struct Case { std::string yaml; std::string field; };
  const std::string base = "image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  auto without = [&](const std::string& key) {
    std::string out;
    std::size_t start = 0;
    while (start < base.size()) {
      const std::size_t end = base.find('\n', start);
      const std::string line = base.substr(start, end - start);
      if (line.rfind(key + ":", 0) != 0) out += line + "\n";
      start = end + 1;
    }
    return out;
  };
  const Case cases[] = {
      {without("image"), "'image'"},
      {without("origin"), "'origin'"},
      {without("negate"), "'negate'"},
      {without("occupied_thresh"), "'occupied_thresh'"},
      {without("free_thresh"), "'free_thresh'"},
      {without("resolution") + "resolution: abc\n", "'resolution'"},
      {without("resolution") + "resolution: 0\n", "'resolution'"},
      {without("resolution") + "resolution: .nan\n", "'resolution'"},
      {without("origin") + "origin: [1, 2]\n", "'origin'"},
      {without("origin") + "origin: [1, x, 0]\n", "'origin'"},
      {without("origin") + "origin: 5\n", "'origin'"},
      {without("negate") + "negate: 2\n", "'negate'"},
      {without("free_thresh") + "free_thresh: -0.1\n", "'free_thresh'"},
      {without("image") + "image: [a, b]\n", "'image'"},
      {base + "mode: [scale]\n", "'mode'"},
  };
  for (const Case& c : cases) {
    auto info = parse_map_yaml(c.yaml, "dir/m.yaml");
    ASSERT_FALSE(info.ok()) << c.yaml;
    EXPECT_NE(info.error().message.find("dir/m.yaml"), std::string::npos) << info.error().message;
    EXPECT_NE(info.error().message.find(c.field), std::string::npos) << info.error().message;
  }
  EXPECT_FALSE(parse_map_yaml("just a scalar", "m.yaml").ok());
  EXPECT_FALSE(parse_map_yaml("", "m.yaml").ok());
  EXPECT_FALSE(parse_map_yaml("- a\n- b\n", "m.yaml").ok());
  auto as_bool = parse_map_yaml(without("negate") + "negate: true\n", "dir/m.yaml");
  ASSERT_TRUE(as_bool.ok()) << as_bool.error().message;
  EXPECT_TRUE(as_bool.value().negate);
  auto ok = parse_map_yaml(base, "dir/m.yaml");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok.value().image_path, "dir/a.pgm");
  auto abs = parse_map_yaml(without("image") + "image: /maps/a.png\n", "dir/m.yaml");
  ASSERT_TRUE(abs.ok());
  EXPECT_EQ(abs.value().image_path, "/maps/a.png");
}

// A key given twice: yaml-cpp answers with the first, so it must be an error, not a silent choice.
TEST(MapLoader, DuplicateKeysAreRefused) {
  const std::string base = "image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  for (const char* extra : {"resolution: 0.05\n", "image: b.pgm\n", "negate: 1\n"}) {
    auto info = parse_map_yaml(base + extra, "dir/m.yaml");
    ASSERT_FALSE(info.ok()) << extra;
    const std::string key = std::string(extra).substr(0, std::string(extra).find(':'));
    EXPECT_NE(info.error().message.find("dir/m.yaml: field '" + key + "' appears twice at line 7"), std::string::npos)
        << info.error().message;
  }
}

// What a building can be: a resolution of 1e-9 or 1e9 m, an origin of 1e300 m or a map whose far
// corner is beyond 1e5 m gave "0.0 m x 0.0 m" or 8e11 m maps.
TEST(MapLoader, ResolutionOriginAndExtentAreBoundedToABuilding) {
  const std::string base = "image: a.pgm\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  struct Case { std::string yaml; std::string want; };
  const Case cases[] = {
      {base + "resolution: 1e-9\norigin: [0, 0, 0]\n", "field 'resolution': must be 0.001 to 10 metres per pixel"},
      {base + "resolution: 1e9\norigin: [0, 0, 0]\n", "field 'resolution': must be 0.001 to 10 metres per pixel"},
      {base + "resolution: 0.1\norigin: [1e300, 0, 0]\n", "field 'origin': element 0 must be within +-100000 m"},
      {base + "resolution: 0.1\norigin: [0, -2e5, 0]\n", "field 'origin': element 1 must be within +-100000 m"},
      {base + "resolution: 0.1\norigin: [0, 0, 1e300]\n", "field 'origin': element 2 (yaw)"},
  };
  for (const Case& c : cases) {
    auto info = parse_map_yaml(c.yaml, "dir/m.yaml");
    ASSERT_FALSE(info.ok()) << c.yaml;
    EXPECT_NE(info.error().message.find("dir/m.yaml: " + c.want), std::string::npos) << info.error().message;
  }
  for (const char* good : {"resolution: 0.001\norigin: [-99999, 99999, -3.14159]\n", "resolution: 10\norigin: [0, 0, 6.28]\n"}) {
    auto info = parse_map_yaml(base + good, "dir/m.yaml");
    EXPECT_TRUE(info.ok()) << good << ": " << info.error().message;
  }
  // The origin is inside, but 2 x 1 pixels of 10 m from 99990 m reach beyond 1e5 m.
  TempDir dir;
  dir.file("a.pgm", std::string("P2 2 1 255 255 0\n"));
  auto far = load_map(dir.file("m.yaml", base + "resolution: 10\norigin: [99990, 0, 0]\n"));
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message.find("the map reaches (100010, 10) m"), std::string::npos) << far.error().message;
}

// Directories and endless devices as the YAML or the image: an error naming the file, at once.
TEST(MapLoader, DirectoriesAndEndlessDevicesAreRefused) {
  TempDir dir;
  auto d = load_map(dir.path(""));
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("is a directory"), std::string::npos) << d.error().message;
  auto z = load_map(dir.file("z.yaml", yaml_for("/dev/zero")));
  ASSERT_FALSE(z.ok());
  EXPECT_NE(z.error().message.find("field 'image': /dev/zero: larger than the limit"), std::string::npos) << z.error().message;
}

TEST(MapLoader, BadImagesAreClearErrors) {
  TempDir dir;
  const std::uint8_t gray[] = {255, 0, 205, 170};
  std::vector<std::uint8_t> png = make_png(4, 1, PNG_FORMAT_GRAY, gray);
  std::vector<std::uint8_t> cut(png.begin(), png.begin() + static_cast<long>(png.size() / 2));
  std::vector<std::uint8_t> bad_crc = png;
  bad_crc[40] ^= 0x55;  // inside IDAT (after the 8-byte signature and the 25-byte IHDR chunk)
  struct Case { const char* name; std::vector<std::uint8_t> bytes; const char* mention; };
  const std::string text = "hello, not an image";
  const std::string p5_big_sample = std::string("P5 2 1 100\n") + "\x10\xff";
  const std::string p2_short = "P2 3 1 255 1 2";
  const std::string p2_letter = "P2 3 1 255 1 2 x";
  const std::string zero = "P5 0 1 255\n";
  const std::string huge = "P5 100000 100000 255\n";
  const Case cases[] = {
      {"truncated png", cut, "truncated"},
      {"png with a bad CRC", bad_crc, "PNG"},
      {"text", {text.begin(), text.end()}, "unsupported image format"},
      {"sample over maxval", {p5_big_sample.begin(), p5_big_sample.end()}, "exceeds maxval"},
      {"plain pgm too short", {p2_short.begin(), p2_short.end()}, "truncated"},
      {"plain pgm with a letter", {p2_letter.begin(), p2_letter.end()}, "sample"},
      {"zero width", {zero.begin(), zero.end()}, "at least 1"},
      {"too many pixels", {huge.begin(), huge.end()}, "limit"},
      {"empty file", {}, "unsupported image format"},
  };
  for (const Case& c : cases) {
    auto m = load_image(dir, c.bytes);
    ASSERT_FALSE(m.ok()) << c.name;
    EXPECT_NE(m.error().message.find("m.yaml: field 'image'"), std::string::npos) << c.name << ": " << m.error().message;
    EXPECT_NE(m.error().message.find("m.img"), std::string::npos) << c.name << ": " << m.error().message;
    EXPECT_NE(m.error().message.find(c.mention), std::string::npos) << c.name << ": " << m.error().message;
  }
  // An image path that is a folder cannot be read.
  fs::create_directories(dir.path("folder.pgm"));
  auto m = load_map(dir.file("f.yaml", yaml_for("folder.pgm")));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("directory"), std::string::npos) << m.error().message;
}

TEST(MapLoader, PixelLimitIsCheckedBeforeDecoding) {
  const std::uint8_t gray[] = {255, 0, 205, 170};
  const auto png = make_png(4, 1, PNG_FORMAT_GRAY, gray);
  const std::string pgm = "P5 4 1 255\n\x01\x02\x03\x04";
  ImageLimits small;
  small.max_pixels = 3;
  for (const auto& r : {decode_png(png, "a.png", small), decode_image(std::vector<std::uint8_t>(pgm.begin(), pgm.end()), "a.pgm", small)}) {
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("limit"), std::string::npos) << r.error().message;
  }
  small.max_pixels = 4;
  EXPECT_TRUE(decode_png(png, "a.png", small).ok());
  auto bad = decode_png(std::vector<std::uint8_t>(png.begin(), png.begin() + 7), "short.png");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("short.png: PNG: not a PNG"), std::string::npos) << bad.error().message;
}

TEST(MapLoader, SavedMapsLoadBackUnchanged) {
  TempDir dir;
  std::mt19937 rng(7);
  OccupancyGrid g(37, 23, 0.05, {-3.25, 12.5});
  for (int r = 0; r < g.height(); ++r)
    for (int c = 0; c < g.width(); ++c) g.set({c, r}, static_cast<Cell>(rng() % 3));
  const std::string yaml = dir.path("saved.yaml");
  auto s = save_map(g, yaml);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(fs::exists(dir.path("saved.pgm")));
  auto m = load_map(yaml);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m.value().grid.width(), g.width());
  EXPECT_EQ(m.value().grid.height(), g.height());
  EXPECT_EQ(m.value().grid.resolution(), g.resolution());
  EXPECT_EQ(m.value().grid.origin(), g.origin());
  EXPECT_EQ(m.value().grid.cells(), g.cells());
  EXPECT_FALSE(save_map(g, dir.path("no/such/folder/x.yaml")).ok());
}

TEST(MapLoader, RealMapsLoad) {
  const std::string maps = "../shared/maps/";
  if (!fs::exists(maps + "willow-full.yaml")) GTEST_SKIP() << "../shared/maps is absent: real-map test skipped";
  struct Real { const char* yaml; int w; int h; };
  for (const Real r : {Real{"willow-full.yaml", 584, 526}, Real{"grass.yaml", 800, 600}}) {
    auto m = load_map(maps + r.yaml);
    ASSERT_TRUE(m.ok()) << m.error().message;
    const OccupancyGrid& g = m.value().grid;
    EXPECT_EQ(g.width(), r.w);
    EXPECT_EQ(g.height(), r.h);
    EXPECT_DOUBLE_EQ(g.resolution(), 0.1);
    std::size_t count[3] = {};
    for (Cell c : g.cells()) ++count[static_cast<int>(c)];
    EXPECT_GT(count[0], g.cells().size() / 10) << r.yaml << ": free";
    EXPECT_GT(count[1], 1000u) << r.yaml << ": occupied";
    if (std::string(r.yaml) == "willow-full.yaml") {
      EXPECT_GT(count[2], 1000u) << "willow has unknown (205) cells";
    }
  }
}

// A fully opaque grey+alpha PNG copy of willow-full, read as both ROS map_servers read it: the
// mean of r, g, b, a = (3g + 255) / 4. With (g + a) / 2 every wall was lost (occ at most 0.5);
// now each pixel is what the vendors make of it, and the darkest walls (g < 34) stay walls.
TEST(MapLoader, OpaqueGreyAlphaCopyOfWillowIsReadAsMapServerReadsIt) {
  const std::string maps = "../shared/maps/";
  if (!fs::exists(maps + "willow-full.yaml")) GTEST_SKIP() << "../shared/maps is absent: real-map test skipped";
  std::ifstream in(maps + "willow-full.pgm", std::ios::binary);
  const std::vector<std::uint8_t> pgm((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto img = decode_image(pgm, "willow-full.pgm");
  ASSERT_TRUE(img.ok()) << img.error().message;
  ASSERT_EQ(img.value().channels, 1);
  ASSERT_EQ(img.value().maxval, 255);
  const int w = img.value().width, h = img.value().height;
  std::vector<std::uint8_t> ga;
  for (std::uint16_t g : img.value().samples) {
    ga.push_back(static_cast<std::uint8_t>(g));
    ga.push_back(255);
  }
  TempDir dir;
  auto copy = load_image(dir, make_png(w, h, PNG_FORMAT_GA, ga.data()));  // willow's thresholds 0.65, 0.196
  ASSERT_TRUE(copy.ok()) << copy.error().message;
  const OccupancyGrid& grid = copy.value().grid;
  std::size_t walls = 0, wrong = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const double g = img.value().sample(i, j, 0);
      const double occ = (255.0 - (3.0 * g + 255.0) / 4.0) / 255.0;
      const Cell want = occ > 0.65 ? Cell::kOccupied : occ < 0.196 ? Cell::kFree : Cell::kUnknown;
      walls += want == Cell::kOccupied;
      wrong += grid.at({i, h - 1 - j}) != want;
    }
  EXPECT_EQ(wrong, 0u) << wrong << " cells differ from map_server's reading";
  EXPECT_GT(walls, 2000u) << "the darkest walls must stay walls";
}

}  // namespace
}  // namespace commap::planning
