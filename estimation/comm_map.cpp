// CommMap: readings into sufficient statistics, the factorisation at fixed lengthscales, and the
// posterior (the numerically stable VFE form of ../shared/reference/sparse-gp.md, on the sums).
#include "estimation/comm_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "estimation/mean_function.hpp"
#include "estimation/simd_kernels.hpp"

namespace commap::estimation {

const char* to_string(MeanKind k) {
  switch (k) {
    case MeanKind::kConstant: return "constant";
    case MeanKind::kPathLoss: return "pathloss";
    case MeanKind::kMapAware: return "map";
  }
  return "?";
}
const char* to_string(KernelKind k) {
  switch (k) {
    case KernelKind::kIsotropic: return "isotropic";
    case KernelKind::kArd: return "ard";
    case KernelKind::kReciprocal: return "reciprocal";
  }
  return "?";
}

CommMap::CommMap(const ModelConfig& config) : config_(config) {
  config_.inducing = std::clamp(config_.inducing, 1, kMaxInducing);
  if (shared_lengthscale(config_.kernel)) hyper_.lengthscale[1] = hyper_.lengthscale[0];
  // Touch every page of this object now, at initialisation: most of its 11 MB are work matrices
  // that nothing writes before the first fit, and the kernel would otherwise map them page by
  // page (about 1500 page faults) inside that fit, in the loop. Each byte is rewritten with its
  // own value (unsigned char may hold an indeterminate value), so no state changes.
  volatile unsigned char* bytes = reinterpret_cast<volatile unsigned char*>(this);
  for (std::size_t i = 0; i < sizeof(CommMap); i += 4096) bytes[i] = bytes[i];
}

void CommMap::mean_features(const LocationPair& x, double* h) const { estimation::mean_features(config_, x, h); }

double CommMap::prior_mean(const LocationPair& x) const { return mean_value(config_, hyper_, x); }

LocationPair CommMap::inducing_pair(int j) const {
  return {{z_(0, j), z_(1, j)}, {z_(2, j), z_(3, j)}, 0};
}

void CommMap::scale_inducing() {
  const double is = 1.0 / hyper_.lengthscale[0], id = 1.0 / hyper_.lengthscale[1];
  zs_.resize(m_, 4);
  for (int j = 0; j < m_; ++j) {
    zs_(j, 0) = z_(0, j) * is; zs_(j, 1) = z_(1, j) * is;
    zs_(j, 2) = z_(2, j) * id; zs_(j, 3) = z_(3, j) * id;
  }
}

ReadingStore::AddResult CommMap::add(const Reading& r) {
  const auto res = store_.add(r);
  if (res == ReadingStore::AddResult::kAdded && m_ > 0) add_to_sums(r);
  return res;
}

std::size_t CommMap::merge(std::span<const Reading> readings) {
  std::size_t added = 0;
  for (const Reading& r : readings) added += add(r) == ReadingStore::AddResult::kAdded ? 1 : 0;
  return added;
}
std::size_t CommMap::merge(const CommMap& other) { return merge(other.store_.readings()); }

void CommMap::kernel_uf(const double* const x[4], int nb) {
  const auto& kern = simd::kernels();
  kb_.resize(m_, nb);
  kern.kernel_colmajor(zs_.data(), m_, m_, x, nb, kb_.data(), m_);
  if (!reciprocal()) return;
  // swap(x) = (x_dst, x_src): the same arrays in the other order (one lengthscale for both).
  const double* xr[4] = {x[2], x[3], x[0], x[1]};
  kb2_.resize(m_, nb);
  kern.kernel_colmajor(zs_.data(), m_, m_, xr, nb, kb2_.data(), m_);
  kb_ = 0.5 * (kb_ + kb2_);
}

// One reading: k_u by the vectorised kernel, then rank-one updates of the sums, O(M^2).
void CommMap::add_to_sums(const Reading& r) {
  const double is = 1.0 / hyper_.lengthscale[0], id = 1.0 / hyper_.lengthscale[1];
  const double x0 = r.pair.src.x * is, x1 = r.pair.src.y * is, x2 = r.pair.dst.x * id, x3 = r.pair.dst.y * id;
  const double* xs[4] = {&x0, &x1, &x2, &x3};
  kernel_uf(xs, 1);
  const int p = features();
  double h[kMaxMeanFeatures];
  mean_features(r.pair, h);
  auto k = kb_.col(0);
  ks_.psi2.selfadjointView<Eigen::Lower>().rankUpdate(k);
  ks_.kuf_y.noalias() += r.rssi_dbm * k;
  for (int a = 0; a < p; ++a) {
    ks_.kuf_h.col(a).noalias() += h[a] * k;
    hty_(a) += h[a] * r.rssi_dbm;
    for (int b = 0; b < p; ++b) hth_(a, b) += h[a] * h[b];
  }
  yty_ += r.rssi_dbm * r.rssi_dbm;
  ks_.kdiag += kernel_diag(x0, x1, x2, x3);
  ++n_;
}

// All sums from the store at the current lengthscales and inducing pairs: blocks of kBlock
// readings, one kernel block and one symmetric rank-kBlock update (SYRK) each.
void CommMap::rebuild_sums() {
  const int p = features();
  ks_.psi2.setZero(m_, m_);
  ks_.kuf_y.setZero(m_);
  ks_.kuf_h.setZero(m_, p);
  hth_.setZero(p, p);
  hty_.setZero(p);
  yty_ = 0.0;
  ks_.kdiag = 0.0;
  n_ = 0;
  const double is = 1.0 / hyper_.lengthscale[0], id = 1.0 / hyper_.lengthscale[1];
  const auto data = store_.readings();
  const double* xs[4] = {xb_[0], xb_[1], xb_[2], xb_[3]};
  for (std::size_t start = 0; start < data.size(); start += kBlock) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBlock, data.size() - start));
    yb_.resize(nb);
    hb_.resize(p, nb);
    for (int b = 0; b < nb; ++b) {
      const Reading& r = data[start + static_cast<std::size_t>(b)];
      xb_[0][b] = r.pair.src.x * is; xb_[1][b] = r.pair.src.y * is;
      xb_[2][b] = r.pair.dst.x * id; xb_[3][b] = r.pair.dst.y * id;
      yb_(b) = r.rssi_dbm;
      ks_.kdiag += kernel_diag(xb_[0][b], xb_[1][b], xb_[2][b], xb_[3][b]);
      double h[kMaxMeanFeatures];
      mean_features(r.pair, h);
      for (int a = 0; a < p; ++a) hb_(a, b) = h[a];
    }
    kernel_uf(xs, nb);
    ks_.psi2.selfadjointView<Eigen::Lower>().rankUpdate(kb_);
    ks_.kuf_y.noalias() += kb_ * yb_;
    ks_.kuf_h.noalias() += kb_ * hb_.transpose();
    hth_.noalias() += hb_ * hb_.transpose();
    hty_.noalias() += hb_ * yb_;
    yty_ += yb_.squaredNorm();
    n_ += static_cast<std::size_t>(nb);
  }
}

