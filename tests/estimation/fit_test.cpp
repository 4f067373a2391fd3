// The bounded fit: hyperparameters recovered on synthetic data, mean parameters of the
// path-loss and map-aware means recovered, budgets respected, warm start, optimality of the
// closed-form inner solution.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "estimation/comm_map.hpp"
#include "estimation/exact_gp.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

// A draw from a known GP (constant mean -60, lengthscale 12, s2 9, sn2 1, the given kernel) at n
// random pairs.
std::vector<Reading> gp_sample(std::size_t n, std::uint64_t seed, KernelKind kernel = KernelKind::kIsotropic) {
  ModelConfig kc;
  kc.kernel = kernel;
  test::SyntheticWorld w;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Hyperparameters h;
  h.lengthscale[0] = h.lengthscale[1] = 12.0;
  h.signal_var = 9.0;
  std::vector<Reading> data(n);
  for (std::size_t i = 0; i < n; ++i) { data[i].pair = w.random_pair(rng); data[i].seq = static_cast<std::uint32_t>(i); }
  Eigen::MatrixXd k(static_cast<int>(n), static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) k(static_cast<int>(i), static_cast<int>(j)) = kernel_value(kc, h, data[i].pair, data[j].pair);
  k.diagonal().array() += 1e-8;
  const Eigen::MatrixXd l = k.llt().matrixL();
  Eigen::VectorXd e(static_cast<int>(n));
  for (auto& v : e) v = g(rng);
  const Eigen::VectorXd f = l * e;
  for (std::size_t i = 0; i < n; ++i) data[i].rssi_dbm = -60.0 + f(static_cast<int>(i)) + g(rng);
  return data;
}

std::unique_ptr<CommMap> fitted(const std::vector<Reading>& data, ModelConfig cfg, std::uint32_t evals, FitReport* rep = nullptr) {
  auto map = CommMap::create(cfg);
  for (const auto& r : data) EXPECT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  const FitReport r = map->fit(EvaluationBudget(evals));
  EXPECT_TRUE(r.fitted);
  if (rep != nullptr) *rep = r;
  return map;
}

TEST(Fit, RecoversTheHyperparametersOfAKnownGp) {
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
    const auto data = gp_sample(800, 21, kernel);
    ModelConfig cfg;
    cfg.kernel = kernel;
    cfg.mean = MeanKind::kConstant;
    cfg.inducing = 128;
    auto map = fitted(data, cfg, 40);
    const auto& h = map->hyper();
    EXPECT_GT(h.lengthscale[0], 8.0) << to_string(kernel);
    EXPECT_LT(h.lengthscale[0], 18.0) << to_string(kernel);
    EXPECT_GT(h.signal_var, 9.0 / 2.5) << to_string(kernel);
    EXPECT_LT(h.signal_var, 9.0 * 2.5) << to_string(kernel);
    EXPECT_GT(h.noise_var, 0.7) << to_string(kernel);
    EXPECT_LT(h.noise_var, 1.4) << to_string(kernel);
    EXPECT_NEAR(h.beta[0], -60.0, 2.5) << to_string(kernel);
  }
}

TEST(Fit, RecoversPathLossAndWallAttenuation) {
  test::SyntheticWorld w;
  w.bump_db = 0.0;  // pure RADAR model plus noise: the mean explains everything
  const auto data = w.readings(1500, 22);
  ModelConfig cfg;
  cfg.mean = MeanKind::kMapAware;
  cfg.inducing = 64;
  auto map = fitted(data, cfg, 30);
  const auto& h = map->hyper();
  EXPECT_NEAR(h.beta[0], -40.0, 1.0);
  EXPECT_NEAR(h.beta[1], 2.3, 0.1);
  EXPECT_NEAR(h.beta[2], 3.4, 0.2);
  EXPECT_NEAR(h.noise_var, 1.0, 0.15);
  cfg.mean = MeanKind::kPathLoss;
  w.wall_db = 0.0;
  auto pl = fitted(w.readings(1500, 23), cfg, 30);
  EXPECT_NEAR(pl->hyper().beta[0], -40.0, 1.0);
  EXPECT_NEAR(pl->hyper().beta[1], 2.3, 0.1);
}

