// CommMap's inducing-pair optimisation: the analytic gradient of the VFE bound with respect to
// the inducing pairs (through dF/dK_uu and dF/dK_uf, one pass over the readings) and the Adam
// steps on them that fit() takes after k-means and the lengthscale search.
#include <algorithm>
#include <cmath>

#include "estimation/comm_map.hpp"
#include "estimation/simd_kernels.hpp"

namespace commap::estimation {

// The bound in unit-variance form (see README.md), with s2, sn2 and beta held fixed:
//   F = 1/2 log|K0| - 1/2 log|S| + gamma/(2 sn2) c0' S^-1 c0 + gamma/2 tr(K0^-1 P0) + const,
//   S = K0 + gamma P0, P0 = sum k_i k_i', c0 = sum k_i r_i, r_i = y_i - h_i' beta.
// With a = S^-1 c0:
//   dF/dK0 = 1/2 K0^-1 - 1/2 S^-1 - gamma/2 K0^-1 P0 K0^-1 - gamma/(2 sn2) a a'
//   dF/dP0 = gamma/2 (K0^-1 - S^-1) - gamma^2/(2 sn2) a a'
//   dF/dk_i = 2 dF/dP0 k_i + gamma/sn2 a r_i
// where, with K0 = L L' and B = I + gamma L^-1 P0 L^-T = L_B L_B', S^-1 = T2' T2 with
// T2 = L_B^-1 L^-1, and K0^-1 P0 K0^-1 = L^-T P L^-1. dk(z, x)/dz = k (x - z) in scaled
// coordinates. Because s2, sn2 and beta are at their optimum for these sums, this partial
// gradient is also the gradient of the optimised bound. Needs factorize() at the current pairs;
// writes dF/dzs (M x 4) into `grad` and dF/dlog l (source, destination; pairs fixed in metres,
// so dk/dlog l = k |xs - zs|^2 per group) into `dlog_len`. O(M^3) plus one pass over the data.
void CommMap::inducing_gradient(const Hyperparameters& h, MatM4& grad, double dlog_len[2]) {
  const int p = features();
  const double sn2 = h.noise_var, gamma = h.signal_var / h.noise_var;
  VecP beta(p);
  for (int u = 0; u < p; ++u) beta(u) = h.beta[u];
  auto& dk = work_b_;
  auto& dp = work_c_;
  // L_B at this gamma.
  dk = gamma * p_;
  dk.diagonal().array() += 1.0;
  llt_b_.compute(dk);
  if (llt_b_.info() != Eigen::Success) {
    ++numeric_failures_;
    grad.setConstant(m_, 4, NAN);
    dlog_len[0] = dlog_len[1] = NAN;
    return;
  }
  // a = L^-T B^-1 L^-1 c0.
  VecM a = kuf_y_ - kuf_h_ * beta;
  llt_uu_.matrixL().solveInPlace(a);
  llt_b_.solveInPlace(a);
  llt_uu_.matrixU().solveInPlace(a);
  // T1 = L^-1 (work_a_), T2 = L_B^-1 T1 (work_d_).
  auto& t1 = work_a_;
  auto& t2 = work_d_;
  t1.setIdentity(m_, m_);
  llt_uu_.matrixL().solveInPlace(t1);
  t2 = t1;
  llt_b_.matrixL().solveInPlace(t2);
  // dp = gamma/2 (T1'T1 - T2'T2) - gamma^2/(2 sn2) a a'.
  dp.noalias() = t1.transpose() * t1;
  dp.noalias() -= t2.transpose() * t2;
  // dk = 1/2 (K0^-1 - S^-1) - gamma/2 T1' P T1 - gamma/(2 sn2) a a'.
  t2.noalias() = p_ * t1;
  dk.noalias() = 0.5 * dp;
  dk.noalias() -= (0.5 * gamma) * (t1.transpose() * t2);
  dk.noalias() -= (gamma / (2.0 * sn2)) * a * a.transpose();
  dp *= 0.5 * gamma;
  dp.noalias() -= (gamma * gamma / (2.0 * sn2)) * a * a.transpose();
  grad.setZero(m_, 4);
  // K0 term: F depends on K0_jl for both (j, l) and (l, j).
  const double* zc[4] = {zs_.col(0).data(), zs_.col(1).data(), zs_.col(2).data(), zs_.col(3).data()};
  auto& k0 = work_a_;  // T1 is no longer needed
  k0.resize(m_, m_);
  simd::kernels().kernel_colmajor(zs_.data(), m_, m_, zc, m_, k0.data(), m_);
  k0.array() *= dk.array();
  const VecM k0_rows = k0.rowwise().sum();
  grad4_.noalias() = k0 * zs_;
  grad.noalias() += 2.0 * grad4_;
  grad.noalias() -= 2.0 * (k0_rows.asDiagonal() * zs_);
  // sum_jl E0_jl |zs_j - zs_l|^2 per group = 2 sum_j rows_j |zs_j|^2 - 2 sum (E0 zs) o zs.
  dlog_len[0] = dlog_len[1] = 0.0;
  for (int c = 0; c < 4; ++c) {
    const double v = 2.0 * k0_rows.dot(zs_.col(c).cwiseAbs2()) - 2.0 * grad4_.col(c).dot(zs_.col(c));
    dlog_len[c < 2 ? 0 : 1] += v;
  }
  // Data term, block by block.
  const double is = 1.0 / h.lengthscale[0], id = 1.0 / h.lengthscale[1];
  const auto data = store_.readings();
  const double* xs[4] = {xb_[0], xb_[1], xb_[2], xb_[3]};
  for (std::size_t start = 0; start < data.size(); start += kBlock) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBlock, data.size() - start));
    yb_.resize(nb);
    for (int b = 0; b < nb; ++b) {
      const Reading& r = data[start + static_cast<std::size_t>(b)];
      xb_[0][b] = r.pair.src.x * is; xb_[1][b] = r.pair.src.y * is;
      xb_[2][b] = r.pair.dst.x * id; xb_[3][b] = r.pair.dst.y * id;
      double hf[kMaxMeanFeatures];
      mean_features(r.pair, hf);
      double res = r.rssi_dbm;
      for (int u = 0; u < p; ++u) res -= hf[u] * beta(u);
      yb_(b) = res;
    }
    kb_.resize(m_, nb);
    simd::kernels().kernel_colmajor(zs_.data(), m_, m_, xs, nb, kb_.data(), m_);
    gk_.noalias() = 2.0 * (dp.selfadjointView<Eigen::Lower>() * kb_);
    gk_.noalias() += (gamma / sn2) * a * yb_.transpose();
    gk_.array() *= kb_.array();
    const Eigen::Map<const Eigen::Matrix<double, 4, Eigen::Dynamic, Eigen::RowMajor, 4, kBlock>, 0,
                     Eigen::OuterStride<kBlock>>
        xm(xb_[0], 4, nb);
    grad4_.noalias() = gk_ * xm.transpose();
    const VecM rows = gk_.rowwise().sum();
    grad.noalias() += grad4_;
    grad.noalias() -= rows.asDiagonal() * zs_;
    // sum_ji E_ji |xs_i - zs_j|^2 per group.
    const RowVecB cols = gk_.colwise().sum();
    for (int c = 0; c < 4; ++c) {
      const double v = cols.dot(xm.row(c).cwiseAbs2()) - 2.0 * grad4_.col(c).dot(zs_.col(c)) +
                       rows.dot(zs_.col(c).cwiseAbs2());
      dlog_len[c < 2 ? 0 : 1] += v;
    }
  }
}

