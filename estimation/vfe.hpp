// The variational sparse GP of Titsias (2009) on fixed-size sums (the role of GPflow's sgpr.py):
// the sums, the collapsed bound and its optimum, the posterior and the bound's gradient, in the
// notation of ../shared/reference/sparse-gp.md, for the unit-variance kernel k0 = k / s2.
//
// Notation (gamma = s2 / sn2, r = y - H beta the residuals of the prior mean h(x)' beta):
//   L    = chol(K_uu + jitter I)                 K_uu, K_uf of k0
//   A A' = gamma L^-1 Psi2 L^-T = gamma Phi      Phi = Q T Q' (Householder; T tridiagonal)
//   B    = I + A A' = L_B L_B'
//   c    = L_B^-1 L^-1 Psi1 sqrt(gamma / sn2)    Psi1 = K_uf r = K_uf y - K_uf H beta
//
// The mean's coefficients are integrated out (Rasmussen & Williams section 2.7): beta ~
// N(b0, Bp) a priori (model_prior.hpp), K = sn2 I + s2 K_fu K_uu^-1 K_uf (unit-variance K's),
// r0 = y - H b0 and A = Bp^-1 + H'K^-1 H:
//   F    = log N(r0 | 0, K + H Bp H') - gamma (sum k0_ii - tr Phi) / 2
//        = -n/2 log 2pi - 1/2 log|K| - 1/2 log|Bp| - 1/2 log|A| - 1/2 (r0'K^-1 r0 - c'A^-1 c)
//          - gamma (sum k0_ii - tr Phi) / 2,          c = H'K^-1 r0
//   beta's posterior: N(b0 + A^-1 c, A^-1); the map's mean uses its mean, its variance adds
//   (h* - G'k0*)' A^-1 (h* - G'k0*) with G = gamma L^-T B^-1 L^-1 K_uf H.
// The fit maximises F + log p(s2) + log p(sn2) + log p(lengthscales) (MAP, model_prior.hpp).
#pragma once

#include <cstddef>
#include <span>

#include "estimation/eigen_config.hpp"
#include "estimation/model_prior.hpp"
#include "estimation/pair_kernel.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

// Sums that depend on the inducing pairs and the lengthscales (kept together, so a fit saves
// and restores its best state in one assignment).
struct KernelSums {
  MatMM psi2;         // Psi2 = sum k_u(x_i) k_u(x_i)' (lower triangle)
  VecM kuf_y;         // K_uf y
  MatMP kuf_h;        // K_uf H
  double kdiag = 0.0; // sum k0(x_i, x_i): n, except for the reciprocal kernel
};
// Sums of the readings alone.
struct TargetSums {
  MatPP hth;          // H'H
  VecP hty;           // H'y
  double yty = 0.0;   // y'y
  std::size_t n = 0;
};

// beta's posterior at fixed s2, sn2 and inducing pairs, as predictions read it: its mean, and
// the factor of its contribution to a prediction's variance, |a_inv_l h* - g k0*|^2 with
// a_inv_l = chol(A)^-1 and g = a_inv_l G' (P x M; its columns in the caller's order).
using MatPM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeanFeatures, kMaxInducing>;
struct MeanPosterior {
  VecP beta;
  MatPP a_inv_l;
  MatPM g;
};

// Upper-triangular R with R'R = W (the posterior's variance factor) in pivot order.
using MatUpper = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxInducing, kMaxInducing>;

class Vfe {
 public:
  // ---- the prior of the mean's coefficients (model_prior.hpp; the map-aware one until set) ----
  void set_beta_prior(const BetaPrior& prior);
  // The lengthscales' log prior at the current factorisation, added to every bound (the
  // caller knows the lengthscales; set before factorize()).
  void set_lengthscale_log_prior(double lp) { lp_len_ = lp; }
  // tr Phi = tr(L^-1 Psi2 L^-T) of the last factorize(): sum over the readings of the inducing
  // pairs' share of k0(x_i, x_i), the Nystrom approximation's (at most ks.kdiag).
  double trace_phi() const { return trace_phi_; }
  // How far rounding has moved Phi (minus its most negative eigenvalue, 0 if none) at the last
  // factorize(): collapsed_bound refuses a gamma at which that would move B by more than 1e-3.
  double phi_rounding() const { return phi_rounding_; }