// K_uu (unit variance, with jitter), its Cholesky factor L0, P = L0^-1 Psi2 L0^-T and P's
// Householder tridiagonalisation P = Q T Q', which makes the bound an O(M) function of the
// variances (see inner_bound). O(M^3), about a sixth of an eigen-decomposition's cost. False if
// K_uu is not positive definite.
bool CommMap::factorize() {
  const double* zc[4] = {zs_.col(0).data(), zs_.col(1).data(), zs_.col(2).data(), zs_.col(3).data()};
  work_a_.resize(m_, m_);
  simd::kernels().kernel_colmajor(zs_.data(), m_, m_, zc, m_, work_a_.data(), m_);
  if (reciprocal()) {
    const double* zr[4] = {zc[2], zc[3], zc[0], zc[1]};
    work_d_.resize(m_, m_);
    simd::kernels().kernel_colmajor(zs_.data(), m_, m_, zr, m_, work_d_.data(), m_);
    work_a_ = 0.5 * (work_a_ + work_d_);
  }
  work_a_.diagonal().array() += config_.jitter;
  llt_uu_.compute(work_a_);
  if (llt_uu_.info() != Eigen::Success) { ++numeric_failures_; return false; }
  p_ = ks_.psi2.selfadjointView<Eigen::Lower>();
  llt_uu_.matrixL().solveInPlace(p_);
  p_.transposeInPlace();
  llt_uu_.matrixL().solveInPlace(p_);
  trace_p_ = p_.trace();
  if (!p_.allFinite()) { ++numeric_failures_; return false; }
  tri_.compute(p_);
  const auto& packed = tri_.packedMatrix();
  t_diag_ = packed.diagonal();
  t_sub_.resize(m_);
  t_sub_.setZero();
  for (int i = 0; i + 1 < m_; ++i) t_sub_(i) = packed(i + 1, i);
  b_y_ = ks_.kuf_y;
  llt_uu_.matrixL().solveInPlace(b_y_);
  g_ = ks_.kuf_h;
  llt_uu_.matrixL().solveInPlace(g_);
  // Q' v = H_{M-2} ... H_0 v, H_i = I - h_i u_i u_i', u_i = (0 .. 0, 1, packed(i+2.., i)) with
  // the 1 at row i + 1 (Eigen's layout of the Householder vectors).
  const auto& hc = tri_.householderCoefficients();
  const int p = features();
  for (int i = 0; i + 1 < m_; ++i) {
    const int len = m_ - i - 2;
    const auto ess = packed.col(i).segment(i + 2, len);
    const double hi = hc(i);
    auto reflect = [&](auto&& v) {
      const double s = hi * (v(i + 1) + ess.dot(v.segment(i + 2, len)));
      v(i + 1) -= s;
      v.segment(i + 2, len) -= s * ess;
    };
    reflect(b_y_);
    for (int u = 0; u < p; ++u) reflect(g_.col(u));
  }
  return true;
}