TEST(Fit, InnerSolutionIsAMaximumOfTheBound) {
  test::SyntheticWorld w;
  const auto data = w.readings(600, 24);
  ModelConfig cfg;
  cfg.mean = MeanKind::kMapAware;
  cfg.inducing = 48;
  FitReport rep;
  auto map = fitted(data, cfg, 20, &rep);
  const Hyperparameters best = map->hyper();
  EXPECT_NEAR(map->bound_at(best), rep.bound, 1e-9 * std::abs(rep.bound));
  for (int which = 0; which < 6; ++which) {
    for (double f : {0.97, 1.03}) {
      Hyperparameters h = best;
      switch (which) {
        case 0: h.signal_var *= f; break;
        case 1: h.noise_var *= f; break;
        case 2: h.beta[0] += (f - 1.0) * 10.0; break;
        case 3: h.beta[1] *= f; break;
        case 4: h.beta[2] *= f; break;
        default: h.lengthscale[0] *= (f > 1.0 ? 1.15 : 0.87); h.lengthscale[1] = h.lengthscale[0]; break;
      }
      EXPECT_LT(map->bound_at(h), rep.bound + 1e-9 * std::abs(rep.bound)) << which << " " << f;
    }
  }
}

TEST(Fit, RespectsTheEvaluationBudgetAndIsAnytime) {
  test::SyntheticWorld w;
  const auto data = w.readings(500, 25);
  ModelConfig cfg;
  cfg.inducing = 32;
  FitReport one, few, many;
  auto a = fitted(data, cfg, 1, &one);
  auto b = fitted(data, cfg, 4, &few);
  auto c = fitted(data, cfg, 60, &many);
  EXPECT_EQ(one.evaluations, 1u);
  EXPECT_LE(few.evaluations, 4u);
  EXPECT_LT(many.evaluations, 60u);  // converged before the budget ran out
  EXPECT_TRUE(a->ready());
  EXPECT_LE(one.bound, few.bound + 1e-9);
  EXPECT_LE(few.bound, many.bound + 1e-9);
}

TEST(Fit, DeadlineBudgetStopsBeforeTheLimitOnTheCallersClock) {
  test::SyntheticWorld w;
  const auto data = w.readings(300, 26);
  ModelConfig cfg;
  cfg.inducing = 16;
  cfg.kernel = KernelKind::kArd;
  auto map = CommMap::create(cfg);
  for (const auto& r : data) (void)map->add(r);
  struct FakeClock { double t = 0.0; } clock;  // each look at the clock costs 0.25 s
  const DeadlineBudget budget([](const void* c) { auto* k = const_cast<FakeClock*>(static_cast<const FakeClock*>(c)); k->t += 0.25; return k->t; },
                              &clock, 2.0);
  const FitReport rep = map->fit(budget);
  EXPECT_TRUE(rep.fitted);
  // Each evaluation "costs" 0.25 s on this clock, so 8 fit into 2 s (the ARD search needs more).
  EXPECT_EQ(rep.evaluations, 8u);
  EXPECT_DOUBLE_EQ(clock.t, 2.0);
}

TEST(Fit, WarmStartContinuesFromThePreviousFit) {
  test::SyntheticWorld w;
  const auto data = w.readings(700, 27);
  ModelConfig cfg;
  cfg.inducing = 40;
  auto map = CommMap::create(cfg);
  for (std::size_t i = 0; i < 600; ++i) (void)map->add(data[i]);
  const FitReport first = map->fit(EvaluationBudget(40));
  const double l1 = map->hyper().lengthscale[0];
  for (std::size_t i = 600; i < data.size(); ++i) (void)map->add(data[i]);
  const FitReport second = map->fit(EvaluationBudget(1));  // one step: stays at the warm start
  EXPECT_DOUBLE_EQ(map->hyper().lengthscale[0], l1);
  EXPECT_EQ(second.readings, 700u);
  EXPECT_EQ(map->fits(), 2u);
  (void)first;
}

TEST(Fit, ArdKernelFindsDifferentSourceAndDestinationScales) {
  // The signal varies fast with the source position and slowly with the destination.
  std::mt19937_64 rng(28);
  std::uniform_real_distribution<double> ux(0.0, 40.0), uy(0.0, 20.0);
  std::normal_distribution<double> g(0.0, 0.5);
  ModelConfig cfg;
  cfg.mean = MeanKind::kConstant;
  cfg.kernel = KernelKind::kArd;
  cfg.inducing = 128;
  auto map = CommMap::create(cfg);
  for (std::uint32_t i = 0; i < 2000; ++i) {
    Reading r;
    r.pair = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 0};
    r.seq = i;
    r.rssi_dbm = -60.0 + 4.0 * std::sin(r.pair.src.x / 3.0) + 4.0 * std::sin(r.pair.dst.x / 25.0) + g(rng);
    (void)map->add(r);
  }
  ASSERT_TRUE(map->fit(EvaluationBudget(40)).fitted);
  EXPECT_LT(map->hyper().lengthscale[0] * 2.0, map->hyper().lengthscale[1]);
}

}  // namespace
}  // namespace commap::estimation
