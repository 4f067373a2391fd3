// The reciprocal kernel (the isotropic RBF averaged over a pair and its reverse): symmetry of its
// predictions and PM utility, its gain on reciprocal data, its k-means and a search started far
// out. The sparse map against the exact GP with this kernel is in tests/estimation/vfe_test.cpp
// and its gradient in tests/estimation/inducing_gradient_test.cpp, beside the other kernels'.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "estimation/comm_map.hpp"
#include "estimation/exact_gp.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

using test::pairs_of;
using test::test_hyper;

LocationPair reversed(const LocationPair& q) { return {q.dst, q.src, q.walls}; }

ModelConfig reciprocal_config(MeanKind mean, int m) {
  ModelConfig cfg;
  cfg.kernel = KernelKind::kReciprocal;
  cfg.mean = mean;
  cfg.inducing = m;
  // The sparse map's kernel and PM utility (pm_utility has no local correction); the local
  // correction's symmetry is tested in local_correction_test.cpp.
  cfg.local_correction = false;
  return cfg;
}

std::unique_ptr<CommMap> map_with(const std::vector<Reading>& data, const ModelConfig& cfg) {
  auto map = CommMap::create(cfg);
  for (const auto& r : data) EXPECT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  return map;
}

// Readings of a reciprocal signal: the synthetic world's truth averaged over both directions.
std::vector<Reading> reciprocal_readings(const test::SyntheticWorld& w, std::size_t n, std::uint64_t seed) {
  auto data = w.readings(n, seed);
  std::mt19937_64 rng(seed + 1000);
  std::normal_distribution<double> noise(0.0, w.noise_sd);
  for (auto& r : data) r.rssi_dbm = 0.5 * (w.truth(r.pair) + w.truth(reversed(r.pair))) + noise(rng);
  return data;
}

TEST(ReciprocalKernel, KernelValueIsTheAverageOverBothDirections) {
  const Hyperparameters h = test_hyper();
  ModelConfig cfg;
  cfg.kernel = KernelKind::kReciprocal;
  const LocationPair a{{1, 2}, {14, 3}, 0}, b{{12, 4}, {2, 1}, 0};
  const double k = kernel_value(cfg, h, a, b);
  EXPECT_NEAR(k, 0.5 * (kernel_value(h, a, b) + kernel_value(h, a, reversed(b))), 1e-15);
  EXPECT_NEAR(k, kernel_value(cfg, h, a, reversed(b)), 1e-12);
  EXPECT_NEAR(k, kernel_value(cfg, h, reversed(a), b), 1e-12);
  EXPECT_GT(k, kernel_value(h, a, b));  // b is close to a reversed, far from a
}

TEST(ReciprocalKernel, PredictionsAndPmUtilityAreTheSameInBothDirections) {
  test::SyntheticWorld w;
  const auto data = w.readings(400, 24);
  auto map = map_with(data, reciprocal_config(MeanKind::kMapAware, 64));
  ASSERT_TRUE(map->set_model(pairs_of(data, 64), test_hyper()));
  std::mt19937_64 rng(25);
  std::vector<LocationPair> c;
  for (int i = 0; i < 37; ++i) c.push_back(w.random_pair(rng));
  std::vector<double> u(c.size()), mean(c.size()), var(c.size());
  map->pm_utility(c, u);
  map->predict(c, mean, var);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Prediction a = map->predict(c[i]), b = map->predict(reversed(c[i]));
    EXPECT_NEAR(a.mean_dbm, b.mean_dbm, 1e-9);
    EXPECT_NEAR(a.latent_var, b.latent_var, 1e-9);
    EXPECT_NEAR(u[i], a.latent_var + b.latent_var, 1e-9);
    EXPECT_DOUBLE_EQ(mean[i], a.mean_dbm);
    EXPECT_DOUBLE_EQ(var[i], a.latent_var);
  }
}

TEST(ReciprocalKernel, FitOnReciprocalDataBeatsTheIsotropicKernelAtTheSameM) {
  test::SyntheticWorld w;
  const auto data = reciprocal_readings(w, 1500, 27);
  std::mt19937_64 rng(28);
  std::vector<LocationPair> q;
  for (int i = 0; i < 400; ++i) q.push_back(w.random_pair(rng));
  auto rmse_of = [&](KernelKind kernel) {
    ModelConfig cfg;
    cfg.kernel = kernel;
    cfg.mean = MeanKind::kMapAware;
    cfg.inducing = 48;
    auto map = map_with(data, cfg);
    EXPECT_TRUE(map->fit(EvaluationBudget(200)).fitted);
    double se = 0.0;
    for (const auto& p : q) {
      const double t = 0.5 * (w.truth(p) + w.truth(reversed(p)));
      se += std::pow(map->predict(p).mean_dbm - t, 2);
    }
    return std::sqrt(se / static_cast<double>(q.size()));
  };
  const double iso = rmse_of(KernelKind::kIsotropic), rec = rmse_of(KernelKind::kReciprocal);
  EXPECT_LT(rec, 0.9 * iso) << "isotropic " << iso << " dB, reciprocal " << rec << " dB";
}