// The bound at gamma = s2 / sn2 with the mean parameters and the noise variance at their
// optimum for that gamma (both closed form on the sums; derivation in README.md). With
// A = I + gamma T = L_A D_A L_A' (tridiagonal, O(M)) and C = [b_y, G] (in Q's basis):
//   X = gamma C' A^-1 C;  X_yy, X_Gy, X_GG its blocks
//   beta = (H'H - X_GG)^-1 (H'y - X_Gy)
//   Q = r'r - (X_yy - 2 beta' X_Gy + beta' X_GG beta),  sn2 = Q / n
//   F = -n/2 log 2pi - 1/2 log|A| - n/2 log sn2 - Q / (2 sn2) - gamma (sum k0_ii - tr P) / 2
// Rounding guards (both return -inf, so the searches avoid such parameters): A's eigenvalues
// are 1 + gamma lambda_i >= 1 in exact arithmetic, so every LDL' pivot is >= 1, and one below
// 1/2 means P has lost its positive semi-definiteness to a nearly singular K_uu (lengthscales
// far beyond the data's extent). Q is a residual sum of squares, >= 0; a clearly negative one
// is cancellation (the mean parameters then run off to about 1e9, as the kernel absorbs the
// constant), and taking it would make the bound look huge.
double CommMap::inner_bound(double log_gamma, double& sn2, VecP& beta) const {
  const int p = features();
  const double gamma = std::exp(log_gamma);
  // One forward pass: A's LDL' pivots, L_A^-1 C and X.
  double logdet = 0.0;
  double x[1 + kMaxMeanFeatures][1 + kMaxMeanFeatures] = {};
  double prev_pivot = 1.0;
  double w[1 + kMaxMeanFeatures] = {};  // row i - 1 of L_A^-1 C
  // X = gamma (L_A^-1 C)' D_A^-1 (L_A^-1 C), accumulated row by row.
  for (int i = 0; i < m_; ++i) {
    double pivot = 1.0 + gamma * t_diag_(i);
    double l = 0.0;
    if (i > 0) {
      l = gamma * t_sub_(i - 1) / prev_pivot;
      pivot -= l * gamma * t_sub_(i - 1);
    }
    if (!(pivot >= 0.5)) return -INFINITY;
    logdet += std::log(pivot);
    double c[1 + kMaxMeanFeatures];
    c[0] = b_y_(i);
    for (int u = 0; u < p; ++u) c[1 + u] = g_(i, u);
    for (int u = 0; u <= p; ++u) { c[u] -= l * w[u]; w[u] = c[u]; }
    const double inv = gamma / pivot;
    for (int u = 0; u <= p; ++u)
      for (int v = 0; v <= p; ++v) x[u][v] += inv * c[u] * c[v];
    prev_pivot = pivot;
  }
  MatPP a = hth_;
  VecP rv = hty_;
  for (int u = 0; u < p; ++u) {
    rv(u) -= x[1 + u][0];
    for (int v = 0; v < p; ++v) a(u, v) -= x[1 + u][1 + v];
  }
  // A tiny ridge keeps beta defined when a feature does not vary in the data (no walls seen).
  for (int u = 0; u < p; ++u) a(u, u) += 1e-9 * (1.0 + std::abs(hth_(u, u)));
  beta = a.ldlt().solve(rv);
  double q = yty_ - 2.0 * beta.dot(hty_) + beta.dot(hth_ * beta);
  double xq = x[0][0];
  for (int u = 0; u < p; ++u) {
    xq -= 2.0 * beta(u) * x[1 + u][0];
    for (int v = 0; v < p; ++v) xq += beta(u) * x[1 + u][1 + v] * beta(v);
  }
  q -= xq;
  if (!(q >= -1e-9 * std::max(yty_, 1.0))) return -INFINITY;
  q = std::max(q, 0.0);
  const double n = static_cast<double>(n_);
  sn2 = std::max(q / n, config_.noise_var_min);
  return -0.5 * n * std::log(2.0 * std::numbers::pi) - 0.5 * logdet - 0.5 * n * std::log(sn2) -
         q / (2.0 * sn2) - 0.5 * gamma * (ks_.kdiag - trace_p_);
}

