// The .cmap file: round trip (same predictions, readings and counters), and clear errors for
// truncated, corrupted, foreign and inconsistent files.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "common/crc32.hpp"
#include "estimation/map_file.hpp"
#include "tests/estimation/synthetic.hpp"
#include "tests/support/error_text.hpp"

namespace commap::estimation {
namespace {

std::unique_ptr<CommMap> fitted_map(KernelKind kernel = KernelKind::kIsotropic, bool local_correction = true) {
  test::SyntheticWorld w;
  ModelConfig cfg;
  cfg.inducing = 40;
  cfg.kernel = kernel;
  cfg.local_correction = local_correction;
  auto map = CommMap::create(cfg);
  for (const auto& r : w.readings(400, 51)) (void)map->add(r);
  EXPECT_TRUE(map->fit(EvaluationBudget(10)).fitted);
  return map;
}

TEST(MapFile, RoundTripKeepsPredictionsReadingsAndMetadata) {
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kArd, KernelKind::kReciprocal}) {
    auto map = fitted_map(kernel);
    MapMeta meta;
    meta.fit_time_ms = 12.5;
    meta.env = "office";
    meta.has_bounds = true;
    meta.bounds[2] = 80.0;
    meta.bounds[3] = 30.0;
    const auto bytes = MapFileCodec::encode(*map, meta, true);
    auto back = CommMap::create(ModelConfig{});
    MapMeta m2;
    ASSERT_EQ(commap::test::error_text(MapFileCodec::decode(bytes, *back, m2)), "");
    EXPECT_EQ(m2.env, "office");
    EXPECT_DOUBLE_EQ(m2.fit_time_ms, 12.5);
    EXPECT_TRUE(m2.has_bounds);
    EXPECT_DOUBLE_EQ(m2.bounds[3], 30.0);
    EXPECT_EQ(back->config().kernel, map->config().kernel);
    EXPECT_EQ(back->inducing_count(), map->inducing_count());
    EXPECT_EQ(back->store().size(), 400u);
    EXPECT_EQ(back->fits(), 1u);
    EXPECT_DOUBLE_EQ(back->bound(), map->bound());
    EXPECT_TRUE(back->ready());
    test::SyntheticWorld w;
    std::mt19937_64 rng(52);
    for (int i = 0; i < 30; ++i) {
      const auto q = w.random_pair(rng);
      EXPECT_DOUBLE_EQ(back->predict(q).mean_dbm, map->predict(q).mean_dbm);
      EXPECT_DOUBLE_EQ(back->predict(q).latent_var, map->predict(q).latent_var);
    }
    // The loaded map continues: a refresh from its sums gives the same posterior, adds work.
    ASSERT_TRUE(back->refresh());
    const auto q = w.random_pair(rng);
    EXPECT_NEAR(back->predict(q).mean_dbm, map->predict(q).mean_dbm, 1e-9);
    const auto more = w.readings(10, 53, 4);
    EXPECT_EQ(back->merge(more), 10u);
    EXPECT_EQ(back->merge(map->store().readings()), 0u);
  }
}

TEST(MapFile, AMapThatNeverSawAReadingSavesAndLoads) {
  // A leader that heard nobody ends with an empty map: saving it must not fail or crash.
  auto map = CommMap::create(ModelConfig{});
  const EvaluationBudget budget(10);
  EXPECT_FALSE(map->fit(budget).fitted);
  MapMeta meta;
  const std::vector<std::uint8_t> bytes = MapFileCodec::encode(*map, meta, true);
  ASSERT_FALSE(bytes.empty());
  auto back = CommMap::create(ModelConfig{});
  MapMeta meta_back;
  EXPECT_EQ(commap::test::error_text(MapFileCodec::decode(bytes, *back, meta_back)), "");
  EXPECT_EQ(back->store().size(), 0u);
  EXPECT_FALSE(back->ready());
}

// The local correction needs the readings: a file without them predicts with the sparse map
// alone, as a map without the correction does.
TEST(MapFile, WithoutReadingsStillPredicts) {
  auto map = fitted_map(KernelKind::kIsotropic, false);
  const auto bytes = MapFileCodec::encode(*map, MapMeta{}, false);
  EXPECT_LT(bytes.size(), MapFileCodec::encode(*map, MapMeta{}, true).size());
  auto back = CommMap::create(ModelConfig{});
  MapMeta m;
  ASSERT_EQ(commap::test::error_text(MapFileCodec::decode(bytes, *back, m)), "");
  EXPECT_EQ(back->store().size(), 0u);
  const LocationPair q{{3, 4}, {20, 9}, 1};
  EXPECT_DOUBLE_EQ(back->predict(q).mean_dbm, map->predict(q).mean_dbm);
}

TEST(MapFile, TruncatedCorruptedAndForeignFilesAreClearErrors) {
  auto map = fitted_map();
  const auto bytes = MapFileCodec::encode(*map, MapMeta{}, true);
  auto back = CommMap::create(ModelConfig{});
  MapMeta m;
  auto decode = [&](std::vector<std::uint8_t> b) { return commap::test::error_text(MapFileCodec::decode(b, *back, m)); };
  EXPECT_NE(decode({}).find("shorter than the 32-byte header"), std::string::npos);
  auto t = bytes;
  t.resize(bytes.size() - 100);
  EXPECT_NE(decode(t).find("truncated"), std::string::npos) << decode(t);
  EXPECT_FALSE(back->ready());
  EXPECT_EQ(back->store().size(), 0u);
  auto c = bytes;
  c[bytes.size() / 2] ^= 0x40;
  EXPECT_NE(decode(c).find("checksum mismatch"), std::string::npos);
  auto magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(decode(magic).find("bad magic"), std::string::npos);
  auto version = bytes;
  version[8] = 9;
  EXPECT_NE(decode(version).find("unsupported .cmap version 9"), std::string::npos);
  // A consistent checksum over nonsense: the structural checks still catch it.
  auto bad = bytes;
  bad[32] = 7;  // mean kind
  const std::span<const std::uint8_t> body(bad.data() + 32, bad.size() - 32);
  const std::uint32_t crc = crc32(body);
  for (int i = 0; i < 4; ++i) bad[24 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_NE(decode(bad).find("mean kind 7"), std::string::npos) << decode(bad);
  ASSERT_EQ(decode(bytes), "");  // and the good one still loads into the same object
  EXPECT_TRUE(back->ready());
}

TEST(MapFile, Crc32MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0xCBF43926U);
}

TEST(MapFile, FileWrappersNameThePath) {
  auto map = fitted_map();
  const std::string path = ::testing::TempDir() + "commap_map_file_test.cmap";
  ASSERT_EQ(commap::test::error_text(save_map_file(path, *map, MapMeta{}, true)), "");
  auto back = CommMap::create(ModelConfig{});
  MapMeta m;
  EXPECT_EQ(commap::test::error_text(load_map_file(path, *back, m)), "");
  std::remove(path.c_str());
  EXPECT_NE(commap::test::error_text(load_map_file(path, *back, m)).find(path + ": cannot open"), std::string::npos);
  EXPECT_NE(commap::test::error_text(save_map_file("/nonexistent-dir/x.cmap", *map, MapMeta{}, true)).find("cannot open for writing"), std::string::npos);
}

}  // namespace
}  // namespace commap::estimation
