// The exact reference GP against a naive implementation (explicit inverse and determinant).
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "estimation/exact_gp.hpp"
#include "estimation/mean_function.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

// The kernels written out by hand: the seed's RBF, and its average over b and b reversed.
double hand_kernel(KernelKind kind, double s2, double len, const LocationPair& a, const LocationPair& b) {
  const Vec2 ds = a.src - b.src, dd = a.dst - b.dst;
  const double plain = s2 * std::exp(-(dot(ds, ds) + dot(dd, dd)) / (2.0 * len * len));
  if (kind != KernelKind::kReciprocal) return plain;
  const Vec2 es = a.src - b.dst, ed = a.dst - b.src;
  return 0.5 * (plain + s2 * std::exp(-(dot(es, es) + dot(ed, ed)) / (2.0 * len * len)));
}

TEST(ExactGp, LogMarginalMatchesNaiveFormula) {
  for (KernelKind kind : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
  test::SyntheticWorld w;
  const auto data = w.readings(60, 7);
  ModelConfig cfg;
  cfg.kernel = kind;
  cfg.mean = MeanKind::kPathLoss;
  Hyperparameters h;
  h.lengthscale[0] = h.lengthscale[1] = 6.0;
  h.signal_var = 9.0;
  h.noise_var = 1.5;
  h.beta[0] = -41.0;
  h.beta[1] = 2.1;
  const int n = static_cast<int>(data.size());
  Eigen::MatrixXd c(n, n);
  Eigen::VectorXd r(n);
  for (int i = 0; i < n; ++i) {
    r(i) = data[i].rssi_dbm - (h.beta[0] - 10.0 * h.beta[1] * std::log10(std::max(distance(data[i].pair.src, data[i].pair.dst), 1.0)));
    for (int j = 0; j < n; ++j) c(i, j) = hand_kernel(kind, 9.0, 6.0, data[i].pair, data[j].pair) + (i == j ? 1.5 : 0.0);
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(c);
  const double naive = -0.5 * r.dot(lu.inverse() * r) - 0.5 * std::log(lu.determinant()) -
                       0.5 * n * std::log(2.0 * std::numbers::pi);
  EXPECT_NEAR(ExactGp::log_marginal(data, cfg, h, BetaMode::kFixed), naive, 1e-8 * std::abs(naive)) << to_string(kind);
  }
}

TEST(ExactGp, PredictionMatchesNaiveFormula) {
  for (KernelKind kind : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
  test::SyntheticWorld w;
  const auto data = w.readings(40, 8);
  ModelConfig cfg;
  cfg.kernel = kind;
  cfg.mean = MeanKind::kConstant;
  Hyperparameters h;
  h.lengthscale[0] = h.lengthscale[1] = 8.0;
  h.signal_var = 16.0;
  h.noise_var = 2.0;
  h.beta[0] = -60.0;
  const int n = static_cast<int>(data.size());
  Eigen::MatrixXd c(n, n);
  Eigen::VectorXd r(n);
  for (int i = 0; i < n; ++i) {
    r(i) = data[i].rssi_dbm + 60.0;
    for (int j = 0; j < n; ++j) c(i, j) = hand_kernel(kind, 16.0, 8.0, data[i].pair, data[j].pair) + (i == j ? 2.0 : 0.0);
  }
  const Eigen::MatrixXd ci = c.inverse();
  std::mt19937_64 rng(3);
  std::vector<LocationPair> q;
  for (int i = 0; i < 10; ++i) q.push_back(w.random_pair(rng));
  std::vector<double> mean(q.size()), var(q.size());
  ExactGp::predict(data, cfg, h, q, mean, var, BetaMode::kFixed);
  for (std::size_t t = 0; t < q.size(); ++t) {
    Eigen::VectorXd ks(n);
    for (int i = 0; i < n; ++i) ks(i) = hand_kernel(kind, 16.0, 8.0, q[t], data[i].pair);
    EXPECT_NEAR(mean[t], -60.0 + ks.dot(ci * r), 1e-8) << to_string(kind);
    EXPECT_NEAR(var[t], hand_kernel(kind, 16.0, 8.0, q[t], q[t]) - ks.dot(ci * ks), 1e-8) << to_string(kind);
  }
  }
}

}  // namespace
}  // namespace commap::estimation