// Maximises inner_bound over log gamma: a grid over gamma in [1e-4, 1e6], then golden-section
// refinement around the best grid point. Fills h's variances and mean parameters.
double CommMap::inner_optimum(Hyperparameters& h) const {
  const double lo = std::log(1e-4), hi = std::log(1e6), step = 0.5;
  double best_lg = lo, best_f = -INFINITY, sn2 = 1.0;
  VecP beta;
  for (double lg = lo; lg <= hi + 1e-12; lg += step) {
    const double f = inner_bound(lg, sn2, beta);
    if (f > best_f) { best_f = f; best_lg = lg; }
  }
  double a = best_lg - step, b = best_lg + step;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = inner_bound(c, sn2, beta), fd = inner_bound(d, sn2, beta);
  for (int it = 0; it < 30; ++it) {
    if (fc > fd) { b = d; d = c; fd = fc; c = b - r * (b - a); fc = inner_bound(c, sn2, beta); }
    else { a = c; c = d; fc = fd; d = a + r * (b - a); fd = inner_bound(d, sn2, beta); }
  }
  double lg = fc > fd ? c : d;
  double f = inner_bound(lg, sn2, beta);
  if (f < best_f) { lg = best_lg; f = inner_bound(lg, sn2, beta); }
  h.noise_var = sn2;
  h.signal_var = std::exp(lg) * sn2;
  for (int u = 0; u < features(); ++u) h.beta[u] = beta(u);
  return f;
}

// Posterior from the sums and the factorisation, hyperparameters fixed (sparse-gp.md, steps
// 1-5, with K_uu = s2 (K0 + jitter I), Psi2 = s2^2 Psi2_0, Psi1 = s2 (kuf_y - kuf_h beta)):
//   B = I + gamma P, L_B = chol(B), c = L_B^-1 L0^-1 (kuf_y - kuf_h beta) sqrt(gamma / sn2)
//   mean(x) = m(x) + k0(x)' alpha, alpha = sqrt(s2) L0^-T L_B^-T c
//   var(x)  = s2 - s2 k0' W0 k0,  W0 = T1'T1 - T2'T2, T1 = L0^-1, T2 = L_B^-1 L0^-1
// W = s2 W0 is factored once (pivoted LDL') into an upper-triangular S, so a variance is one
// triangular product |S P k0|^2 (M^2 / 2 multiply-adds).
bool CommMap::factor_b(double gamma) {
  work_b_ = gamma * p_;
  work_b_.diagonal().array() += 1.0;
  llt_b_.compute(work_b_);
  if (llt_b_.info() != Eigen::Success) { ++numeric_failures_; return false; }
  return true;
}

void CommMap::k0_inverse_minus_s_inverse(MatMM& t1, MatMM& t2, MatMM& out) const {
  t1.setIdentity(m_, m_);
  llt_uu_.matrixL().solveInPlace(t1);
  t2 = t1;
  llt_b_.matrixL().solveInPlace(t2);
  out.noalias() = t1.transpose() * t1;
  out.noalias() -= t2.transpose() * t2;
}

