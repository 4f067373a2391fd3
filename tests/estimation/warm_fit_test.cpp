// The warm refit (CommMap::fit with FitMode::kWarm / kAuto, comm_map_fit.cpp): which path the
// rule picks, that the sums add() keeps current are those a rebuild gives (so the warm start
// needs no data pass), the budget, and that warm refits keep the quality of a cold fit of the
// same readings (bound and held-out RMSE against the noise-free truth).
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "estimation/comm_map.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

std::unique_ptr<CommMap> with_readings(const ModelConfig& cfg, const std::vector<Reading>& data, std::size_t count) {
  auto map = CommMap::create(cfg);
  for (std::size_t i = 0; i < count; ++i) EXPECT_EQ(map->add(data[i]), ReadingStore::AddResult::kAdded);
  return map;
}

// RMSE of the predicted mean against the noise-free signal on held-out pairs.
double held_out_rmse(const CommMap& map, const test::SyntheticWorld& w, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  double sum = 0.0;
  const int count = 2000;
  for (int i = 0; i < count; ++i) {
    const LocationPair q = w.random_pair(rng);
    const double e = map.predict(q).mean_dbm - w.truth(q);
    sum += e * e;
  }
  return std::sqrt(sum / count);
}

TEST(WarmFit, AutoRuleFollowsNewReadingsAndTheGrowthSinceTheLastFullFit) {
  test::SyntheticWorld w;
  const auto data = w.readings(1400, 51);
  ModelConfig cfg;
  cfg.inducing = 32;
  auto map = with_readings(cfg, data, 1000);
  EXPECT_FALSE(map->fits_warm());  // never fitted
  EXPECT_FALSE(map->fits_warm(FitOptions{FitMode::kWarm}));
  const FitReport first = map->fit(EvaluationBudget(1), FitOptions{FitMode::kWarm});  // falls back to full
  EXPECT_TRUE(first.fitted);
  EXPECT_FALSE(first.warm);
  EXPECT_FALSE(map->fits_warm());  // no reading since
  EXPECT_TRUE(map->fits_warm(FitOptions{FitMode::kWarm}));
  for (std::size_t i = 1000; i < 1100; ++i) (void)map->add(data[i]);
  EXPECT_TRUE(map->fits_warm());
  EXPECT_FALSE(map->fits_warm(FitOptions{FitMode::kFull}));
  const FitReport second = map->fit(EvaluationBudget(20));
  EXPECT_TRUE(second.warm);
  EXPECT_EQ(second.readings, 1100u);
  // 250 readings since the full fit of 1000 is the default growth of 0.25: still warm; one more
  // reading and the next fit is full.
  for (std::size_t i = 1100; i < 1250; ++i) (void)map->add(data[i]);
  EXPECT_TRUE(map->fits_warm());
  (void)map->add(data[1250]);
  EXPECT_FALSE(map->fits_warm());
  FitOptions lenient;
  lenient.warm_growth = 0.5;
  EXPECT_TRUE(map->fits_warm(lenient));
  const FitReport third = map->fit(EvaluationBudget(20));
  EXPECT_FALSE(third.warm);
  // After the full fit of 1251 the growth counts from there.
  for (std::size_t i = 1251; i < 1400; ++i) (void)map->add(data[i]);
  EXPECT_TRUE(map->fits_warm());
  // set_model leaves a state no fit chose: the next fit is full.
  std::vector<LocationPair> z;
  for (int j = 0; j < map->inducing_count(); ++j) z.push_back(map->inducing_pair(j));
  ASSERT_TRUE(map->set_model(z, map->hyper()));
  EXPECT_FALSE(map->fits_warm(FitOptions{FitMode::kWarm}));
}

