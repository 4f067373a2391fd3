// The .cmap loader's range checks: a file whose checksum is right but whose values are not
// physically possible (a lengthscale of 5e-324, a beta of 1e308, a NaN fit time, a stored
// reading of +20 dBm) is refused naming the field, and save refuses to write such a map.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "common/crc32.hpp"
#include "estimation/map_file.hpp"
#include "tests/estimation/synthetic.hpp"
#include "tests/support/error_text.hpp"

namespace commap::estimation {
namespace {

std::unique_ptr<CommMap> small_fitted_map() {
  test::SyntheticWorld w;
  ModelConfig cfg;
  cfg.inducing = 12;
  cfg.kernel = KernelKind::kIsotropic;
  auto map = CommMap::create(cfg);
  for (const auto& r : w.readings(120, 3)) (void)map->add(r);
  EXPECT_TRUE(map->fit(EvaluationBudget(4)).fitted);
  return map;
}

// The bytes with the double at payload offset `at` replaced and the checksum made to match.
std::vector<std::uint8_t> with_double(std::vector<std::uint8_t> b, std::size_t at, double v) {
  std::memcpy(b.data() + kMapFileHeaderSize + at, &v, sizeof v);  // the format is little-endian, as the hosts
  const std::uint32_t crc = crc32({b.data() + kMapFileHeaderSize, b.size() - kMapFileHeaderSize});
  for (int i = 0; i < 4; ++i) b[24 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  return b;
}

TEST(MapFileRanges, ImpossibleFieldsBehindAGoodChecksumAreRefused) {
  auto map = small_fitted_map();
  MapMeta meta;
  meta.env = "office";
  meta.has_bounds = true;
  meta.bounds[2] = 80.0;
  meta.bounds[3] = 30.0;
  const auto bytes = MapFileCodec::encode(*map, meta, true);
  auto back = CommMap::create(ModelConfig{});
  MapMeta m;
  ASSERT_EQ(commap::test::error_text(MapFileCodec::decode(bytes, *back, m)), "");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Offsets in the payload: d0 8, jitter 16, lengthscale_min 24, lengthscale_max 32,
  // noise_var_min 40, lengthscales 48 56, signal var 64, noise var 72, beta 80 88 96, fit time
  // 104, then three counters (12 bytes), the bound 124, the environment's length 132 and name
  // (6 bytes), the bounds flag 140 and the bounds 141..173 (README.md, "Map file").
  struct Case { std::size_t at; double v; const char* want; };
  const Case cases[] = {
      {8, 1e300, "d0 (m) 1e+300 is outside [0.001, 100]"},
      {16, 2.0, "jitter 2 is outside [0, 1]"},
      {24, 5e-324, "lengthscale_min (m) 4.94066e-324 is outside"},
      {32, 0.1, "lengthscale_max (m) 0.1 is outside [0.5, 100000]"},
      {48, 5e-324, "lengthscale (m) 4.94066e-324 is outside [0.001, 100000]"},
      {56, 1e300, "lengthscale (m) 1e+300 is outside"},
      {64, 1e308, "signal variance (dB^2) 1e+308 is outside [1e-12, 100000]"},
      {72, 1e-300, "noise variance (dB^2) 1e-300 is outside"},
      {80, 1e308, "mean parameter beta 1e+308 is outside [-300, 300]"},
      {96, -1e6, "mean parameter beta -1e+06 is outside [-300, 300]"},
      {104, nan, "fit time is not finite at byte 136"},
      {104, 1e300, "fit time (ms) 1e+300 is outside"},
      {124, nan, "bound is not finite"},
      {141, 1e300, "bounds (m) 1e+300 is outside [-100000, 100000]"},
      {157, 0.0, "bounds [0, 0] x [0, 30] are empty"},
  };
  for (const Case& c : cases) {
    const std::string err = commap::test::error_text(MapFileCodec::decode(with_double(bytes, c.at, c.v), *back, m));
    EXPECT_NE(err.find(c.want), std::string::npos) << c.want << "\n  got: " << err;
    EXPECT_FALSE(back->ready());
  }
  // A stored reading of +20 dBm and one 1e300 m away (the last reading is the 48 bytes before
  // the censored readings' count, 0 here: x_src, y_src, x_dst, y_dst, rssi, then walls, robot,
  // seq).
  const std::size_t last = bytes.size() - kMapFileHeaderSize - 4 - 48;
  EXPECT_NE(commap::test::error_text(MapFileCodec::decode(with_double(bytes, last + 32, 20.0), *back, m)).find("signal (dBm) 20 is outside [-120, 0]"),
            std::string::npos);
  EXPECT_NE(commap::test::error_text(MapFileCodec::decode(with_double(bytes, last, 1e300), *back, m)).find("coordinate (m) 1e+300 is outside"),
            std::string::npos);
  ASSERT_EQ(commap::test::error_text(MapFileCodec::decode(bytes, *back, m)), "");  // and the good file still loads
  EXPECT_TRUE(back->ready());
}

TEST(MapFileRanges, SaveRefusesAMapItsLoaderWouldRefuse) {
  auto map = small_fitted_map();
  MapMeta meta;
  meta.fit_time_ms = std::numeric_limits<double>::infinity();
  const std::string path = ::testing::TempDir() + "commap_map_file_ranges_test.cmap";
  std::remove(path.c_str());
  const std::string err = commap::test::error_text(save_map_file(path, *map, meta, true));
  EXPECT_NE(err.find(path + ": not written: the map's fit time (ms) inf is outside"), std::string::npos) << err;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_EQ(f, nullptr) << "nothing may be written";
  if (f != nullptr) std::fclose(f);
  meta.fit_time_ms = 12.0;
  ASSERT_EQ(commap::test::error_text(save_map_file(path, *map, meta, true)), "");
  auto back = CommMap::create(ModelConfig{});
  MapMeta m;
  EXPECT_EQ(commap::test::error_text(load_map_file(path, *back, m)), "");
  std::remove(path.c_str());
}

TEST(MapFileRanges, DirectoriesAndEndlessDevicesAreRefusedByName) {
  auto back = CommMap::create(ModelConfig{});
  MapMeta m;
  EXPECT_EQ(commap::test::error_text(load_map_file("/", *back, m)), "/: is a directory, not a file");
  EXPECT_NE(commap::test::error_text(load_map_file("/dev/zero", *back, m)).find("/dev/zero: larger than the limit of"), std::string::npos);
  EXPECT_FALSE(back->ready());
}

}  // namespace
}  // namespace commap::estimation
