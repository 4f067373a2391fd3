// The variational sparse GP of Titsias (2009) on fixed-size sums (the role of GPflow's sgpr.py):
// the sums, the collapsed bound and its optimum, the posterior and the bound's gradient, in the
// notation of ../shared/reference/sparse-gp.md, for the unit-variance kernel k0 = k / s2.
//
// Notation (gamma = s2 / sn2, r = y - H beta the residuals of the prior mean h(x)' beta):
//   L    = chol(K_uu + jitter I)                 K_uu, K_uf of k0
//   A A' = gamma L^-1 Psi2 L^-T = gamma Phi      Phi = Q T Q' (Householder; T tridiagonal)
//   B    = I + A A' = L_B L_B'
//   c    = L_B^-1 L^-1 Psi1 sqrt(gamma / sn2)    Psi1 = K_uf r = K_uf y - K_uf H beta
//   F    = -n/2 log 2pi - sum log diag(L_B) - n/2 log sn2 - r'r / (2 sn2) + c'c / 2
//          - gamma (sum k0_ii - tr Phi) / 2
#pragma once

#include <cstddef>
#include <span>

#include "estimation/eigen_config.hpp"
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

// Upper-triangular R with R'R = W (the posterior's variance factor) in pivot order.
using MatUpper = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxInducing, kMaxInducing>;

class Vfe {
 public:
  // ---- the sums ----
  // All sums from the readings: blocks of kBlock readings, one kernel block and one symmetric
  // rank-kBlock update (SYRK) into Psi2 each.
  void rebuild(std::span<const Reading> data, const ModelConfig& cfg, const PairKernel& kernel, const MatM4& zs,
               KernelSums& ks, TargetSums& ts);
  // One more reading: a rank-one update, O(M^2).
  void add(const Reading& r, const ModelConfig& cfg, const PairKernel& kernel, const MatM4& zs, KernelSums& ks,
           TargetSums& ts);

  // ---- at fixed inducing pairs and lengthscales, O(M^3) ----
  // L, Phi = Q T Q' and Q' L^-1 [K_uf y, K_uf H]. False if K_uu is not positive definite or
  // Phi not finite.
  bool factorize(const PairKernel& kernel, const MatM4& zs, double jitter, const KernelSums& ks, int features);
  // F at gamma = exp(log_gamma), with beta and sn2 (>= noise_min) at their optimum for it.
  // O(M): B = Q (I + gamma T) Q', a tridiagonal factorisation. -inf where rounding has made
  // the sums inconsistent (see vfe.cpp).
  double collapsed_bound(double log_gamma, const TargetSums& ts, double kdiag, double noise_min, double& sn2,
                         VecP& beta) const;
  // The maximum of collapsed_bound over gamma; fills h's variances and mean parameters.
  double optimum(const TargetSums& ts, double kdiag, double noise_min, Hyperparameters& h) const;
  // The posterior at h (s2, sn2, beta): F in the reference form above; alpha with
  // mean(x) = m(x) + k0(x)' alpha; and the variance factor: var(x) = s2 k0(x, x) - |R P k0(x)|^2
  // with R'R = W = s2 L^-T (I - B^-1) L^-1 (pivoted LDL'), P the pivot order `pivot`.
  // False if B or W cannot be factored.
  bool posterior(const Hyperparameters& h, const KernelSums& ks, const TargetSums& ts, double& bound, VecM& alpha,
                 MatUpper& r, int pivot[]);
  // dF/dzs (M x 4, scaled inducing pairs) into grad and dF/dlog l (source, destination; pairs
  // fixed in metres) into dlog_len, at h (s2, sn2, beta at their optimum for these sums, so
  // this partial gradient is the optimised bound's). Needs factorize(). One pass over the
  // readings plus O(M^3). False (grad NaN) if B cannot be factored.
  bool gradient(const Hyperparameters& h, std::span<const Reading> data, const ModelConfig& cfg,
                const PairKernel& kernel, const MatM4& zs, const KernelSums& ks, MatM4& grad, double dlog_len[2]);

 private:
  bool factor_b(double gamma);
  // (K_uu + gamma Psi2)^-1 = L^-T B^-1 L^-1, so K_uu^-1 - (K_uu + gamma Psi2)^-1 =
  // L^-T (I - B^-1) L^-1 = L_inv' L_inv - LB_inv' LB_inv with L_inv = L^-1, LB_inv = L_B^-1 L^-1
  // (left in l_inv_, lb_inv_): the posterior's variance factor and part of the gradient.
  void kuu_inv_minus_sigma_inv(MatMM& out);
  // Scaled inputs, targets and mean features of readings [start, start + nb).
  void load_block(std::span<const Reading> data, std::size_t start, int nb, const ModelConfig& cfg,
                  const PairKernel& kernel);
  Coords block_coords() const { return {x_[0], x_[1], x_[2], x_[3]}; }

  int m_ = 0, p_ = 0;       // inducing pairs, mean features
  // The factorisation at the current lengthscales.
  MatMM kuu_, kuu_swapped_; // K_uu (+ jitter I) and the reciprocal kernel's swapped half
  Eigen::LLT<MatMM> l_;     // L
  MatMM phi_;               // Phi = L^-1 Psi2 L^-T
  Eigen::Tridiagonalization<MatMM> tri_;
  VecM t_diag_, t_sub_;     // T's diagonal and subdiagonal (t_sub_(i) = T(i + 1, i))
  VecM qy_;                 // Q' L^-1 K_uf y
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
