// The map's model (estimation/vfe.hpp: the sparse GP with the mean's coefficients integrated
// out, under the priors of model_prior.hpp) against its dense form (dense_model.hpp) to 1e-6,
// and what the priors promise: a map sane from its first readings, and no valid data refused.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "estimation/comm_map.hpp"
#include "tests/estimation/dense_model.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

std::unique_ptr<CommMap> sparse_map(const std::vector<Reading>& data, MeanKind mean, KernelKind kernel, int m) {
  ModelConfig cfg;
  cfg.kernel = kernel;
  cfg.mean = mean;
  cfg.inducing = m;
  cfg.local_correction = false;  // the model alone: nothing added after (README.md, "Model")
  auto map = CommMap::create(cfg);
  for (const auto& r : data) EXPECT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  return map;
}

// 12 inducing pairs off the readings (every fifth, moved), so Q_ff is a real approximation.
std::vector<LocationPair> inducing_of(const std::vector<Reading>& data) {
  std::vector<LocationPair> z;
  for (std::size_t j = 0; j < 12; ++j) {
    LocationPair q = data[j * 5].pair;
    q.src.x += 0.9;
    q.dst.y -= 0.6;
    z.push_back(q);
  }
  return z;
}

TEST(VfeReference, ObjectivePredictionsAndBetaMatchTheDenseModel) {
  test::SyntheticWorld w;
  const auto data = w.readings(60, 41);
  std::mt19937_64 rng(42);
  std::vector<LocationPair> q;
  for (int i = 0; i < 30; ++i) q.push_back(w.random_pair(rng));
  q.push_back(data[7].pair);                          // a reading's own pair
  q.push_back({{5.0, 5.0}, {5.2, 5.1}, 0});           // the two ends nearly together
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kArd, KernelKind::kReciprocal}) {
    for (MeanKind mean : {MeanKind::kConstant, MeanKind::kPathLoss, MeanKind::kMapAware}) {
      auto map = sparse_map(data, mean, kernel, 12);
      Hyperparameters h = test::test_hyper();
      if (kernel == KernelKind::kArd) h.lengthscale[1] = 13.0;
      const auto z = inducing_of(data);
      ASSERT_TRUE(map->set_model(z, h));
      const test::DenseModel dense(map->config(), h, z, data);
      const double f = dense.objective();
      EXPECT_NEAR(map->bound(), f, 1e-6 * std::max(1.0, std::abs(f))) << to_string(kernel) << " " << to_string(mean);
      const Eigen::VectorXd beta = dense.beta_mean();
      for (int u = 0; u < mean_feature_count(mean); ++u)
        EXPECT_NEAR(map->hyper().beta[u], beta(u), 1e-6) << to_string(kernel) << " " << to_string(mean) << " " << u;
      std::vector<double> sm(q.size()), sv(q.size());
      map->predict(q, sm, sv);
      for (std::size_t i = 0; i < q.size(); ++i) {
        double dm = 0.0, dv = 0.0;
        dense.predict(q[i], dm, dv);
        EXPECT_NEAR(sm[i], dm, 1e-6) << to_string(kernel) << " " << to_string(mean) << " pair " << i;
        EXPECT_NEAR(sv[i], dv, 1e-6) << to_string(kernel) << " " << to_string(mean) << " pair " << i;
      }
      // The PM utility is the same model's variance, both directions.
      std::vector<double> u(q.size());
      map->pm_utility(q, u);
      for (std::size_t i = 0; i < q.size(); ++i) {
        double m1 = 0.0, v1 = 0.0, m2 = 0.0, v2 = 0.0;
        dense.predict(q[i], m1, v1);
        dense.predict({q[i].dst, q[i].src, q[i].walls}, m2, v2);
        EXPECT_NEAR(u[i], v1 + v2, 1e-6) << to_string(kernel) << " " << to_string(mean) << " pair " << i;
      }
    }
  }
}