bool CommMap::build_posterior() {
  posterior_ready_ = false;
  const int p = features();
  const double s2 = hyper_.signal_var, sn2 = hyper_.noise_var, gamma = s2 / sn2;
  if (!factor_b(gamma)) return false;
  VecP beta(p);
  for (int u = 0; u < p; ++u) beta(u) = hyper_.beta[u];
  VecM c = ks_.kuf_y - ks_.kuf_h * beta;
  llt_uu_.matrixL().solveInPlace(c);
  c *= std::sqrt(gamma / sn2);
  llt_b_.matrixL().solveInPlace(c);
  // The bound, in the reference form (also a check on inner_bound).
  const double n = static_cast<double>(n_);
  const double rr = yty_ - 2.0 * beta.dot(hty_) + beta.dot(hth_ * beta);
  double logdet_b = 0.0;
  for (int i = 0; i < m_; ++i) logdet_b += std::log(llt_b_.matrixLLT()(i, i));
  bound_ = -0.5 * n * std::log(2.0 * std::numbers::pi) - logdet_b - 0.5 * n * std::log(sn2) - rr / (2.0 * sn2) +
           0.5 * c.squaredNorm() - ks_.kdiag * s2 / (2.0 * sn2) + 0.5 * gamma * p_.trace();
  alpha_ = c;
  llt_b_.matrixU().solveInPlace(alpha_);
  llt_uu_.matrixU().solveInPlace(alpha_);
  alpha_ *= std::sqrt(s2);
  // W = s2 (T1'T1 - T2'T2).
  k0_inverse_minus_s_inverse(work_a_, work_b_, work_c_);
  work_c_ *= s2;
  ldlt_w_.compute(work_c_);
  if (ldlt_w_.info() != Eigen::Success) { ++numeric_failures_; return false; }
  // W = P' L D L' P: S = sqrt(D) L' (upper), applied to P k0, i.e. k0 in pivot order.
  for (int i = 0; i < m_; ++i) perm_[i] = i;
  const auto& tr = ldlt_w_.transpositionsP();
  for (int i = 0; i < m_; ++i) std::swap(perm_[i], perm_[tr.coeff(i)]);
  s_.resize(m_, m_);
  s_.setZero();
  const auto& ld = ldlt_w_.matrixLDLT();
  const auto dvec = ldlt_w_.vectorD();
  for (int i = 0; i < m_; ++i) {
    const double sd = std::sqrt(std::max(dvec(i), 0.0));
    s_(i, i) = sd;
    for (int j = i + 1; j < m_; ++j) s_(i, j) = sd * ld(j, i);
  }
  zs_p_.resize(m_, 4);
  alpha_p_.resize(m_);
  for (int i = 0; i < m_; ++i) {
    zs_p_.row(i) = zs_.row(perm_[i]);
    alpha_p_(i) = alpha_(perm_[i]);
  }
  posterior_ready_ = true;
  posterior_readings_ = store_.size();
  return true;
}

bool CommMap::refresh() {
  if (m_ == 0) return false;
  if (!factorize()) return false;
  return build_posterior();
}

bool CommMap::set_model(std::span<const LocationPair> inducing, const Hyperparameters& h) {
  if (inducing.empty() || inducing.size() > static_cast<std::size_t>(kMaxInducing)) return false;
  m_ = static_cast<int>(inducing.size());
  z_.resize(4, m_);
  for (int j = 0; j < m_; ++j) {
    const auto& q = inducing[static_cast<std::size_t>(j)];
    z_(0, j) = q.src.x; z_(1, j) = q.src.y; z_(2, j) = q.dst.x; z_(3, j) = q.dst.y;
  }
  hyper_ = h;
  if (shared_lengthscale(config_.kernel)) hyper_.lengthscale[1] = hyper_.lengthscale[0];
  scale_inducing();
  rebuild_sums();
  return refresh();
}

double CommMap::bound_at(const Hyperparameters& h) {
  hyper_ = h;
  if (shared_lengthscale(config_.kernel)) hyper_.lengthscale[1] = hyper_.lengthscale[0];
  scale_inducing();
  rebuild_sums();
  if (!refresh()) return -INFINITY;
  return bound_;
}

}  // namespace commap::estimation