  // ---- the sums ----
  // All sums from the readings: blocks of kBlock readings, one kernel block and one symmetric
  // rank-kBlock update (SYRK) into Psi2 each.
  void rebuild(std::span<const Reading> data, const ModelConfig& cfg, const PairKernel& kernel, const MatM4& zs,
               KernelSums& ks, TargetSums& ts);
  // Adds pseudo-readings at the pairs of `data` with targets y (not their rssi) and weights w,
  // the noise precision relative to 1 / sn2 (a pseudo-reading of noise variance sn2 / w): the
  // EP sites of censored readings. Every sum but kdiag and n (the bound's, not the posterior's).
  void accumulate(std::span<const Reading> data, const double* w, const double* y, const ModelConfig& cfg,
                  const PairKernel& kernel, const MatM4& zs, KernelSums& ks, TargetSums& ts);
  // One more reading: a rank-one update, O(M^2).
  void add(const Reading& r, const ModelConfig& cfg, const PairKernel& kernel, const MatM4& zs, KernelSums& ks,
           TargetSums& ts);

  // ---- at fixed inducing pairs and lengthscales, O(M^3) ----
  // L, Phi = Q T Q' and Q' L^-1 [K_uf y, K_uf H]. False if K_uu is not positive definite or
  // Phi not finite.
  bool factorize(const PairKernel& kernel, const MatM4& zs, double jitter, const KernelSums& ks, int features);
  // The objective (F plus the log priors) at gamma = exp(log_gamma), with sn2 (>= noise_min) at
  // its optimum for it and beta its posterior mean there. O(M) for B = Q (I + gamma T) Q' (a
  // tridiagonal factorisation), then a line search over sn2 at O(P^3) a probe. -inf where
  // rounding has made the sums inconsistent (see vfe.cpp).
  double collapsed_bound(double log_gamma, const TargetSums& ts, double kdiag, double noise_min, double& sn2,
                         VecP& beta) const;
  // The maximum of collapsed_bound over gamma; fills h's variances and beta's posterior mean.
  double optimum(const TargetSums& ts, double kdiag, double noise_min, Hyperparameters& h) const;
  // The posterior at h (s2, sn2; h.beta is not read: beta is integrated out): the objective
  // (F plus the log priors); beta's posterior `mp` (g's columns in pivot order); alpha with
  // mean(x) = h(x)' mp.beta + k0(x)' alpha; and the variance factor: var(x) = s2 k0(x, x) -
  // |R P k0(x)|^2 + |mp.a_inv_l h(x) - mp.g P k0(x)|^2 with R'R = W = s2 L^-T (I - B^-1) L^-1
  // (pivoted LDL'), P the pivot order `pivot`. False if B, W or A cannot be factored.
  bool posterior(const Hyperparameters& h, const KernelSums& ks, const TargetSums& ts, double& bound, VecM& alpha,
                 MatUpper& r, int pivot[], MeanPosterior& mp);
  // dF/dzs (M x 4, scaled inducing pairs) into grad and dF/dlog l (source, destination; pairs
  // fixed in metres; the lengthscale prior's term is the caller's) into dlog_len, at h's s2
  // and sn2 (at their optimum for these sums, so this partial gradient is the optimised
  // bound's); beta's posterior is recomputed here. Needs factorize(). One pass over the
  // readings plus O(M^3). False (grad NaN) if B cannot be factored.
  bool gradient(const Hyperparameters& h, std::span<const Reading> data, const ModelConfig& cfg,
                const PairKernel& kernel, const MatM4& zs, const KernelSums& ks, const TargetSums& ts, MatM4& grad,
                double dlog_len[2]);

