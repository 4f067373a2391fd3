// The sparse map's mathematics against the exact GP: the VFE bound is below the exact log
// likelihood and equal to it when the inducing pairs are the data; sparse predictions converge
// to exact ones as M grows; incremental adds equal a rebuild; the PM utility is the sum of the
// two directions' variances.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "estimation/comm_map.hpp"
#include "estimation/exact_gp.hpp"
#include "estimation/mean_function.hpp"
#include "estimation/model_prior.hpp"
#include "estimation/vfe.hpp"
#include "tests/estimation/dense_model.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

using test::pairs_of;
using test::test_hyper;

// The seed's isotropic kernel unless told otherwise.
std::unique_ptr<CommMap> map_with(const std::vector<Reading>& data, MeanKind mean, int m,
                                  KernelKind kernel = KernelKind::kIsotropic) {
  ModelConfig cfg;
  cfg.kernel = kernel;
  cfg.mean = mean;
  cfg.inducing = m;
  // These tests check the sparse VFE posterior against its formulas; the local correction on
  // top of it has its own tests (local_correction_test.cpp).
  cfg.local_correction = false;
  auto map = CommMap::create(cfg);
  for (const auto& r : data) EXPECT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  return map;
}

// The exact GP's log likelihood (beta integrated out, as in the map) plus the hyperparameters'
// log priors: the objective a map's bound() reports.
double exact_objective(const std::vector<Reading>& data, const ModelConfig& cfg, const Hyperparameters& h) {
  return ExactGp::log_marginal(data, cfg, h) + log_prior_variances(h.signal_var, h.noise_var) +
         log_prior_lengthscales(cfg.kernel, h.lengthscale);
}

// Each of these against the exact GP with the same kernel: the seed's isotropic one and the
// reciprocal one (which tests/estimation/reciprocal_kernel_test.cpp covers otherwise).
constexpr KernelKind kKernels[] = {KernelKind::kIsotropic, KernelKind::kReciprocal};

TEST(Vfe, BoundEqualsExactLikelihoodWhenInducingPairsAreTheData) {
  test::SyntheticWorld w;
  const auto data = w.readings(90, 11);
  for (KernelKind kernel : kKernels) {
    for (MeanKind mean : {MeanKind::kConstant, MeanKind::kPathLoss, MeanKind::kMapAware}) {
      auto map = map_with(data, mean, 90, kernel);
      const Hyperparameters h = test_hyper();
      ASSERT_TRUE(map->set_model(pairs_of(data, 90), h));
      const double exact = exact_objective(data, map->config(), h);
      EXPECT_NEAR(map->bound(), exact, 1e-4 * std::abs(exact)) << to_string(kernel) << " " << to_string(mean);
    }
  }
}

TEST(Vfe, BoundIsBelowExactLikelihoodAndTightensWithMoreInducingPairs) {
  test::SyntheticWorld w;
  const auto data = w.readings(150, 12);
  for (KernelKind kernel : kKernels) {
    auto map = map_with(data, MeanKind::kPathLoss, 150, kernel);
    const Hyperparameters h = test_hyper();
    const double exact = exact_objective(data, map->config(), h);
    double previous = -INFINITY;
    for (std::size_t m : {5u, 15u, 40u, 100u}) {
      ASSERT_TRUE(map->set_model(pairs_of(data, m), h));
      EXPECT_LT(map->bound(), exact) << to_string(kernel) << " M=" << m;
      EXPECT_GT(map->bound(), previous) << to_string(kernel) << " M=" << m;  // nested inducing sets: the bound can only rise
      previous = map->bound();
    }
  }
}

TEST(Vfe, SparsePredictionsConvergeToExactOnesAsMGrows) {
  test::SyntheticWorld w;
  const auto data = w.readings(120, 13);
  std::mt19937_64 rng(5);
  std::vector<LocationPair> q;
  for (int i = 0; i < 50; ++i) q.push_back(w.random_pair(rng));
  for (KernelKind kernel : kKernels) {
    auto map = map_with(data, MeanKind::kMapAware, 120, kernel);
    const Hyperparameters h = test_hyper();
    std::vector<double> em(q.size()), ev(q.size()), sm(q.size()), sv(q.size());
    ExactGp::predict(data, map->config(), h, q, em, ev);
    double previous = INFINITY;
    for (std::size_t m : {10u, 30u, 60u, 120u}) {
      ASSERT_TRUE(map->set_model(pairs_of(data, m), h));
      map->predict(q, sm, sv);
      double err = 0.0;
      for (std::size_t i = 0; i < q.size(); ++i) err = std::max({err, std::abs(sm[i] - em[i]), std::abs(sv[i] - ev[i])});
      EXPECT_LT(err, previous) << to_string(kernel) << " M=" << m;
      previous = err;
    }
    EXPECT_LT(previous, 1e-3) << to_string(kernel);  // M = n: the sparse posterior is the exact one (up to jitter)
  }
}