TEST(WarmFit, WarmStartOnTheSumsAddKeptEqualsARebuildFromTheReadings) {
  test::SyntheticWorld w;
  const auto data = w.readings(1600, 52);
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kArd, KernelKind::kReciprocal}) {
    ModelConfig cfg;
    cfg.inducing = 64;
    cfg.kernel = kernel;
    auto map = with_readings(cfg, data, 1500);
    ASSERT_TRUE(map->fit(EvaluationBudget(30)).fitted);
    const Hyperparameters before = map->hyper();
    for (std::size_t i = 1500; i < data.size(); ++i) (void)map->add(data[i]);
    // One evaluation: the previous optimum re-solved (s2, sn2, beta) on the sums add() updated.
    const FitReport rep = map->fit(EvaluationBudget(1));
    ASSERT_TRUE(rep.warm) << to_string(kernel);
    EXPECT_EQ(rep.evaluations, 1u);
    EXPECT_EQ(rep.readings, 1600u);
    EXPECT_DOUBLE_EQ(map->hyper().lengthscale[0], before.lengthscale[0]);
    EXPECT_DOUBLE_EQ(map->hyper().lengthscale[1], before.lengthscale[1]);
    EXPECT_NE(map->hyper().noise_var, before.noise_var);  // re-solved for the new readings
    // bound_at rebuilds every sum from the 1600 stored readings at the same pairs.
    const double rebuilt = map->bound_at(map->hyper());
    EXPECT_NEAR(rep.bound, rebuilt, 1e-9 * std::abs(rebuilt)) << to_string(kernel);
  }
}

TEST(WarmFit, StepsOnlyRaiseTheBoundAndRespectTheBudget) {
  test::SyntheticWorld w;
  const auto data = w.readings(1300, 53);
  ModelConfig cfg;
  cfg.inducing = 48;
  FitReport rep[4];
  const std::uint32_t budgets[4] = {1, 2, 3, 100};
  for (int b = 0; b < 4; ++b) {
    auto map = with_readings(cfg, data, 1200);
    ASSERT_TRUE(map->fit(EvaluationBudget(30)).fitted);
    for (std::size_t i = 1200; i < data.size(); ++i) (void)map->add(data[i]);
    FitOptions opt;
    opt.warm_steps = 3;
    rep[b] = map->fit(EvaluationBudget(budgets[b]), opt);
    ASSERT_TRUE(rep[b].warm);
    ASSERT_TRUE(rep[b].fitted);
  }
  EXPECT_EQ(rep[0].evaluations, 1u);
  EXPECT_EQ(rep[1].evaluations, 2u);  // the gradient pass; its moved pairs are dropped unevaluated
  EXPECT_EQ(rep[2].evaluations, 3u);
  EXPECT_EQ(rep[3].evaluations, 7u);  // the warm start and three steps of two passes
  EXPECT_NEAR(rep[1].bound, rep[0].bound, 1e-9 * std::abs(rep[0].bound));
  EXPECT_GE(rep[2].bound, rep[0].bound);
  EXPECT_GE(rep[3].bound, rep[2].bound);
}

// kAuto's full fit (the store grew past the rule's fraction) keeps the previous state, re-solved,
// when the full fit ends below it: here one cut short at its first pass by the budget.
TEST(WarmFit, AutoFullFitCutShortKeepsThePreviousStateIfItIsBetter) {
  test::SyntheticWorld w;
  const auto data = w.readings(1300, 58);
  ModelConfig cfg;
  cfg.inducing = 64;
  std::unique_ptr<CommMap> maps[3];
  for (auto& map : maps) {
    map = with_readings(cfg, data, 1000);
    ASSERT_TRUE(map->fit(EvaluationBudget(100)).fitted);
    for (std::size_t i = 1000; i < data.size(); ++i) (void)map->add(data[i]);
    ASSERT_FALSE(map->fits_warm());
  }
  const FitReport previous = maps[0]->fit(EvaluationBudget(1), FitMode::kWarm);
  const FitReport full = maps[1]->fit(EvaluationBudget(1), FitMode::kFull);
  const FitReport automatic = maps[2]->fit(EvaluationBudget(1));
  ASSERT_TRUE(previous.warm);
  ASSERT_FALSE(full.warm || full.kept_previous || automatic.warm);
  ASSERT_LT(full.bound, previous.bound);  // the case this test is about
  EXPECT_TRUE(automatic.kept_previous);
  EXPECT_NEAR(automatic.bound, previous.bound, 1e-9 * std::abs(previous.bound));
  EXPECT_DOUBLE_EQ(maps[2]->hyper().lengthscale[0], maps[0]->hyper().lengthscale[0]);
  // The growth counts from this fit: the next refits are warm again.
  EXPECT_TRUE(maps[2]->fits_warm(FitOptions{FitMode::kWarm}));
  EXPECT_FALSE(maps[2]->fits_warm());  // no reading since
  Reading extra = data[0];
  extra.robot = 2;
  (void)maps[2]->add(extra);
  EXPECT_TRUE(maps[2]->fits_warm());
}