// Before any reading the map is its prior: the prior mean, with beta's variance in the
// variance, the same numbers the dense model gives with no data.
TEST(VfeReference, TheUnfittedMapIsThePrior) {
  for (MeanKind mean : {MeanKind::kConstant, MeanKind::kPathLoss, MeanKind::kMapAware}) {
    ModelConfig cfg;
    cfg.mean = mean;
    auto map = CommMap::create(cfg);
    const test::DenseModel dense(map->config(), map->hyper(), {}, {});
    for (const LocationPair& x : {LocationPair{{0, 0}, {10, 0}, 1}, LocationPair{{3, 4}, {30, 14}, 4}}) {
      double dm = 0.0, dv = 0.0;
      dense.predict(x, dm, dv);
      const Prediction p = map->predict(x);
      EXPECT_NEAR(p.mean_dbm, dm, 1e-9) << to_string(mean);
      EXPECT_NEAR(p.latent_var, dv, 1e-9) << to_string(mean);
      EXPECT_NEAR(map->prior_latent_var(x), dv, 1e-9) << to_string(mean);
      // The field's share alone (the planners' yardstick): k(x, x), without beta's.
      EXPECT_NEAR(map->prior_field_var(x), kernel_value(map->config(), map->hyper(), x, x), 1e-9) << to_string(mean);
      EXPECT_LT(map->prior_field_var(x), map->prior_latent_var(x)) << "beta's prior adds variance";
    }
  }
}

struct Score {
  double rmse = 0.0, cover95 = 0.0;
};
template <class Predict>
Score score(const test::SyntheticWorld& w, std::uint64_t seed, Predict&& predict) {
  std::mt19937_64 rng(seed);
  double se = 0.0;
  int covered = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const LocationPair q = w.random_pair(rng);
    double m = 0.0, v = 0.0;
    predict(q, m, v);
    const double e = m - w.truth(q);
    se += e * e;
    covered += std::abs(e) <= 1.96 * std::sqrt(v) ? 1 : 0;
  }
  return {std::sqrt(se / n), static_cast<double>(covered) / n};
}

// A map with a few readings, all taken close together as at a mission's start, is never worse
// than its prior on the whole building, and with the map-aware mean (the default) its 95 %
// interval still covers the truth. The means that know no walls cannot be honest there: short
// links in a wall-free corner say nothing of the walls between far pairs, and the constant
// mean not even of the distance; for them the test asks only that the map stay near its prior
// and that nothing run away (README.md, "The prior and the first readings").
TEST(VfeReference, AMapOfItsFirstReadingsIsNoWorseThanItsPrior) {
  test::SyntheticWorld w;
  w.p0 = -45.0;  // the truth away from the prior's centre: -40 dBm, 2.5, 4 dB
  w.slope = 2.9;
  w.wall_db = 6.0;
  for (std::size_t n : {10u, 36u}) {
    // Readings with both ends in a 6 m x 6 m corner (robots leaving their start).
    std::mt19937_64 rng(7 + n);
    std::uniform_real_distribution<double> u(0.0, 6.0);
    std::normal_distribution<double> noise(0.0, 2.0);
    std::vector<Reading> data;
    for (std::size_t i = 0; i < n; ++i) {
      Reading r;
      r.pair = {{u(rng), u(rng)}, {u(rng), u(rng)}, 0};
      r.rssi_dbm = w.truth(r.pair) + noise(rng);
      r.robot = 1;
      r.seq = static_cast<std::uint32_t>(i);
      data.push_back(r);
    }
    for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
      for (MeanKind mean : {MeanKind::kConstant, MeanKind::kPathLoss, MeanKind::kMapAware}) {
        ModelConfig cfg;
        cfg.mean = mean;
        cfg.kernel = kernel;
        auto prior = CommMap::create(cfg);
        auto map = CommMap::create(cfg);
        for (const auto& r : data) map->add(r);
        ASSERT_TRUE(map->fit(EvaluationBudget(200)).fitted);
        const Score sp = score(w, 3, [&](const LocationPair& q, double& m, double& v) {
          const Prediction p = prior->predict(q);
          m = p.mean_dbm;
          v = p.latent_var;
        });
        const Score sm = score(w, 3, [&](const LocationPair& q, double& m, double& v) {
          const Prediction p = map->predict(q);
          m = p.mean_dbm;
          v = p.latent_var;
        });
        const auto& hh = map->hyper();
        const std::string what = std::to_string(n) + " " + to_string(kernel) + " " + to_string(mean) + " l=" +
                                 std::to_string(hh.lengthscale[0]) + " s2=" + std::to_string(hh.signal_var) +
                                 " sn2=" + std::to_string(hh.noise_var) + " beta=" + std::to_string(hh.beta[0]) + "," +
                                 std::to_string(hh.beta[1]) + "," + std::to_string(hh.beta[2]);
        if (mean == MeanKind::kMapAware) {
          EXPECT_LE(sm.rmse, sp.rmse * 1.05) << what << ": map " << sm.rmse << " prior " << sp.rmse;
          EXPECT_GE(sm.cover95, 0.85) << what << ": rmse " << sm.rmse;
        } else {
          EXPECT_LE(sm.rmse, sp.rmse * 1.2) << what << ": map " << sm.rmse << " prior " << sp.rmse;
        }
        EXPECT_LE(map->hyper().signal_var, 30.0 * 30.0) << what;
      }
    }
  }
}