TEST(Vfe, IncrementalAddsEqualARebuildFromTheStore) {
  test::SyntheticWorld w;
  const auto data = w.readings(200, 14);
  const Hyperparameters h = test_hyper();
  std::vector<Reading> first(data.begin(), data.begin() + 120);
  auto inc = map_with(first, MeanKind::kMapAware, 40);
  ASSERT_TRUE(inc->set_model(pairs_of(data, 40), h));
  for (std::size_t i = 120; i < data.size(); ++i) ASSERT_EQ(inc->add(data[i]), ReadingStore::AddResult::kAdded);
  EXPECT_EQ(inc->pending_readings(), 80u);
  ASSERT_TRUE(inc->refresh());
  EXPECT_EQ(inc->pending_readings(), 0u);
  auto all = map_with(data, MeanKind::kMapAware, 40);
  ASSERT_TRUE(all->set_model(pairs_of(data, 40), h));
  EXPECT_NEAR(inc->bound(), all->bound(), 1e-9 * std::abs(all->bound()));
  std::mt19937_64 rng(6);
  for (int i = 0; i < 20; ++i) {
    const LocationPair q = w.random_pair(rng);
    const Prediction a = inc->predict(q), b = all->predict(q);
    EXPECT_NEAR(a.mean_dbm, b.mean_dbm, 1e-8);
    EXPECT_NEAR(a.latent_var, b.latent_var, 1e-8);
  }
}

// The triangular-factor variance path against the dense model (every matrix explicit).
TEST(Vfe, VarianceFactorMatchesTheReferenceFormula) {
  test::SyntheticWorld w;
  const auto data = w.readings(300, 15);
  auto map = map_with(data, MeanKind::kConstant, 30);
  const Hyperparameters h = test_hyper();
  const auto z = pairs_of(data, 30);
  ASSERT_TRUE(map->set_model(z, h));
  const test::DenseModel dense(map->config(), h, z, data);
  std::mt19937_64 rng(7);
  for (int t = 0; t < 20; ++t) {
    const LocationPair q = w.random_pair(rng);
    double dm = 0.0, dv = 0.0;
    dense.predict(q, dm, dv);
    EXPECT_NEAR(map->predict(q).latent_var, dv, 1e-6 * h.signal_var);
  }
}

TEST(Vfe, PmUtilityIsTheSumOfBothDirectionsVariances) {
  test::SyntheticWorld w;
  const auto data = w.readings(400, 16);
  auto map = map_with(data, MeanKind::kMapAware, 64);
  ASSERT_TRUE(map->set_model(pairs_of(data, 64), test_hyper()));
  std::mt19937_64 rng(8);
  std::vector<LocationPair> c;
  for (int i = 0; i < 37; ++i) c.push_back(w.random_pair(rng));
  std::vector<double> u(c.size());
  map->pm_utility(c, u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const LocationPair rev{c[i].dst, c[i].src, c[i].walls};
    EXPECT_NEAR(u[i], map->predict(c[i]).latent_var + map->predict(rev).latent_var, 1e-10);
  }
  // Batch predictions equal single ones, including a partial last tile.
  std::vector<double> mean(c.size()), var(c.size());
  map->predict(c, mean, var);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_DOUBLE_EQ(mean[i], map->predict(c[i]).mean_dbm);
    EXPECT_DOUBLE_EQ(var[i], map->predict(c[i]).latent_var);
  }
}

TEST(Vfe, WithoutAPosteriorPredictionsAreThePrior) {
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
    ModelConfig cfg;
    cfg.kernel = kernel;
    cfg.mean = MeanKind::kPathLoss;
    auto map = CommMap::create(cfg);
    const LocationPair q{{0, 0}, {10, 0}, 0};
    EXPECT_FALSE(map->ready());
    const Prediction p = map->predict(q);
    EXPECT_DOUBLE_EQ(p.mean_dbm, map->prior_mean(q));
    // The kernel's prior variance plus beta's: h(q)' Bp h(q).
    const BetaPrior bp = beta_prior(cfg.mean);
    double hq[kMaxMeanFeatures] = {0.0, 0.0, 0.0};
    mean_features(cfg, q, hq);
    const double beta_var = hq[0] * hq[0] * bp.sd[0] * bp.sd[0] + hq[1] * hq[1] * bp.sd[1] * bp.sd[1];
    EXPECT_NEAR(p.latent_var, kernel_value(cfg, map->hyper(), q, q) + beta_var, 1e-9) << to_string(kernel);
    EXPECT_FALSE(map->set_model({}, Hyperparameters{}));
  }
  // The reciprocal kernel's prior variance: s2 (1 + exp(-|a - b|^2 / l^2)) / 2.
  ModelConfig cfg;
  cfg.kernel = KernelKind::kReciprocal;
  auto map = CommMap::create(cfg);
  const auto& h = map->hyper();
  const LocationPair q{{0, 0}, {10, 0}, 0};
  EXPECT_NEAR(map->predict(q).latent_var - map->prior_latent_var(q) + h.signal_var * 0.5 * (1.0 + std::exp(-100.0 / (h.lengthscale[0] * h.lengthscale[0]))),
              h.signal_var * 0.5 * (1.0 + std::exp(-100.0 / (h.lengthscale[0] * h.lengthscale[0]))), 1e-12);
}