 private:
  bool factor_b(double gamma);
  void tridiagonalize();
  int eigenvalues_below(double sigma) const;
  double smallest_eigenvalue_below_zero() const;
  // sum k0_ii - tr Phi, the Nystrom approximation's shortfall: >= 0 in exact arithmetic, so a
  // rounding below it is taken as 0 (a negative one would reward an unbounded gamma).
  double nystrom_gap(double kdiag) const { return kdiag > trace_phi_ ? kdiag - trace_phi_ : 0.0; }
  // log N(r0 | 0, K + H Bp H') from the K^-1 products H'K^-1 H, H'K^-1 y, y'K^-1 y and log|K|;
  // beta's posterior mean into beta and, if asked, chol(A) into a and the quadratic form
  // r0'K^-1 r0 - c'A^-1 c into quad. -inf if A cannot be factored or the quadratic form has
  // lost its sign to cancellation (scale: y'y / sn2).
  double integrated_likelihood(const MatPP& kihh, const VecP& kihy, double kiyy, double logdet_k, double n,
                               double scale, VecP& beta, Eigen::LLT<MatPP>* a, double* quad = nullptr) const;
  // The K^-1 products at the current factor_b (gamma, sn2), for posterior and gradient.
  void products(const KernelSums& ks, const TargetSums& ts, double gamma, double sn2, MatPP& kihh, VecP& kihy,
                double& kiyy);
  // (K_uu + gamma Psi2)^-1 = L^-T B^-1 L^-1, so K_uu^-1 - (K_uu + gamma Psi2)^-1 =
  // L^-T (I - B^-1) L^-1 = L_inv' L_inv - LB_inv' LB_inv with L_inv = L^-1, LB_inv = L_B^-1 L^-1
  // (left in l_inv_, lb_inv_): the posterior's variance factor and part of the gradient.
  void kuu_inv_minus_sigma_inv(MatMM& out);
  // Scaled inputs, targets and mean features of readings [start, start + nb).
  void load_block(std::span<const Reading> data, std::size_t start, int nb, const ModelConfig& cfg,
                  const PairKernel& kernel);
  Coords block_coords() const { return {x_[0], x_[1], x_[2], x_[3]}; }

  int m_ = 0, p_ = 0;       // inducing pairs, mean features
  // beta's prior: mean, precision (diagonal) and log|Bp|, over kMaxMeanFeatures.
  double b0_[kMaxMeanFeatures] = {}, prec_[kMaxMeanFeatures] = {}, logdet_bp_[kMaxMeanFeatures + 1] = {};
  double lp_len_ = 0.0;
  // The factorisation at the current lengthscales.
  MatMM kuu_, kuu_swapped_; // K_uu (+ jitter I) and the reciprocal kernel's swapped half
  Eigen::LLT<MatMM> l_;     // L
  MatMM phi_;               // Phi = L^-1 Psi2 L^-T
  double phi_rounding_ = 0.0;
  Eigen::Tridiagonalization<MatMM> tri_;
  VecM t_diag_, t_sub_;     // T's diagonal and subdiagonal (t_sub_(i) = T(i + 1, i))
  VecM qy_;                 // Q' L^-1 K_uf y
  VecM ey_;                 // L_B^-1 L^-1 K_uf y (posterior and gradient)
  MatMP eh_, gh_;           // L_B^-1 L^-1 K_uf H; work space for G and the gradient's columns
  // The gradient's columns Sigma^-1 K_uf [r, H U] (M x (1 + P), A^-1 = U U') and a block's
  // weights [r_i; U'h_i].
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxInducing, kMaxMeanFeatures + 1> amat_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeanFeatures + 1, kBlock> wts_;
  MatMP qh_;                // Q' L^-1 K_uf H
  double trace_phi_ = 0.0;
  // The posterior and the gradient at a gamma.
  MatMM b_;                 // B
  Eigen::LLT<MatMM> l_b_;   // L_B
  MatMM l_inv_, lb_inv_;    // L^-1, L_B^-1 L^-1
  MatMM w_;                 // W
  Eigen::LDLT<MatMM> ldlt_w_;
  MatMM d_kuu_, d_psi2_;    // dF/dK_uu, dF/dPsi2
  MatMM phi_l_inv_;         // Phi L^-1
  // A block of readings.
  double x_[kInputDim][kBlock] = {};
  VecB y_;                  // targets, or residuals r in the gradient
  MatPB h_;                 // mean features
  CrossBlock kb_;           // K_uf of the block
  MatMB d_kuf_;             // dF/dK_uf of the block
  KernelGradientScratch kgs_;
};

}  // namespace commap::estimation