// Adam ascent on the scaled inducing pairs and the log-lengthscale(s), from the fit's best state
// (factorisation current, `best_h` its inner optimum, `best_f` its bound). Each step is a
// gradient pass and a bound evaluation (two data passes, both charged to the budget); the best
// state seen is kept, its sums left in best_psi2_ etc. and its pairs in z_.
void CommMap::optimise_inducing(const Budget& budget, std::uint32_t& evals, Hyperparameters& best_h,
                                double& best_f) {
  const int steps = config_.inducing_steps;
  if (steps <= 0 || m_ < 2) return;
  // Rates per step: 0.05 lengthscales for the pairs, 0.15 in log-lengthscale (measured on the
  // office comparison data: the lengthscale otherwise lags the pairs).
  constexpr double kRate = 0.05, kLRate = 0.15, kB1 = 0.9, kB2 = 0.999, kEps = 1e-8;
  const bool ard = config_.kernel == KernelKind::kArd;
  const double lmin = std::log(config_.lengthscale_min), lmax = std::log(config_.lengthscale_max);
  adam_m_.setZero(m_, 4);
  adam_v_.setZero(m_, 4);
  double lm[2] = {0.0, 0.0}, lv[2] = {0.0, 0.0};
  best_zs_ = zs_;
  Hyperparameters h = best_h;
  double b1t = 1.0, b2t = 1.0;
  for (int step = 0; step < steps; ++step) {
    if (!budget.may_start(evals)) break;
    double gl[2];
    inducing_gradient(h, grad_, gl);
    ++evals;
    ++total_evaluations_;
    if (!grad_.allFinite() || !std::isfinite(gl[0]) || !std::isfinite(gl[1])) break;
    if (!ard) gl[0] = gl[1] = gl[0] + gl[1];
    b1t *= kB1;
    b2t *= kB2;
    adam_m_ = kB1 * adam_m_ + (1.0 - kB1) * grad_;
    adam_v_ = kB2 * adam_v_ + (1.0 - kB2) * grad_.cwiseAbs2();
    zs_.array() += kRate * (adam_m_.array() / (1.0 - b1t)) / ((adam_v_.array() / (1.0 - b2t)).sqrt() + kEps);
    // The lengthscale step keeps the pairs where they are in metres: rescale their coordinates.
    for (int g = 0; g < 2; ++g) {
      lm[g] = kB1 * lm[g] + (1.0 - kB1) * gl[g];
      lv[g] = kB2 * lv[g] + (1.0 - kB2) * gl[g] * gl[g];
      const double old_len = hyper_.lengthscale[g];
      const double nl = std::clamp(std::log(old_len) + kLRate * (lm[g] / (1.0 - b1t)) / (std::sqrt(lv[g] / (1.0 - b2t)) + kEps),
                                   lmin, lmax);
      hyper_.lengthscale[g] = std::exp(nl);
      zs_.col(2 * g) *= old_len / hyper_.lengthscale[g];
      zs_.col(2 * g + 1) *= old_len / hyper_.lengthscale[g];
    }
    if (!budget.may_start(evals)) break;  // the moved pairs are dropped: best_zs_ is restored
    rebuild_sums();
    ++evals;
    ++total_evaluations_;
    if (!factorize()) break;
    h = hyper_;
    const double f = inner_optimum(h);
    if (f > best_f) {
      best_f = f;
      best_h = h;
      best_zs_ = zs_;
      best_psi2_ = psi2_; best_kuf_y_ = kuf_y_; best_kuf_h_ = kuf_h_;
    }
  }
  // Back to the best pairs, in metres.
  zs_ = best_zs_;
  const double l0 = best_h.lengthscale[0], l1 = best_h.lengthscale[1];
  for (int j = 0; j < m_; ++j) {
    z_(0, j) = zs_(j, 0) * l0; z_(1, j) = zs_(j, 1) * l0;
    z_(2, j) = zs_(j, 2) * l1; z_(3, j) = zs_(j, 3) * l1;
  }
}

}  // namespace commap::estimation