TEST(Vfe, LinkProbabilityFollowsTheGaussianTail) {
  test::SyntheticWorld w;
  const auto data = w.readings(300, 17);
  auto map = map_with(data, MeanKind::kMapAware, 40);
  ASSERT_TRUE(map->set_model(pairs_of(data, 40), test_hyper()));
  const LocationPair q = data[3].pair;
  const Prediction p = map->predict(q);
  EXPECT_NEAR(map->link_probability(q, p.mean_dbm), 0.5, 1e-12);
  const double sd = std::sqrt(p.latent_var + map->hyper().noise_var);
  EXPECT_NEAR(map->link_probability(q, p.mean_dbm - sd, true), 0.841344746, 1e-6);
  EXPECT_LT(map->link_probability(q, p.mean_dbm + 10.0 * sd), 1e-6);
}

// Phi = L^-1 Psi2 L^-T is semi-definite in exact arithmetic. At lengthscales long against the
// pairs' spread K_uu sits at its jitter and rounding of the sums, amplified by K_uu^-1, makes it
// indefinite; Vfe measures that (minus Phi's most negative eigenvalue) and refuses a gamma at
// which it would move B = I + gamma Phi by more than 1e-3 (on 30000 readings such a gamma made
// the bound take the residuals for noise). Healthy sums measure no rounding at all.
TEST(Vfe, MeasuresPhisRoundingAndRefusesTheGammasItWouldMove) {
  test::SyntheticWorld w;
  const auto data = w.readings(20000, 19);
  ModelConfig cfg;
  cfg.mean = MeanKind::kPathLoss;
  cfg.kernel = KernelKind::kIsotropic;
  const int m = 96, p = mean_feature_count(cfg.mean);
  MatZ z(kInputDim, m);
  for (int j = 0; j < m; ++j) {
    const LocationPair& q = data[static_cast<std::size_t>(j)].pair;
    z.col(j) << q.src.x, q.src.y, q.dst.x, q.dst.y;
  }
  TargetSums ts;
  for (const double len : {3.0, 80.0}) {
    SCOPED_TRACE(len);
    const PairKernel kernel(cfg.kernel, len, len);
    MatM4 zs;
    kernel.scale(z, zs);
    auto vfe = std::make_unique<Vfe>();
    vfe->set_beta_prior(beta_prior(cfg.mean));
    auto ks = std::make_unique<KernelSums>();
    vfe->rebuild(data, cfg, kernel, zs, *ks, ts);
    ASSERT_TRUE(vfe->factorize(kernel, zs, cfg.jitter, *ks, p));
    // Phi again, as factorize forms it, and its smallest eigenvalue by Eigen's solver.
    auto kuu = std::make_unique<MatMM>(), scratch = std::make_unique<MatMM>(), phi = std::make_unique<MatMM>();
    kernel.gram(zs, *kuu, *scratch);
    kuu->diagonal().array() += cfg.jitter;
    const Eigen::LLT<MatMM> l(*kuu);
    *phi = ks->psi2.selfadjointView<Eigen::Lower>();
    l.matrixL().solveInPlace(*phi);
    phi->transposeInPlace();
    l.matrixL().solveInPlace(*phi);
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(*phi)).eigenvalues()(0);
    const double rounding = vfe->phi_rounding();
    if (len == 3.0) {
      EXPECT_GT(smallest, 0.0);
      EXPECT_EQ(rounding, 0.0);
      continue;
    }
    ASSERT_LT(smallest, -1e-9) << "the sums at 80 m should have rounding to measure";
    EXPECT_NEAR(rounding, -smallest, 1e-6 * std::abs(smallest));
    double sn2 = 0.0;
    VecP beta;
    const double ok_gamma = 0.5e-3 / rounding, refused_gamma = 2e-3 / rounding;
    EXPECT_TRUE(std::isfinite(vfe->collapsed_bound(std::log(ok_gamma), ts, ks->kdiag, cfg.noise_var_min, sn2, beta)));
    EXPECT_EQ(vfe->collapsed_bound(std::log(refused_gamma), ts, ks->kdiag, cfg.noise_var_min, sn2, beta), -INFINITY);
    // The optimum stays where rounding cannot have moved it, with a noise of the data's scale
    // (SyntheticWorld's noise sd is 1 dB; its smooth bump adds some at this lengthscale).
    Hyperparameters h;
    EXPECT_TRUE(std::isfinite(vfe->optimum(ts, ks->kdiag, cfg.noise_var_min, h)));
    EXPECT_LE(h.signal_var / h.noise_var, 1.0001e-3 / rounding);
    EXPECT_GT(h.noise_var, 0.5);
  }
}

}  // namespace
}  // namespace commap::estimation
