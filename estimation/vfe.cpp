// The VFE sums, factorisation, collapsed bound and posterior (notation in vfe.hpp).
#include "estimation/vfe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "estimation/line_search.hpp"
#include "estimation/mean_function.hpp"
#include "estimation/simd_kernels.hpp"

namespace commap::estimation {
namespace {

// Psi2 += K K' over a block (lower triangle; the upper is never read): the fit's largest
// product, M^2 kBlock / 2 multiply-adds a block, on the CPU's vector unit (simd_kernels.hpp).
void add_gram_lower(MatMM& psi2, const MatMB& k) {
  const auto ld = static_cast<int>(k.outerStride());
  const int m = static_cast<int>(k.rows());
  simd::kernels().gemm(psi2.data(), static_cast<int>(psi2.outerStride()), k.data(), ld, k.data(), ld, 1, m, m,
                       static_cast<int>(k.cols()), 1.0, true, true);
}

// The search over log gamma, gamma = s2 / sn2: a grid from a signal 1 % of the noise's standard
// deviation (1e-4) to a noise 0.1 % of the signal's (1e6), wider than any radio map's, with steps
// of a factor e^0.5 = 1.65 (47 points: the bound is cheap, O(M), and the grid keeps a
// multimodal bound from trapping the refinement), then golden section to 1e-6 in log gamma,
// where the bound is flat to rounding.
const double kLogGammaMin = std::log(1e-4);
const double kLogGammaMax = std::log(1e6);
constexpr double kLogGammaStep = 0.5;
constexpr double kLogGammaTolerance = 1e-6;
// B's pivots in Q's basis are 1 + gamma lambda_i >= 1 in exact arithmetic (Phi is positive
// semi-definite). One below 1/2 is not rounding of a healthy Phi: it has lost its
// semi-definiteness to a nearly singular K_uu (lengthscales far beyond the data's extent).
constexpr double kMinPivot = 0.5;
// Phi's eigenvalues are >= 0 in exact arithmetic; its most negative one measures how far
// rounding has moved it, and a gamma that would make that move B = I + gamma Phi by more than
// this is refused. Rounding of the sums is amplified by K_uu^-1, up to 1 / jitter = 1e6, when
// the lengthscales are long against the pairs' spread: on 30000 readings at l = 47 m Phi's
// smallest eigenvalue was -7.7e-5 against 2e4, gamma = 1.3e4 put one of B's eigenvalues at
// zero, and the bound took the residuals for noise (sn2 0.09 dB^2, beta -4705: the fit failed
// or was refused). No gamma searched (at most 1e6) is refused where Phi is negative by 1e-9 or less;
// the simulator's missions came out byte-identical with the guard (estimation/README.md).
constexpr double kPhiRoundingMove = 1e-3;
// The residual sum of squares is >= 0; one below -1e-9 y'y is cancellation (the mean
// parameters then run off to about 1e9, as the kernel absorbs the constant), and taking it
// would make the bound look huge.
constexpr double kRssCancellation = 1e-9;
// The search over log sn2 at each gamma: steps of a factor e^0.5 from rss / n (where it lies
// unless few readings let the prior move it), refined to 1e-5 in log sn2.
constexpr double kLogNoiseStep = 0.5;
constexpr double kLogNoiseTolerance = 1e-5;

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
    add_gram_lower(ks.psi2, kb_.k);
    ks.kuf_y.noalias() += kb_.k * y_;
    ks.kuf_h.noalias() += kb_.k * h_.transpose();
    ts.hth.noalias() += h_ * h_.transpose();
    ts.hty.noalias() += h_ * y_;
    ts.yty += y_.squaredNorm();
    ts.n += static_cast<std::size_t>(nb);
  }
}