// The case: a map of 5300 readings fitted, 100 more, then the warm refit, against a cold
// fit (from scratch) of the same 5400 readings.
TEST(WarmFit, RefitAfterAHundredReadingsMatchesAColdFitOfTheSameReadings) {
  test::SyntheticWorld w;
  const auto data = w.readings(5400, 54);
  ModelConfig cfg;
  cfg.inducing = 128;
  auto warm = with_readings(cfg, data, 5300);
  ASSERT_TRUE(warm->fit(EvaluationBudget(100)).fitted);
  for (std::size_t i = 5300; i < data.size(); ++i) (void)warm->add(data[i]);
  const FitReport rw = warm->fit(EvaluationBudget(100));
  ASSERT_TRUE(rw.warm);
  EXPECT_EQ(rw.evaluations, 3u);  // the warm start (no data pass) and one Adam step
  auto cold = with_readings(cfg, data, data.size());
  const FitReport rc = cold->fit(EvaluationBudget(100));
  ASSERT_FALSE(rc.warm);
  EXPECT_GT(rc.evaluations, 20u);
  EXPECT_GT(rw.bound, rc.bound - 1e-3 * std::abs(rc.bound));
  const double e_warm = held_out_rmse(*warm, w, 55), e_cold = held_out_rmse(*cold, w, 55);
  EXPECT_LT(e_warm, 1.03 * e_cold);
}

// Refits every 100 readings by the default rule (warm while the store grows by at most a
// quarter since the last full fit) while the robots explore: the explored part of the box grows
// with the readings, so pairs placed early miss the new ground until a full fit moves them.
TEST(WarmFit, ARunOfDefaultRefitsStaysCloseToColdFits) {
  test::SyntheticWorld w;
  std::mt19937_64 rng(56);
  std::normal_distribution<double> noise(0.0, w.noise_sd);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t total = 3000;
  std::vector<Reading> data;
  for (std::size_t i = 0; i < total; ++i) {
    const double reach = w.width * (0.4 + 0.6 * static_cast<double>(i) / total);
    Reading r;
    r.pair = {{reach * u(rng), w.height * u(rng)}, {reach * u(rng), w.height * u(rng)}, 0};
    r.pair.walls = test::SyntheticWorld::walls(r.pair.src, r.pair.dst);
    r.rssi_dbm = w.truth(r.pair) + noise(rng);
    r.robot = 1;
    r.seq = static_cast<std::uint32_t>(i);
    data.push_back(r);
  }
  ModelConfig cfg;
  cfg.inducing = 96;
  auto map = with_readings(cfg, data, 1000);
  ASSERT_TRUE(map->fit(EvaluationBudget(100)).fitted);
  int warm_fits = 0, full_fits = 0;
  for (std::size_t n = 1100; n <= total; n += 100) {
    for (std::size_t i = n - 100; i < n; ++i) (void)map->add(data[i]);
    const FitReport rep = map->fit(EvaluationBudget(100));
    ASSERT_TRUE(rep.fitted);
    (rep.warm ? warm_fits : full_fits) += 1;
  }
  EXPECT_GE(warm_fits, 3 * full_fits);
  EXPECT_GE(full_fits, 2);
  auto cold = with_readings(cfg, data, total);
  const FitReport rc = cold->fit(EvaluationBudget(100));
  ASSERT_TRUE(rc.fitted);
  EXPECT_GT(map->bound(), rc.bound - 2e-3 * std::abs(rc.bound));
  EXPECT_LT(held_out_rmse(*map, w, 57), 1.05 * held_out_rmse(*cold, w, 57));
}

