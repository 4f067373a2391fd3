// Exact GP reference: Cholesky of K + sn2 I (Rasmussen and Williams, Algorithm 2.1).
#include "estimation/exact_gp.hpp"

#include <cmath>
#include <numbers>

#include "estimation/mean_function.hpp"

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
// The noisy covariance K_ff + sn2 I (lower triangle; LLT reads only that) and the residuals
// r = y - m(X) that both the likelihood and the prediction start from.
void noisy_system(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h,
                  Eigen::MatrixXd& k, Eigen::VectorXd& r) {
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  k.resize(n, n);
  r.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& di = data[static_cast<std::size_t>(i)];
    r(i) = di.rssi_dbm - mean_value(cfg, h, di.pair);
    for (Eigen::Index j = 0; j <= i; ++j) k(i, j) = kernel_value(cfg, h, di.pair, data[static_cast<std::size_t>(j)].pair);
    k(i, i) += h.noise_var;
  }
}
}  // namespace

double ExactGp::log_marginal(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h0) {
  const Hyperparameters h = effective(cfg, h0);
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  Eigen::MatrixXd k;
  Eigen::VectorXd r;
  noisy_system(data, cfg, h, k, r);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success) return -INFINITY;
  const Eigen::VectorXd a = llt.matrixL().solve(r);
  const double logdet = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  return -0.5 * a.squaredNorm() - 0.5 * logdet - 0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
}

void ExactGp::predict(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h0,
                      std::span<const LocationPair> query, std::span<double> mean, std::span<double> latent_var) {
  const Hyperparameters h = effective(cfg, h0);
  const Eigen::Index n = static_cast<Eigen::Index>(data.size());
  Eigen::MatrixXd k;
  Eigen::VectorXd r;
  noisy_system(data, cfg, h, k, r);
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  const Eigen::VectorXd alpha = llt.solve(r);
  Eigen::VectorXd ks(n);
  for (std::size_t q = 0; q < query.size(); ++q) {
    for (Eigen::Index i = 0; i < n; ++i) ks(i) = kernel_value(cfg, h, query[q], data[static_cast<std::size_t>(i)].pair);
    mean[q] = mean_value(cfg, h, query[q]) + ks.dot(alpha);
    const Eigen::VectorXd v = llt.matrixL().solve(ks);
    latent_var[q] = kernel_value(cfg, h, query[q], query[q]) - v.squaredNorm();
  }
}

}  // namespace commap::estimation
