// The VFE sums, factorisation, collapsed bound and posterior (notation in vfe.hpp).
#include "estimation/vfe.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "estimation/line_search.hpp"
#include "estimation/mean_function.hpp"

namespace commap::estimation {
namespace {

// The search over log gamma, gamma = s2 / sn2: a grid from a signal 1 % of the noise's standard
// deviation (1e-4) to a noise 0.1 % of the signal's (1e6), wider than any radio map's, with steps
// of a factor e^0.5 = 1.65 (47 points: the bound is cheap, O(M), and the grid keeps a
// multimodal bound from trapping the refinement), then golden section to 1e-6 in log gamma,
// where the bound is flat to rounding.
const double kLogGammaMin = std::log(1e-4);
const double kLogGammaMax = std::log(1e6);
constexpr double kLogGammaStep = 0.5;
constexpr double kLogGammaTolerance = 1e-6;
// A ridge of 1e-9 relative to each feature's own scale on H'H - X_GG: keeps beta defined when a
// mean feature does not vary in the data (no walls seen yet), without moving it otherwise.
constexpr double kMeanRidge = 1e-9;
// B's pivots in Q's basis are 1 + gamma lambda_i >= 1 in exact arithmetic (Phi is positive
// semi-definite). One below 1/2 is not rounding of a healthy Phi: it has lost its
// semi-definiteness to a nearly singular K_uu (lengthscales far beyond the data's extent).
constexpr double kMinPivot = 0.5;
// The residual sum of squares is >= 0; one below -1e-9 y'y is cancellation (the mean
// parameters then run off to about 1e9, as the kernel absorbs the constant), and taking it
// would make the bound look huge.
constexpr double kRssCancellation = 1e-9;

}  // namespace

void Vfe::load_block(std::span<const Reading> data, std::size_t start, int nb, const ModelConfig& cfg,
                     const PairKernel& kernel) {
  const int p = mean_feature_count(cfg.mean);
  y_.resize(nb);
  h_.resize(p, nb);
  for (int b = 0; b < nb; ++b) {
    const Reading& r = data[start + static_cast<std::size_t>(b)];
    double x[kInputDim];
    kernel.scale(r.pair, x);
    for (int c = 0; c < kInputDim; ++c) x_[c][b] = x[c];
    y_(b) = r.rssi_dbm;
    double h[kMaxMeanFeatures];
    mean_features(cfg, r.pair, h);
    for (int a = 0; a < p; ++a) h_(a, b) = h[a];
  }
}

void Vfe::rebuild(std::span<const Reading> data, const ModelConfig& cfg, const PairKernel& kernel, const MatM4& zs,
                  KernelSums& ks, TargetSums& ts) {
  const int m = static_cast<int>(zs.rows()), p = mean_feature_count(cfg.mean);
  ks.psi2.setZero(m, m);
  ks.kuf_y.setZero(m);
  ks.kuf_h.setZero(m, p);
  ks.kdiag = 0.0;
  ts.hth.setZero(p, p);
  ts.hty.setZero(p);
  ts.yty = 0.0;
  ts.n = 0;
  const Coords xs = block_coords();
  for (std::size_t start = 0; start < data.size(); start += kBlock) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBlock, data.size() - start));
    load_block(data, start, nb, cfg, kernel);
    for (int b = 0; b < nb; ++b) {
      const double x[kInputDim] = {x_[0][b], x_[1][b], x_[2][b], x_[3][b]};
      ks.kdiag += kernel.diag(x);
    }
    kernel.cross(zs, xs, nb, kb_);
    ks.psi2.selfadjointView<Eigen::Lower>().rankUpdate(kb_.k);
    ks.kuf_y.noalias() += kb_.k * y_;
    ks.kuf_h.noalias() += kb_.k * h_.transpose();
    ts.hth.noalias() += h_ * h_.transpose();
    ts.hty.noalias() += h_ * y_;
    ts.yty += y_.squaredNorm();
    ts.n += static_cast<std::size_t>(nb);
  }
}

void Vfe::add(const Reading& r, const ModelConfig& cfg, const PairKernel& kernel, const MatM4& zs, KernelSums& ks,
              TargetSums& ts) {
  double x[kInputDim];
  kernel.scale(r.pair, x);
  const Coords xs = {&x[0], &x[1], &x[2], &x[3]};
  kernel.cross(zs, xs, 1, kb_);
  const int p = mean_feature_count(cfg.mean);
  double h[kMaxMeanFeatures];
  mean_features(cfg, r.pair, h);
  auto k = kb_.k.col(0);
  ks.psi2.selfadjointView<Eigen::Lower>().rankUpdate(k);
  ks.kuf_y.noalias() += r.rssi_dbm * k;
  for (int a = 0; a < p; ++a) {
    ks.kuf_h.col(a).noalias() += h[a] * k;
    ts.hty(a) += h[a] * r.rssi_dbm;
    for (int b = 0; b < p; ++b) ts.hth(a, b) += h[a] * h[b];
  }
  ts.yty += r.rssi_dbm * r.rssi_dbm;
  ks.kdiag += kernel.diag(x);
  ++ts.n;
}