// Readings in new ground (out of the kept pairs' reach) move the pairs before a warm refit:
// kept, they would leave the new readings to the noise and the trace term, which pulls the
// signal variance down (comm_map_fit.cpp, kWarmReach). Readings where the pairs are stay warm.
TEST(WarmFit, ReadingsOutOfThePairsReachMoveThemFirst) {
  test::SyntheticWorld w;
  std::mt19937_64 rng(61);
  std::normal_distribution<double> noise(0.0, w.noise_sd);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto reading = [&](double x0, double x1, std::uint32_t seq) {
    Reading r;
    r.pair = {{x0 + (x1 - x0) * u(rng), w.height * u(rng)}, {x0 + (x1 - x0) * u(rng), w.height * u(rng)}, 0};
    r.pair.walls = test::SyntheticWorld::walls(r.pair.src, r.pair.dst);
    r.rssi_dbm = w.truth(r.pair) + noise(rng);
    r.robot = 1;
    r.seq = seq;
    return r;
  };
  std::vector<Reading> data;
  for (std::uint32_t i = 0; i < 600; ++i) data.push_back(reading(0.0, 12.0, i));
  for (std::uint32_t i = 600; i < 650; ++i) data.push_back(reading(0.0, 12.0, i));    // where the pairs are
  for (std::uint32_t i = 650; i < 740; ++i) data.push_back(reading(26.0, 40.0, i));   // new ground
  ModelConfig cfg;
  cfg.inducing = 32;
  auto map = with_readings(cfg, data, 600);
  ASSERT_TRUE(map->fit(EvaluationBudget(100)).fitted);
  for (std::size_t i = 600; i < 650; ++i) (void)map->add(data[i]);
  const FitReport same = map->fit(EvaluationBudget(100));
  ASSERT_TRUE(same.warm);
  EXPECT_FALSE(same.moved_pairs);
  for (std::size_t i = 650; i < data.size(); ++i) (void)map->add(data[i]);
  ASSERT_TRUE(map->fits_warm());  // 140 since the full fit of 600: within the growth rule
  const FitReport moved = map->fit(EvaluationBudget(100));
  ASSERT_TRUE(moved.warm);
  EXPECT_TRUE(moved.moved_pairs);
  EXPECT_EQ(moved.evaluations, 4u);  // the pass-free start, the rebuild at the moved pairs, one Adam step
  // Against a cold fit of the same readings: the signal variance kept, the new ground predicted.
  auto cold = with_readings(cfg, data, data.size());
  ASSERT_TRUE(cold->fit(EvaluationBudget(100)).fitted);
  EXPECT_GT(map->hyper().signal_var, 0.5 * cold->hyper().signal_var);
  double e_warm = 0.0, e_cold = 0.0;
  for (int i = 0; i < 500; ++i) {
    const LocationPair q = reading(26.0, 40.0, 0).pair;
    e_warm += std::pow(map->predict(q).mean_dbm - w.truth(q), 2);
    e_cold += std::pow(cold->predict(q).mean_dbm - w.truth(q), 2);
  }
  EXPECT_LT(std::sqrt(e_warm / 500), 1.08 * std::sqrt(e_cold / 500));  // kept pairs: 1.14
  std::printf("moved pairs: s2 %.3f (cold %.3f), new-ground RMSE %.3f (cold %.3f) dB\n", map->hyper().signal_var,
              cold->hyper().signal_var, std::sqrt(e_warm / 500), std::sqrt(e_cold / 500));
}

}  // namespace
}  // namespace commap::estimation
