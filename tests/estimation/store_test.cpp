// The reading store (duplicates, invalid readings, the full policy) and merging maps without
// counting a reading twice.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "estimation/comm_map.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

TEST(ReadingStore, RefusesDuplicatesAndInvalidReadingsAndCountsThem) {
  auto store = std::make_unique<ReadingStore>();
  Reading r;
  r.pair = {{1, 2}, {3, 4}, 0};
  r.rssi_dbm = -50;
  r.robot = 2;
  r.seq = 7;
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kAdded);
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kDuplicate);
  r.robot = 3;  // same seq, other robot: a different reading
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kAdded);
  r.seq = 8;
  r.rssi_dbm = NAN;
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kInvalid);
  r.rssi_dbm = -50;
  r.pair.dst.x = INFINITY;
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kInvalid);
  EXPECT_EQ(store->size(), 2u);
  EXPECT_EQ(store->duplicates(), 1u);
  EXPECT_EQ(store->invalid(), 2u);
  EXPECT_TRUE(store->contains(2, 7));
  EXPECT_FALSE(store->contains(2, 8));
}

TEST(ReadingStore, FullStoreRefusesNewReadingsAndKeepsTheOldOnes) {
  auto store = std::make_unique<ReadingStore>();
  Reading r;
  r.pair = {{1, 2}, {3, 4}, 0};
  for (std::uint32_t i = 0; i < ReadingStore::kCapacity; ++i) {
    r.seq = i;
    r.rssi_dbm = -40.0 - (i % 50);
    ASSERT_EQ(store->add(r), ReadingStore::AddResult::kAdded);
  }
  r.seq = ReadingStore::kCapacity;
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kFull);
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kFull);
  EXPECT_EQ(store->full_refusals(), 2u);
  EXPECT_EQ(store->size(), ReadingStore::kCapacity);
  EXPECT_EQ((*store)[0].seq, 0u);
  r.seq = 5;  // an old id is still a duplicate, not a refusal
  EXPECT_EQ(store->add(r), ReadingStore::AddResult::kDuplicate);
}

TEST(Merge, TwoRobotsMapsCombineWithoutDoubleCounting) {
  test::SyntheticWorld w;
  const auto a = w.readings(300, 31, 1);
  const auto b = w.readings(200, 32, 2);
  ModelConfig cfg;
  cfg.inducing = 32;
  auto ma = CommMap::create(cfg), mb = CommMap::create(cfg), all = CommMap::create(cfg);
  for (const auto& r : a) (void)ma->add(r);
  for (const auto& r : b) (void)mb->add(r);
  for (std::size_t i = 0; i < 50; ++i) (void)mb->add(a[i]);  // relayed: robot 2 also holds 50 of robot 1's
  for (const auto& r : a) (void)all->add(r);
  for (const auto& r : b) (void)all->add(r);
  EXPECT_EQ(ma->merge(*mb), 200u);
  EXPECT_EQ(ma->merge(*mb), 0u);  // merging again adds nothing
  EXPECT_EQ(ma->store().size(), 500u);
  EXPECT_EQ(ma->store().duplicates(), 50u + 250u);  // the 50 relayed ones, then all 250 again
  // The merged map is the map of the union: same sums, same bound, same predictions.
  std::vector<LocationPair> z;
  for (int i = 0; i < 32; ++i) z.push_back(b[static_cast<std::size_t>(i)].pair);
  Hyperparameters h;
  h.lengthscale[0] = h.lengthscale[1] = 8.0;
  ASSERT_TRUE(ma->set_model(z, h));
  ASSERT_TRUE(all->set_model(z, h));
  EXPECT_NEAR(ma->bound(), all->bound(), 1e-9 * std::abs(all->bound()));
  // Merging after a fit updates the sums incrementally too.
  auto mc = CommMap::create(cfg);
  for (const auto& r : a) (void)mc->add(r);
  ASSERT_TRUE(mc->set_model(z, h));
  EXPECT_EQ(mc->merge(*mb), 200u);
  ASSERT_TRUE(mc->refresh());
  EXPECT_NEAR(mc->bound(), all->bound(), 1e-9 * std::abs(all->bound()));
  // set_model says why it refuses (it returned a bare false).
  const Status none = mc->set_model({}, h);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().message, "set_model: 0 inducing pairs, must be 1 to " + std::to_string(kMaxInducing));
}

}  // namespace
}  // namespace commap::estimation