// Phi's Householder tridiagonalisation makes the bound an O(M) function of gamma (see
// collapsed_bound), at about a sixth of an eigen-decomposition's cost.
bool Vfe::factorize(const PairKernel& kernel, const MatM4& zs, double jitter, const KernelSums& ks, int features) {
  m_ = static_cast<int>(zs.rows());
  p_ = features;
  kernel.gram(zs, kuu_, kuu_swapped_);
  kuu_.diagonal().array() += jitter;
  l_.compute(kuu_);
  if (l_.info() != Eigen::Success) return false;
  phi_ = ks.psi2.selfadjointView<Eigen::Lower>();
  l_.matrixL().solveInPlace(phi_);
  phi_.transposeInPlace();
  l_.matrixL().solveInPlace(phi_);
  trace_phi_ = phi_.trace();
  if (!phi_.allFinite()) return false;
  tri_.compute(phi_);
  const auto& packed = tri_.packedMatrix();
  t_diag_ = packed.diagonal();
  t_sub_.resize(m_);
  t_sub_.setZero();
  for (int i = 0; i + 1 < m_; ++i) t_sub_(i) = packed(i + 1, i);
  qy_ = ks.kuf_y;
  l_.matrixL().solveInPlace(qy_);
  qh_ = ks.kuf_h;
  l_.matrixL().solveInPlace(qh_);
  // Q' v = H_{M-2} ... H_0 v, H_i = I - h_i u_i u_i', u_i = (0 .. 0, 1, packed(i+2.., i)) with
  // the 1 at row i + 1 (Eigen's layout of the Householder vectors).
  const auto& hc = tri_.householderCoefficients();
  for (int i = 0; i + 1 < m_; ++i) {
    const int len = m_ - i - 2;
    const auto ess = packed.col(i).segment(i + 2, len);
    const double hi = hc(i);
    auto reflect = [&](auto&& v) {
      const double s = hi * (v(i + 1) + ess.dot(v.segment(i + 2, len)));
      v(i + 1) -= s;
      v.segment(i + 2, len) -= s * ess;
    };
    reflect(qy_);
    for (int u = 0; u < p_; ++u) reflect(qh_.col(u));
  }
  return true;
}

// With B_T = I + gamma T = L_T D_T L_T' (tridiagonal, O(M)) and C = [Q'L^-1 K_uf y, Q'L^-1 K_uf H]
// (derivation in README.md):
//   X    = gamma C' B_T^-1 C;  X_yy, X_Hy, X_HH its blocks
//   beta = (H'H - X_HH)^-1 (H'y - X_Hy)
//   rss  = r'r - (X_yy - 2 beta' X_Hy + beta' X_HH beta),  sn2 = rss / n
//   F    = -n/2 log 2pi - 1/2 log|B| - n/2 log sn2 - rss / (2 sn2) - gamma (sum k0_ii - tr Phi) / 2
double Vfe::collapsed_bound(double log_gamma, const TargetSums& ts, double kdiag, double noise_min, double& sn2,
                            VecP& beta) const {
  const int p = p_;
  const double gamma = std::exp(log_gamma);
  // One forward pass: B_T's LDL' pivots, L_T^-1 C and X.
  double logdet = 0.0;
  double x[1 + kMaxMeanFeatures][1 + kMaxMeanFeatures] = {};
  double prev_pivot = 1.0;
  double w[1 + kMaxMeanFeatures] = {};  // row i - 1 of L_T^-1 C
  // X = gamma (L_T^-1 C)' D_T^-1 (L_T^-1 C), accumulated row by row.
  for (int i = 0; i < m_; ++i) {
    double pivot = 1.0 + gamma * t_diag_(i);
    double l = 0.0;
    if (i > 0) {
      l = gamma * t_sub_(i - 1) / prev_pivot;
      pivot -= l * gamma * t_sub_(i - 1);
    }
    if (!(pivot >= kMinPivot)) return -INFINITY;
    logdet += std::log(pivot);
    double c[1 + kMaxMeanFeatures];
    c[0] = qy_(i);
    for (int u = 0; u < p; ++u) c[1 + u] = qh_(i, u);
    for (int u = 0; u <= p; ++u) { c[u] -= l * w[u]; w[u] = c[u]; }
    const double inv = gamma / pivot;
    for (int u = 0; u <= p; ++u)
      for (int v = 0; v <= p; ++v) x[u][v] += inv * c[u] * c[v];
    prev_pivot = pivot;
  }
  MatPP a = ts.hth;
  VecP rv = ts.hty;
  for (int u = 0; u < p; ++u) {
    rv(u) -= x[1 + u][0];
    for (int v = 0; v < p; ++v) a(u, v) -= x[1 + u][1 + v];
  }
  for (int u = 0; u < p; ++u) a(u, u) += kMeanRidge * (1.0 + std::abs(ts.hth(u, u)));
  beta = a.ldlt().solve(rv);
  double rss = ts.yty - 2.0 * beta.dot(ts.hty) + beta.dot(ts.hth * beta);
  double xq = x[0][0];
  for (int u = 0; u < p; ++u) {
    xq -= 2.0 * beta(u) * x[1 + u][0];
    for (int v = 0; v < p; ++v) xq += beta(u) * x[1 + u][1 + v] * beta(v);
  }
  rss -= xq;
  if (!(rss >= -kRssCancellation * std::max(ts.yty, 1.0))) return -INFINITY;
  rss = std::max(rss, 0.0);
  const double n = static_cast<double>(ts.n);
  sn2 = std::max(rss / n, noise_min);
  return -0.5 * n * std::log(2.0 * std::numbers::pi) - 0.5 * logdet - 0.5 * n * std::log(sn2) -
         rss / (2.0 * sn2) - 0.5 * gamma * (kdiag - trace_phi_);
}

