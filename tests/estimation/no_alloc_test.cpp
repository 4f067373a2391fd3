// After construction, add, fit (EP over censored readings included), refresh, predict,
// pm_utility, link_probability and merge never allocate: proven with the heap tripwire (operator new) and with Eigen's own malloc check.
#define EIGEN_RUNTIME_NO_MALLOC  // before Eigen (estimation/eigen_config.hpp defines it too)
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "estimation/comm_map.hpp"
#include "tests/estimation/synthetic.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::estimation {
namespace {

struct EigenMallocForbidden {
  EigenMallocForbidden() { Eigen::internal::set_is_malloc_allowed(false); }
  ~EigenMallocForbidden() { Eigen::internal::set_is_malloc_allowed(true); }
};

void run_loop_work(CommMap& map, CommMap& other, const std::vector<Reading>& data,
                   const std::vector<LocationPair>& queries, std::vector<double>& mean,
                   std::vector<double>& var, std::vector<double>& util) {
  for (std::size_t i = 0; i < 1500; ++i) (void)map.add(data[i]);
  ASSERT_TRUE(map.fit(EvaluationBudget(6)).fitted);  // first fit: k-means++ seeding
  for (std::size_t i = 1500; i < 2500; ++i) (void)map.add(data[i]);
  ASSERT_TRUE(map.refresh());
  map.predict(queries, mean, var);
  map.pm_utility(queries, util);
  (void)map.link_probability(queries[0], -80.0, true);
  (void)map.predict(queries[1]);
  (void)map.merge(other);
  ASSERT_TRUE(map.fit(EvaluationBudget(4)).fitted);  // refit: warm-started k-means
  map.pm_utility(queries, util);
  // A fit with room for the inducing-pair steps after the lengthscale search (their gradient
  // and bound passes: 2 x inducing_steps evaluations).
  const FitReport rep = map.fit(EvaluationBudget(400));
  ASSERT_TRUE(rep.fitted);
  EXPECT_GE(rep.evaluations, 2u * static_cast<std::uint32_t>(map.config().inducing_steps));
}

// The check below would prove nothing if Eigen's malloc check were compiled out (NDEBUG).
TEST(NoAllocationDeathTest, EigenMallocCheckIsLive) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(64, 64);
        m.setZero();
      },
      "heap allocation is forbidden");
}

TEST(NoAllocation, LoopOperationsNeverTouchTheHeap) {
  // Eigen asserts (not throws) on a forbidden malloc; check the assertion is live in this build.
  ASSERT_TRUE(Eigen::internal::is_malloc_allowed());
  test::SyntheticWorld w;
  const auto data = w.readings(2500, 41);
  const auto extra = w.readings(300, 42, 9);
  // Censored readings in the merged map too: its posterior then runs EP (run_ep) in the fits.
  auto silent = w.readings(200, 44, 10);
  for (auto& r : silent) { r.rssi_dbm = -75.0; r.censored = true; }
  std::mt19937_64 rng(43);
  std::vector<LocationPair> queries;
  for (int i = 0; i < 1000; ++i) queries.push_back(w.random_pair(rng));
  std::vector<double> mean(queries.size()), var(queries.size()), util(queries.size());
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kArd, KernelKind::kReciprocal}) {
    ModelConfig cfg;
    cfg.inducing = 128;
    cfg.kernel = kernel;
    auto map = CommMap::create(cfg);
    auto other = CommMap::create(cfg);
    for (const auto& r : extra) (void)other->add(r);
    for (const auto& r : silent) (void)other->add(r);
    {
      commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
      EigenMallocForbidden no_eigen_malloc;
      run_loop_work(*map, *other, data, queries, mean, var, util);
      EXPECT_EQ(wire.violations(), 0u);
    }
    EXPECT_EQ(map->store().size(), 2800u) << to_string(kernel);
    EXPECT_EQ(map->store().censored_size(), 200u) << to_string(kernel);
    EXPECT_GT(map->ep_sweeps(), 0u) << to_string(kernel);
    EXPECT_GT(util[0], 0.0);
  }
}

// The warm path (README.md, "Warm refits"): readings added to a fitted map, then refits by the
// default rule (warm), forced warm with more steps than the default, and a warm refit falling
// back to a full one once the store has grown past the rule's fraction.
TEST(NoAllocation, WarmRefitsNeverTouchTheHeap) {
  ASSERT_TRUE(Eigen::internal::is_malloc_allowed());
  test::SyntheticWorld w;
  const auto data = w.readings(2200, 44);
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kArd, KernelKind::kReciprocal}) {
    ModelConfig cfg;
    cfg.inducing = 128;
    cfg.kernel = kernel;
    auto map = CommMap::create(cfg);
    for (std::size_t i = 0; i < 1500; ++i) (void)map->add(data[i]);
    ASSERT_TRUE(map->fit(EvaluationBudget(8)).fitted);
    FitOptions more;
    more.mode = FitMode::kWarm;
    more.warm_steps = 3;
    FitReport auto_warm, forced, grown;
    {
      commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
      EigenMallocForbidden no_eigen_malloc;
      for (std::size_t i = 1500; i < 1600; ++i) (void)map->add(data[i]);
      auto_warm = map->fit(EvaluationBudget(100));
      forced = map->fit(EvaluationBudget(100), more);
      for (std::size_t i = 1600; i < data.size(); ++i) (void)map->add(data[i]);
      grown = map->fit(EvaluationBudget(100));
      EXPECT_EQ(wire.violations(), 0u) << to_string(kernel);
    }
    EXPECT_TRUE(auto_warm.warm && auto_warm.fitted) << to_string(kernel);
    EXPECT_EQ(auto_warm.evaluations, 3u) << to_string(kernel);
    EXPECT_TRUE(forced.warm && forced.fitted) << to_string(kernel);
    EXPECT_EQ(forced.evaluations, 7u) << to_string(kernel);
    EXPECT_FALSE(grown.warm) << to_string(kernel);
    EXPECT_TRUE(grown.fitted) << to_string(kernel);
  }
}

}  // namespace
}  // namespace commap::estimation
