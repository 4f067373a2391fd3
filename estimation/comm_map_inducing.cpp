// CommMap's inducing-pair optimisation: the analytic gradient of the VFE bound with respect to
// the inducing pairs (through dF/dK_uu and dF/dK_uf, one pass over the readings) and the Adam
// steps on them that fit() takes after k-means and the lengthscale search.
#include <algorithm>
#include <cmath>

#include "estimation/comm_map.hpp"
#include "estimation/simd_kernels.hpp"

namespace commap::estimation {

// The bound in unit-variance form (see README.md), with s2, sn2 and beta held fixed:
//   F = 1/2 log|K0| - 1/2 log|S| + gamma/(2 sn2) c0' S^-1 c0 + gamma/2 tr(K0^-1 P0)
//       - gamma/2 sum k0(x_i, x_i) + const (that sum is n, except for the reciprocal kernel),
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
  if (!factor_b(gamma)) {
    grad.setConstant(m_, 4, NAN);
    dlog_len[0] = dlog_len[1] = NAN;
    return;
  }
  // a = L^-T B^-1 L^-1 c0.
  VecM a = ks_.kuf_y - ks_.kuf_h * beta;
  llt_uu_.matrixL().solveInPlace(a);
  llt_b_.solveInPlace(a);
  llt_uu_.matrixU().solveInPlace(a);
  // dp = gamma/2 (T1'T1 - T2'T2) - gamma^2/(2 sn2) a a', T1 = L^-1 (work_a_), T2 = L_B^-1 T1.
  auto& t1 = work_a_;
  auto& t2 = work_d_;
  k0_inverse_minus_s_inverse(t1, t2, dp);
  // dk = 1/2 (K0^-1 - S^-1) - gamma/2 T1' P T1 - gamma/(2 sn2) a a'.
  t2.noalias() = p_ * t1;
  dk.noalias() = 0.5 * dp;
  dk.noalias() -= (0.5 * gamma) * (t1.transpose() * t2);
  dk.noalias() -= (gamma / (2.0 * sn2)) * a * a.transpose();
  dp *= 0.5 * gamma;
  dp.noalias() -= (gamma * gamma / (2.0 * sn2)) * a * a.transpose();
  grad.setZero(m_, 4);
  dlog_len[0] = dlog_len[1] = 0.0;
  const bool rec = reciprocal();
  // Every term below has one form: weights E (M x k) on k inputs w (4 x k, scaled), with
  //   dF/dz_j   += wg sum_i E_ji (w_i - z_j)
  //   dF/dlog l += wl sum_ji E_ji |w_i - z_j|^2 (per coordinate group)
  //              = wl (cols . w_c^2 - 2 (E w')_c . z_c + rows . z_c^2) per coordinate c.
  auto accumulate = [&](const auto& e, const auto& w, double wg, double wl) {
    grad4_.noalias() = e * w.transpose();
    const VecM rows = e.rowwise().sum();
    const auto cols = e.colwise().sum().eval();
    grad.noalias() += wg * grad4_;
    grad.noalias() -= wg * (rows.asDiagonal() * zs_);
    for (int c = 0; c < 4; ++c) {
      const double v = cols.dot(w.row(c).cwiseAbs2()) - 2.0 * grad4_.col(c).dot(zs_.col(c)) +
                       rows.dot(zs_.col(c).cwiseAbs2());
      dlog_len[c < 2 ? 0 : 1] += wl * v;
    }
  };
  // K0 term. K0 = K1 (K1_jl = k(z_j, z_l)), or for the reciprocal kernel (K1 + K2) / 2 with
  // K2_jl = k(z_j, swap z_l), also symmetric. F depends on K0_jl for both (j, l) and (l, j)
  // (and the diagonal of K2 on z_j through both sides), so with E1 = dk o K1 and E2 = dk o K2
  // the terms are E1 on the pairs with (wg, wl) = (2, 1) for the plain kernel, and E1 on the
  // pairs and E2 on the reversed pairs with (1, 1/2) each for the reciprocal one.
  const double* zc[4] = {zs_.col(0).data(), zs_.col(1).data(), zs_.col(2).data(), zs_.col(3).data()};
  auto& e1 = work_a_;  // T1 is no longer needed
  e1.resize(m_, m_);
  simd::kernels().kernel_colmajor(zs_.data(), m_, m_, zc, m_, e1.data(), m_);
  e1.array() *= dk.array();
  accumulate(e1, zs_.transpose(), rec ? 1.0 : 2.0, rec ? 0.5 : 1.0);
  if (rec) {
    const double* zr[4] = {zc[2], zc[3], zc[0], zc[1]};
    auto& e2 = work_d_;  // T2 is no longer needed
    e2.resize(m_, m_);
    simd::kernels().kernel_colmajor(zs_.data(), m_, m_, zr, m_, e2.data(), m_);
    e2.array() *= dk.array();
    // The reversed pairs as a plain copy: an Eigen indexed view would lose the fixed maximum
    // size in the product and allocate.
    zsw_.resize(m_, 4);
    zsw_.col(0) = zs_.col(2); zsw_.col(1) = zs_.col(3); zsw_.col(2) = zs_.col(0); zsw_.col(3) = zs_.col(1);
    accumulate(e2, zsw_.transpose(), 1.0, 0.5);
  }
  // Data term, block by block: G = dF/dK_uf (M x nb) and E = G o K on the inputs, with (1, 1);
  // for the reciprocal kernel E1 = G o K1 / 2 on the inputs and E2 = G o K2 / 2 on the reversed
  // inputs.
  using XMap = Eigen::Map<const Eigen::Matrix<double, 4, Eigen::Dynamic, Eigen::RowMajor, 4, kBlock>, 0,
                          Eigen::OuterStride<kBlock>>;
  const double is = 1.0 / h.lengthscale[0], id = 1.0 / h.lengthscale[1];
  const auto data = store_.readings();
  const double* xs[4] = {xb_[0], xb_[1], xb_[2], xb_[3]};
  const double* xr[4] = {xb_[2], xb_[3], xb_[0], xb_[1]};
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
    if (rec) {
      kb2_.resize(m_, nb);
      simd::kernels().kernel_colmajor(zs_.data(), m_, m_, xr, nb, kb2_.data(), m_);
      gk2_ = 0.5 * (kb_ + kb2_);  // the reciprocal kernel's K_uf
    }
    gk_.noalias() = 2.0 * (dp.selfadjointView<Eigen::Lower>() * (rec ? gk2_ : kb_));
    gk_.noalias() += (gamma / sn2) * a * yb_.transpose();
    const XMap xm(xb_[0], 4, nb);
    if (!rec) {
      gk_.array() *= kb_.array();
      accumulate(gk_, xm, 1.0, 1.0);
      continue;
    }
    // The bound's -gamma/2 sum k0(x_i, x_i) term: with the reciprocal kernel it depends on the
    // lengthscale, d/dlog l of (1 + e_i) / 2 being e_i |x_i - swap x_i|^2 / 2,
    // e_i = exp(-|x_i - swap x_i|^2 / 2) (half of it to each coordinate group).
    double diag_term = 0.0;
    for (int b = 0; b < nb; ++b) {
      const double d0 = xb_[0][b] - xb_[2][b], d1 = xb_[1][b] - xb_[3][b];
      const double dist2 = 2.0 * (d0 * d0 + d1 * d1);
      diag_term += 0.5 * std::exp(-0.5 * dist2) * dist2;
    }
    dlog_len[0] -= 0.25 * gamma * diag_term;
    dlog_len[1] -= 0.25 * gamma * diag_term;
    gk2_.array() = 0.5 * gk_.array() * kb2_.array();
    gk_.array() *= 0.5 * kb_.array();
    accumulate(gk_, xm, 1.0, 1.0);
    for (int b = 0; b < nb; ++b) {
      xbs_[0][b] = xb_[2][b]; xbs_[1][b] = xb_[3][b]; xbs_[2][b] = xb_[0][b]; xbs_[3][b] = xb_[1][b];
    }
    accumulate(gk2_, XMap(xbs_[0], 4, nb), 1.0, 1.0);
  }
}

// Adam ascent on the scaled inducing pairs and the log-lengthscale(s), from the fit's best state
// (factorisation current, `best_h` its inner optimum, `best_f` its bound). Each step is a
// gradient pass and a bound evaluation (two data passes, both charged to the budget); the best
// state seen is kept, its sums left in best_ks_ and its pairs in z_.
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
      best_ks_ = ks_;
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