TEST(ReciprocalKernel, KMeansNeverPlacesTwoInducingPairsAsOnePairAndItsReverse) {
  test::SyntheticWorld w;
  auto data = w.readings(800, 29);
  // Every reading twice, once in each direction: a plain k-means would pair up centres.
  const std::size_t n = data.size();
  for (std::size_t i = 0; i < n; ++i) {
    Reading r = data[i];
    r.pair = reversed(r.pair);
    r.seq += 100000;
    data.push_back(r);
  }
  ModelConfig cfg = reciprocal_config(MeanKind::kConstant, 40);
  cfg.inducing_steps = 0;
  auto map = map_with(data, cfg);
  ASSERT_TRUE(map->fit(EvaluationBudget(3)).fitted);
  double nearest = INFINITY;
  for (int j = 0; j < map->inducing_count(); ++j) {
    for (int l = 0; l < map->inducing_count(); ++l) {
      if (j == l) continue;
      const LocationPair a = map->inducing_pair(j), b = reversed(map->inducing_pair(l));
      nearest = std::min(nearest, std::hypot(distance(a.src, b.src), distance(a.dst, b.dst)));
    }
  }
  EXPECT_GT(nearest, 1.0) << "two inducing pairs are (nearly) each other's reverse";
}

}  // namespace
}  // namespace commap::estimation

namespace commap::estimation {
namespace {

// A search started at a lengthscale far beyond the data's extent, where K_uu is numerically
// singular and the kernel absorbs the constant mean: rounding there once gave a "bound" of
// +1e16 with a constant of 1e9 dBm (office, 5400 readings, reciprocal kernel). A fit started
// there must end at a model as good as the one a fit from the usual start finds.
TEST(ReciprocalKernel, FitStartedAtAHugeLengthscaleStaysSane) {
  test::SyntheticWorld w;
  const auto data = w.readings(3000, 30);
  std::mt19937_64 rng(31);
  std::vector<LocationPair> q;
  for (int i = 0; i < 300; ++i) q.push_back(w.random_pair(rng));
  for (KernelKind kernel : {KernelKind::kReciprocal, KernelKind::kIsotropic}) {
    ModelConfig cfg;
    cfg.kernel = kernel;
    cfg.mean = MeanKind::kConstant;
    cfg.inducing = 64;
    auto usual = map_with(data, cfg);
    ASSERT_TRUE(usual->fit(EvaluationBudget(200)).fitted);
    auto far = map_with(data, cfg);
    Hyperparameters h = test_hyper();
    h.lengthscale[0] = h.lengthscale[1] = 190.0;
    h.beta[0] = -60.0;
    ASSERT_TRUE(far->set_model(pairs_of(data, 64), h));
    ASSERT_TRUE(far->fit(EvaluationBudget(200)).fitted);
    auto rmse = [&](const CommMap& m) {
      double se = 0.0;
      for (const auto& p : q) se += std::pow(m.predict(p).mean_dbm - w.truth(p), 2);
      return std::sqrt(se / static_cast<double>(q.size()));
    };
    const Hyperparameters& a = usual->hyper();
    const Hyperparameters& b = far->hyper();
    EXPECT_NEAR(b.beta[0], a.beta[0], 5.0) << to_string(kernel);
    EXPECT_NEAR(std::sqrt(b.noise_var), std::sqrt(a.noise_var), 0.2 * std::sqrt(a.noise_var)) << to_string(kernel);
    ASSERT_TRUE(std::isfinite(far->bound()));
    EXPECT_GT(far->bound(), usual->bound() - 0.01 * std::abs(usual->bound())) << to_string(kernel);
    EXPECT_LT(far->bound(), usual->bound() + 0.01 * std::abs(usual->bound())) << to_string(kernel);
    EXPECT_LT(rmse(*far), 1.2 * rmse(*usual) + 0.1) << to_string(kernel);
  }
}

}  // namespace
}  // namespace commap::estimation