double Vfe::optimum(const TargetSums& ts, double kdiag, double noise_min, Hyperparameters& h) const {
  double sn2 = 1.0;
  VecP beta;
  Bracket br{kLogGammaMin - kLogGammaStep, kLogGammaMin, kLogGammaMin + kLogGammaStep, -INFINITY};
  for (double lg = kLogGammaMin; lg <= kLogGammaMax + 1e-12; lg += kLogGammaStep) {
    const double f = collapsed_bound(lg, ts, kdiag, noise_min, sn2, beta);
    if (f > br.fb) br = {lg - kLogGammaStep, lg, lg + kLogGammaStep, f};
  }
  (void)golden_section_max(
      [&](double t, double& ft) {
        ft = collapsed_bound(t, ts, kdiag, noise_min, sn2, beta);
        return true;
      },
      br, kLogGammaTolerance);
  const double f = collapsed_bound(br.b, ts, kdiag, noise_min, sn2, beta);
  h.noise_var = sn2;
  h.signal_var = std::exp(br.b) * sn2;
  for (int u = 0; u < p_; ++u) h.beta[u] = beta(u);
  return f;
}

bool Vfe::factor_b(double gamma) {
  b_ = gamma * phi_;
  b_.diagonal().array() += 1.0;
  l_b_.compute(b_);
  return l_b_.info() == Eigen::Success;
}

void Vfe::kuu_inv_minus_sigma_inv(MatMM& out) {
  l_inv_.setIdentity(m_, m_);
  l_.matrixL().solveInPlace(l_inv_);
  lb_inv_ = l_inv_;
  l_b_.matrixL().solveInPlace(lb_inv_);
  out.noalias() = l_inv_.transpose() * l_inv_;
  out.noalias() -= lb_inv_.transpose() * lb_inv_;
}

bool Vfe::posterior(const Hyperparameters& h, const KernelSums& ks, const TargetSums& ts, double& bound, VecM& alpha,
                    MatUpper& r, int pivot[]) {
  const double s2 = h.signal_var, sn2 = h.noise_var, gamma = s2 / sn2;
  if (!factor_b(gamma)) return false;
  VecP beta(p_);
  for (int u = 0; u < p_; ++u) beta(u) = h.beta[u];
  VecM c = ks.kuf_y - ks.kuf_h * beta;
  l_.matrixL().solveInPlace(c);
  c *= std::sqrt(gamma / sn2);
  l_b_.matrixL().solveInPlace(c);
  // F in the reference form (also a check on collapsed_bound).
  const double n = static_cast<double>(ts.n);
  const double rr = ts.yty - 2.0 * beta.dot(ts.hty) + beta.dot(ts.hth * beta);
  double logdet_lb = 0.0;
  for (int i = 0; i < m_; ++i) logdet_lb += std::log(l_b_.matrixLLT()(i, i));
  bound = -0.5 * n * std::log(2.0 * std::numbers::pi) - logdet_lb - 0.5 * n * std::log(sn2) - rr / (2.0 * sn2) +
          0.5 * c.squaredNorm() - ks.kdiag * s2 / (2.0 * sn2) + 0.5 * gamma * phi_.trace();
  // alpha = sqrt(s2) L^-T L_B^-T c.
  alpha = c;
  l_b_.matrixU().solveInPlace(alpha);
  l_.matrixU().solveInPlace(alpha);
  alpha *= std::sqrt(s2);
  kuu_inv_minus_sigma_inv(w_);
  w_ *= s2;
  ldlt_w_.compute(w_);
  if (ldlt_w_.info() != Eigen::Success) return false;
  // W = P' L_W D L_W' P: R = sqrt(D) L_W' (upper), applied to P k0, i.e. k0 in pivot order.
  for (int i = 0; i < m_; ++i) pivot[i] = i;
  const auto& tr = ldlt_w_.transpositionsP();
  for (int i = 0; i < m_; ++i) std::swap(pivot[i], pivot[tr.coeff(i)]);
  r.resize(m_, m_);
  r.setZero();
  const auto& ld = ldlt_w_.matrixLDLT();
  const auto dvec = ldlt_w_.vectorD();
  for (int i = 0; i < m_; ++i) {
    const double sd = std::sqrt(std::max(dvec(i), 0.0));
    r(i, i) = sd;
    for (int j = i + 1; j < m_; ++j) r(i, j) = sd * ld(j, i);
  }
  return true;
}

}  // namespace commap::estimation
