// Exact GP reference: Cholesky of K + sn2 I (Rasmussen and Williams, Algorithm 2.1).
#include "estimation/exact_gp.hpp"

#include <cmath>
#include <numbers>

#include "estimation/mean_function.hpp"
#include "estimation/model_prior.hpp"

namespace commap::estimation {

double kernel_value(const Hyperparameters& h, const LocationPair& a, const LocationPair& b) {
  const Vec2 ds = a.src - b.src, dd = a.dst - b.dst;
  const double ls = h.lengthscale[0], ld = h.lengthscale[1];
  return h.signal_var * std::exp(-0.5 * (dot(ds, ds) / (ls * ls) + dot(dd, dd) / (ld * ld)));
}

double kernel_value(const ModelConfig& cfg, const Hyperparameters& h, const LocationPair& a, const LocationPair& b) {
  if (cfg.kernel != KernelKind::kReciprocal) return kernel_value(h, a, b);
  const LocationPair rb{b.dst, b.src, b.walls};
  return 0.5 * (kernel_value(h, a, b) + kernel_value(h, a, rb));
}

namespace {
Hyperparameters effective(const ModelConfig& cfg, Hyperparameters h) {
  if (shared_lengthscale(cfg.kernel)) h.lengthscale[1] = h.lengthscale[0];
  return h;
}
// The covariance of the mean's share: h(a)' Bp h(b) when beta is integrated out, else 0.
double mean_cov(const ModelConfig& cfg, const LocationPair& a, const LocationPair& b, BetaMode beta) {
  if (beta == BetaMode::kFixed) return 0.0;
  const BetaPrior bp = beta_prior(cfg.mean);
  double ha[kMaxMeanFeatures], hb[kMaxMeanFeatures];
  mean_features(cfg, a, ha);
  mean_features(cfg, b, hb);
  double c = 0.0;
  for (int u = 0; u < mean_feature_count(cfg.mean); ++u) c += ha[u] * hb[u] * bp.sd[u] * bp.sd[u];
  return c;
}
// The mean: h(x)' beta (fixed) or h(x)' b0 (integrated).
double mean_of(const ModelConfig& cfg, const Hyperparameters& h, const LocationPair& x, BetaMode beta) {
  if (beta == BetaMode::kFixed) return mean_value(cfg, h, x);
  Hyperparameters hb = h;
  const BetaPrior bp = beta_prior(cfg.mean);
  for (int u = 0; u < kMaxMeanFeatures; ++u) hb.beta[u] = bp.mean[u];
  return mean_value(cfg, hb, x);
}
double total_cov(const ModelConfig& cfg, const Hyperparameters& h, const LocationPair& a, const LocationPair& b,
                 BetaMode beta) {
  return kernel_value(cfg, h, a, b) + mean_cov(cfg, a, b, beta);
}
// The noisy covariance + sn2 I (lower triangle; LLT reads only that) and the residuals
// r = y - m(X) that both the likelihood and the prediction start from.
void noisy_system(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h, BetaMode beta,
                  Eigen::MatrixXd& k, Eigen::VectorXd& r) {
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  k.resize(n, n);
  r.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& di = data[static_cast<std::size_t>(i)];
    r(i) = di.rssi_dbm - mean_of(cfg, h, di.pair, beta);
    for (Eigen::Index j = 0; j <= i; ++j) k(i, j) = total_cov(cfg, h, di.pair, data[static_cast<std::size_t>(j)].pair, beta);
    k(i, i) += h.noise_var;
  }
}
}  // namespace

double ExactGp::log_marginal(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h0,
                             BetaMode beta) {
  const Hyperparameters h = effective(cfg, h0);
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  Eigen::MatrixXd k;
  Eigen::VectorXd r;
  noisy_system(data, cfg, h, beta, k, r);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success) return -INFINITY;
  const Eigen::VectorXd a = llt.matrixL().solve(r);
  const double logdet = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  return -0.5 * a.squaredNorm() - 0.5 * logdet - 0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
}

void ExactGp::predict(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h0,
                      std::span<const LocationPair> query, std::span<double> mean, std::span<double> latent_var,
                      BetaMode beta) {
  const Hyperparameters h = effective(cfg, h0);
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  Eigen::MatrixXd k;
  Eigen::VectorXd r;
  noisy_system(data, cfg, h, beta, k, r);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  const Eigen::VectorXd alpha = llt.solve(r);
  Eigen::VectorXd ks(n);
  for (std::size_t q = 0; q < query.size(); ++q) {
    for (Eigen::Index i = 0; i < n; ++i) ks(i) = total_cov(cfg, h, query[q], data[static_cast<std::size_t>(i)].pair, beta);
    mean[q] = mean_of(cfg, h, query[q], beta) + ks.dot(alpha);
    const Eigen::VectorXd v = llt.matrixL().solve(ks);
    latent_var[q] = total_cov(cfg, h, query[q], query[q], beta) - v.squaredNorm();
  }
}

}  // namespace commap::estimation