void Vfe::accumulate(std::span<const Reading> data, const double* w, const double* y, const ModelConfig& cfg,
                     const PairKernel& kernel, const MatM4& zs, KernelSums& ks, TargetSums& ts) {
  const Coords xs = block_coords();
  for (std::size_t start = 0; start < data.size(); start += kBlock) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBlock, data.size() - start));
    load_block(data, start, nb, cfg, kernel);
    kernel.cross(zs, xs, nb, kb_);
    // d_kuf_ is the gradient's work space, free here: K_uf diag(sqrt w), then K_uf diag(w).
    VecB wy(nb), sw(nb), wv(nb);
    for (int b = 0; b < nb; ++b) {
      const double wb = w[start + static_cast<std::size_t>(b)];
      wv(b) = wb;
      sw(b) = std::sqrt(wb);
      wy(b) = wb * y[start + static_cast<std::size_t>(b)];
      y_(b) = y[start + static_cast<std::size_t>(b)];
    }
    d_kuf_.noalias() = kb_.k * sw.asDiagonal();
    add_gram_lower(ks.psi2, d_kuf_);
    ks.kuf_y.noalias() += kb_.k * wy;
    d_kuf_.noalias() = kb_.k * wv.asDiagonal();
    ks.kuf_h.noalias() += d_kuf_ * h_.transpose();
    ts.hth.noalias() += h_ * wv.asDiagonal() * h_.transpose();
    ts.hty.noalias() += h_ * wy;
    ts.yty += wy.dot(y_);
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

void Vfe::tridiagonalize() {
  tri_.compute(phi_);
  const auto& packed = tri_.packedMatrix();
  t_diag_ = packed.diagonal();
  t_sub_.resize(m_);
  t_sub_.setZero();
  for (int i = 0; i + 1 < m_; ++i) t_sub_(i) = packed(i + 1, i);
}

// Sylvester's law of inertia: the number of T's eigenvalues below sigma is the number of
// negative pivots of T - sigma I (LDL', O(M); a zero pivot is nudged, as in LAPACK's dstebz).
int Vfe::eigenvalues_below(double sigma) const {
  int count = 0;
  double d = 1.0;
  for (int i = 0; i < m_; ++i) {
    const double off = i > 0 ? t_sub_(i - 1) : 0.0;
    d = (t_diag_(i) - sigma) - (i > 0 ? off * off / d : 0.0);
    if (d == 0.0) d = -std::numeric_limits<double>::min();
    if (d < 0.0) ++count;
  }
  return count;
}