// Readings of the seed's signal model with other plausible parameters (a stronger transmitter,
// a steeper exponent, heavier walls, more noise) are fitted by every mean and kernel, with
// hyperparameters inside the map file's ranges (nothing runs away; save would accept them).
TEST(VfeReference, NoValidDataIsRefused) {
  struct Case { double p0, slope, wall, noise, bump; };
  for (const Case c : {Case{-30.0, 3.5, 8.0, 4.0, 6.0}, Case{-50.0, 1.6, 1.0, 0.5, 1.0}, Case{-38.0, 2.3, 3.37, 0.0, 0.0},
                       Case{-20.0, 4.5, 12.0, 6.0, 10.0}}) {
    test::SyntheticWorld w;
    w.p0 = c.p0; w.slope = c.slope; w.wall_db = c.wall; w.noise_sd = c.noise; w.bump_db = c.bump;
    const auto data = w.readings(400, 51);
    for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kArd, KernelKind::kReciprocal}) {
      for (MeanKind mean : {MeanKind::kConstant, MeanKind::kPathLoss, MeanKind::kMapAware}) {
        ModelConfig cfg;
        cfg.mean = mean;
        cfg.kernel = kernel;
        cfg.inducing = 48;
        auto map = CommMap::create(cfg);
        for (const auto& r : data) map->add(r);
        const std::string what = std::to_string(c.p0) + " " + to_string(kernel) + " " + to_string(mean);
        ASSERT_TRUE(map->fit(EvaluationBudget(60)).fitted) << what;
        const Hyperparameters& h = map->hyper();
        EXPECT_LE(h.signal_var, kMaxModelVariance) << what;
        EXPECT_LE(h.noise_var, kMaxModelVariance) << what;
        EXPECT_LE(std::abs(h.beta[0]), 300.0) << what;
        EXPECT_LE(std::abs(h.beta[1]), 100.0) << what;
        EXPECT_LE(std::abs(h.beta[2]), 300.0) << what;
        // And the map is a good one: its RMSE over the box is within the signal's own scale.
        const Score s = score(w, 9, [&](const LocationPair& q, double& m, double& v) {
          const Prediction p = map->predict(q);
          m = p.mean_dbm;
          v = p.latent_var;
        });
        // (The constant mean leaves the path loss to M = 48 inducing pairs: coarser.)
        EXPECT_LT(s.rmse, (mean == MeanKind::kConstant ? 4.0 : 2.0) + c.bump) << what;
      }
    }
  }
}

}  // namespace
}  // namespace commap::estimation
