// The map's model written out densely for tests: every matrix explicit, n and M small. The
// sparse GP (VFE) with the mean's coefficients integrated out, in the form of an augmented
// kernel: y ~ N(H b0, Q_ff + H Bp H' + sn2 I) with Q_ff = K_fu K_uu^-1 K_uf, the bound
// log N(...) - tr(K_ff - Q_ff) / (2 sn2) plus the hyperparameters' log priors, and the
// prediction as Gaussian conditioning on that joint. It shares nothing with estimation/vfe.cpp
// but the kernel (exact_gp.hpp), the mean's features and the priors' numbers.
#pragma once

#include "estimation/eigen_config.hpp"

#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "estimation/exact_gp.hpp"
#include "estimation/mean_function.hpp"
#include "estimation/model_prior.hpp"

namespace commap::estimation::test {

struct DenseModel {
  ModelConfig cfg;
  Hyperparameters h;
  std::vector<LocationPair> z;
  std::vector<Reading> data;
  // Derived.
  Eigen::MatrixXd kuu, kuf, hmat, bp, c;
  Eigen::VectorXd b0, r0, c_inv_r0;
  Eigen::LLT<Eigen::MatrixXd> c_llt, kuu_llt;
  int p = 0;
  int n_obs_ = 0;  // the readings; the rest of data are pseudo-readings

  Eigen::VectorXd features(const LocationPair& x) const {
    double f[kMaxMeanFeatures];
    mean_features(cfg, x, f);
    Eigen::VectorXd v(p);
    for (int u = 0; u < p; ++u) v(u) = f[u];
    return v;
  }
  double k(const LocationPair& a, const LocationPair& b) const { return kernel_value(cfg, h, a, b); }

  // Pseudo-readings (EP sites of censored readings): pair, target and noise variance each,
  // after the readings; they enter predictions, not objective().
  struct Pseudo {
    LocationPair pair;
    double y = 0.0, noise_var = 1.0;
  };

  DenseModel(const ModelConfig& c0, Hyperparameters h0, std::vector<LocationPair> z0, std::span<const Reading> d,
             std::span<const Pseudo> pseudo = {})
      : cfg(c0), h(h0), z(std::move(z0)), data(d.begin(), d.end()) {
    const std::size_t n_obs = data.size();
    for (const Pseudo& q : pseudo) {
      Reading r;
      r.pair = q.pair;
      r.rssi_dbm = q.y;
      data.push_back(r);
    }
    if (shared_lengthscale(cfg.kernel)) h.lengthscale[1] = h.lengthscale[0];
    p = mean_feature_count(cfg.mean);
    const int m = static_cast<int>(z.size()), n = static_cast<int>(data.size());
    kuu.resize(m, m);
    kuf.resize(m, n);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) kuu(i, j) = k(z[i], z[j]);
      kuu(i, i) += cfg.jitter * h.signal_var;
      for (int f = 0; f < n; ++f) kuf(i, f) = k(z[i], data[f].pair);
    }
    kuu_llt.compute(kuu);
    hmat.resize(n, p);
    for (int f = 0; f < n; ++f) hmat.row(f) = features(data[f].pair).transpose();
    const BetaPrior prior = beta_prior(cfg.mean);
    bp = Eigen::MatrixXd::Zero(p, p);
    b0.resize(p);
    for (int u = 0; u < p; ++u) { bp(u, u) = prior.sd[u] * prior.sd[u]; b0(u) = prior.mean[u]; }
    const Eigen::MatrixXd qff = kuf.transpose() * kuu_llt.solve(kuf);
    c = qff + hmat * bp * hmat.transpose();
    for (int f = 0; f < n; ++f)
      c(f, f) += static_cast<std::size_t>(f) < n_obs ? h.noise_var : pseudo[static_cast<std::size_t>(f) - n_obs].noise_var;
    n_obs_ = static_cast<int>(n_obs);
    c_llt.compute(c);
    r0.resize(n);
    for (int f = 0; f < n; ++f) r0(f) = data[f].rssi_dbm;
    r0 -= hmat * b0;
    c_inv_r0 = c_llt.solve(r0);
  }

  // The fit's objective: the bound plus the log priors of s2, sn2 and the lengthscale(s) (of
  // the readings alone: constructed without pseudo-readings).
  double objective() const {
    const int n = static_cast<int>(data.size());
    const double logdet = 2.0 * c_llt.matrixLLT().diagonal().array().log().sum();
    double trace = 0.0;
    const Eigen::MatrixXd qff = kuf.transpose() * kuu_llt.solve(kuf);
    for (int f = 0; f < n; ++f) trace += k(data[f].pair, data[f].pair) - qff(f, f);
    return -0.5 * r0.dot(c_inv_r0) - 0.5 * logdet - 0.5 * n * std::log(2.0 * std::numbers::pi) -
           trace / (2.0 * h.noise_var) + log_prior_variances(h.signal_var, h.noise_var) +
           log_prior_lengthscales(cfg.kernel, h.lengthscale);
  }

  // Mean and latent variance of f(x): Gaussian conditioning of (f(x), y).
  void predict(const LocationPair& x, double& mean, double& var) const {
    const int m = static_cast<int>(z.size());
    Eigen::VectorXd ku(m);
    for (int i = 0; i < m; ++i) ku(i) = k(z[i], x);
    const Eigen::VectorXd hx = features(x);
    const Eigen::VectorXd q = kuf.transpose() * kuu_llt.solve(ku) + hmat * bp * hx;
    mean = hx.dot(b0) + q.dot(c_inv_r0);
    var = k(x, x) + hx.dot(bp * hx) - q.dot(c_llt.solve(q));
  }

  // beta's posterior mean: E[beta | y] by conditioning (beta, y), cov(beta, y) = Bp H'.
  Eigen::VectorXd beta_mean() const { return b0 + bp * hmat.transpose() * c_inv_r0; }
};

}  // namespace commap::estimation::test