// T's smallest eigenvalue if it is negative (0 otherwise): bisection between Gershgorin's lower
// bound and 0 on the count above, 64 steps of O(M).
double Vfe::smallest_eigenvalue_below_zero() const {
  if (m_ == 0 || eigenvalues_below(0.0) == 0) return 0.0;
  double lo = 0.0;
  for (int i = 0; i < m_; ++i) {
    const double r = (i > 0 ? std::abs(t_sub_(i - 1)) : 0.0) + (i + 1 < m_ ? std::abs(t_sub_(i)) : 0.0);
    lo = std::min(lo, t_diag_(i) - r);
  }
  double hi = 0.0;
  for (int step = 0; step < 64 && hi - lo > 0.0; ++step) {
    const double mid = 0.5 * (lo + hi);
    if (eigenvalues_below(mid) > 0) hi = mid; else lo = mid;
  }
  return lo;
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
  if (!phi_.allFinite()) return false;
  tridiagonalize();
  phi_rounding_ = -smallest_eigenvalue_below_zero();
  trace_phi_ = phi_.trace();
  const auto& packed = tri_.packedMatrix();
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

void Vfe::set_beta_prior(const BetaPrior& prior) {
  logdet_bp_[0] = 0.0;
  for (int u = 0; u < kMaxMeanFeatures; ++u) {
    b0_[u] = prior.mean[u];
    prec_[u] = 1.0 / (prior.sd[u] * prior.sd[u]);
    logdet_bp_[u + 1] = logdet_bp_[u] + 2.0 * std::log(prior.sd[u]);
  }
}

// With A = Bp^-1 + H'K^-1 H = La La' and c = H'K^-1 r0 (r0 = y - H b0):
//   log N(r0 | 0, K + H Bp H') = -n/2 log 2pi - 1/2 log|K| - 1/2 log|Bp| - 1/2 log|A|
//                                - 1/2 (r0'K^-1 r0 - c'A^-1 c)
// (the matrix determinant lemma and Woodbury's identity on H Bp H'), beta = b0 + A^-1 c.
double Vfe::integrated_likelihood(const MatPP& kihh, const VecP& kihy, double kiyy, double logdet_k, double n,
                                  double scale, VecP& beta, Eigen::LLT<MatPP>* a_out, double* quad_out) const {
  const int p = p_;
  VecP b0(p), c(p);
  for (int u = 0; u < p; ++u) b0(u) = b0_[u];
  c = kihy - kihh * b0;
  double quad = kiyy - 2.0 * b0.dot(kihy) + b0.dot(kihh * b0);
  MatPP a = kihh;
  for (int u = 0; u < p; ++u) a(u, u) += prec_[u];
  Eigen::LLT<MatPP> llt(a);
  if (a_out != nullptr) *a_out = llt;
  if (llt.info() != Eigen::Success) return -INFINITY;
  const VecP sol = llt.solve(c);
  beta = b0 + sol;  // defined even where the value below is not
  quad -= c.dot(sol);
  if (!(quad >= -kRssCancellation * std::max(scale, 1.0))) return -INFINITY;
  quad = std::max(quad, 0.0);
  if (quad_out != nullptr) *quad_out = quad;
  double logdet_a = 0.0;
  for (int u = 0; u < p; ++u) logdet_a += 2.0 * std::log(llt.matrixLLT()(u, u));
  return -0.5 * n * std::log(2.0 * std::numbers::pi) - 0.5 * logdet_k - 0.5 * logdet_bp_[p] - 0.5 * logdet_a -
         0.5 * quad;
}

// With B_T = I + gamma T = L_T D_T L_T' (tridiagonal, O(M)) and C = [Q'L^-1 K_uf y, Q'L^-1 K_uf H]
// (derivation in README.md), X = gamma C' B_T^-1 C (blocks X_yy, X_Hy, X_HH) gives every K^-1
// product at any sn2: sn2 H'K^-1 H = H'H - X_HH, sn2 H'K^-1 y = H'y - X_Hy,
// sn2 y'K^-1 y = y'y - X_yy, log|K| = n log sn2 + log|B_T|. So the objective at this gamma is a
// function of sn2 alone at O(P^3) a probe: bracketed from sn2 = rss / n (its optimum without
// priors) and refined by golden section.
double Vfe::collapsed_bound(double log_gamma, const TargetSums& ts, double kdiag, double noise_min, double& sn2,
                            VecP& beta) const {
  const int p = p_;
  const double gamma = std::exp(log_gamma);
  if (gamma * phi_rounding_ > kPhiRoundingMove) return -INFINITY;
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
  MatPP hh(p, p);
  VecP hy(p);
  for (int u = 0; u < p; ++u) {
    hy(u) = ts.hty(u) - x[1 + u][0];
    for (int v = 0; v < p; ++v) hh(u, v) = ts.hth(u, v) - x[1 + u][1 + v];
  }
  const double yy = ts.yty - x[0][0];
  const double n = static_cast<double>(ts.n);
  const double trace_term = 0.5 * gamma * nystrom_gap(kdiag);
  const double log_noise_min = std::log(noise_min), log_noise_max = std::log(kMaxModelVariance);
  const double log_signal_max = std::log(kMaxModelVariance);
  VecP b(p);
  auto objective = [&](double log_sn2, double& f) {
    log_sn2 = std::clamp(log_sn2, log_noise_min, log_noise_max);
    const double s = std::exp(log_sn2);
    if (log_gamma + log_sn2 > log_signal_max) { f = -INFINITY; return true; }
    const MatPP kihh = hh / s;
    const VecP kihy = hy / s;
    f = integrated_likelihood(kihh, kihy, yy / s, n * log_sn2 + logdet, n, ts.yty / s, b, nullptr) - trace_term +
        log_prior_variances(gamma * s, s);
    return true;
  };
  // The start: sn2 = rss / n, the optimum without priors (rss: the quadratic form at sn2 = 1).
  double rss = 0.0;
  if (!std::isfinite(integrated_likelihood(hh, hy, yy, logdet, n, ts.yty, b, nullptr, &rss))) return -INFINITY;
  const double hi = std::min(log_noise_max, log_signal_max - log_gamma);
  if (hi < log_noise_min) return -INFINITY;  // no sn2 keeps s2 = gamma sn2 within its bound
  const double start = std::clamp(std::log(std::max(rss / std::max(n, 1.0), noise_min)), log_noise_min, hi);
  double f0 = 0.0;
  (void)objective(start, f0);
  Bracket br;
  (void)bracket_max(objective, start, f0, kLogNoiseStep, log_noise_min, log_noise_max, br);
  (void)golden_section_max(objective, br, kLogNoiseTolerance);
  double f = -INFINITY;
  (void)objective(br.b, f);
  sn2 = std::exp(std::clamp(br.b, log_noise_min, log_noise_max));
  beta = b;
  return f;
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
  return f + lp_len_;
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

void Vfe::products(const KernelSums& ks, const TargetSums& ts, double gamma, double sn2, MatPP& kihh, VecP& kihy,
                   double& kiyy) {
  // K^-1 = (I - gamma K_fu L^-T B^-1 L^-1 K_uf) / sn2 (unit-variance K's): with
  // e = L_B^-1 L^-1 K_uf [y, H], sn2 [y, H]'K^-1 [y, H] = [y, H]'[y, H] - gamma e'e.
  ey_ = ks.kuf_y;
  l_.matrixL().solveInPlace(ey_);
  l_b_.matrixL().solveInPlace(ey_);
  eh_ = ks.kuf_h;
  l_.matrixL().solveInPlace(eh_);
  l_b_.matrixL().solveInPlace(eh_);
  kihh.noalias() = (ts.hth - gamma * (eh_.transpose() * eh_)) / sn2;
  kihy.noalias() = (ts.hty - gamma * (eh_.transpose() * ey_)) / sn2;
  kiyy = (ts.yty - gamma * ey_.squaredNorm()) / sn2;
}

bool Vfe::posterior(const Hyperparameters& h, const KernelSums& ks, const TargetSums& ts, double& bound, VecM& alpha,
                    MatUpper& r, int pivot[], MeanPosterior& mp) {
  const double s2 = h.signal_var, sn2 = h.noise_var, gamma = s2 / sn2;
  if (!factor_b(gamma)) return false;
  MatPP kihh(p_, p_);
  VecP kihy(p_);
  double kiyy = 0.0;
  products(ks, ts, gamma, sn2, kihh, kihy, kiyy);
  const double n = static_cast<double>(ts.n);
  double logdet_b = 0.0;
  for (int i = 0; i < m_; ++i) logdet_b += 2.0 * std::log(l_b_.matrixLLT()(i, i));
  Eigen::LLT<MatPP> a_llt;
  VecP beta(p_);
  const double lik = integrated_likelihood(kihh, kihy, kiyy, n * std::log(sn2) + logdet_b, n, ts.yty / sn2, beta, &a_llt);
  // Only beta's posterior must exist; the bound may have lost its sign to rounding (it is -inf
  // then), as with the EP sites' pseudo-readings, whose bound nobody reads.
  if (a_llt.info() != Eigen::Success || !beta.allFinite()) return false;
  double fit = lik;  // minus gamma / 2 nystrom_gap (written so a healthy gap keeps its bits)
  if (ks.kdiag > trace_phi_) fit = fit - ks.kdiag * s2 / (2.0 * sn2) + 0.5 * gamma * phi_.trace();
  bound = fit + log_prior_variances(s2, sn2) + lp_len_;
  mp.beta = beta;
  // alpha = sqrt(s2) L^-T L_B^-T c, c = sqrt(gamma / sn2) L_B^-1 L^-1 K_uf (y - H beta).
  VecM c = ks.kuf_y - ks.kuf_h * beta;
  l_.matrixL().solveInPlace(c);
  c *= std::sqrt(gamma / sn2);
  l_b_.matrixL().solveInPlace(c);
  alpha = c;
  l_b_.matrixU().solveInPlace(alpha);
  l_.matrixU().solveInPlace(alpha);
  alpha *= std::sqrt(s2);
  // G = gamma L^-T L_B^-T (L_B^-1 L^-1 K_uf H); mp.g = La^-1 G' (pivot order below).
  gh_ = eh_;
  l_b_.matrixU().solveInPlace(gh_);
  l_.matrixU().solveInPlace(gh_);
  gh_ *= gamma;
  mp.a_inv_l.setIdentity(p_, p_);
  a_llt.matrixL().solveInPlace(mp.a_inv_l);
  kuu_inv_minus_sigma_inv(w_);
  w_ *= s2;
  ldlt_w_.compute(w_);
  if (ldlt_w_.info() != Eigen::Success) return false;
  // W = P' L_W D L_W' P: R = sqrt(D) L_W' (upper), applied to P k0, i.e. k0 in pivot order.
  for (int i = 0; i < m_; ++i) pivot[i] = i;
  const auto& tr = ldlt_w_.transpositionsP();
  for (int i = 0; i < m_; ++i) std::swap(pivot[i], pivot[tr.coeff(i)]);
  mp.g.resize(p_, m_);
  for (int i = 0; i < m_; ++i) mp.g.col(i) = mp.a_inv_l * gh_.row(pivot[i]).transpose();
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
