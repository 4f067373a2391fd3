// The VFE bound's gradient in the inducing pairs and the lengthscales, through dF/dK_uu and
// dF/dK_uf (the kernel turns those into dF/dz and dF/dlog l), as GPflow gets from autodiff.
#include <algorithm>
#include <cmath>

#include "estimation/mean_function.hpp"
#include "estimation/vfe.hpp"

namespace commap::estimation {

// With s2, sn2 and beta held fixed, in unit-variance form (Sigma = K_uu + gamma Psi2):
//   F = 1/2 log|K_uu| - 1/2 log|Sigma| + gamma/(2 sn2) Psi1' Sigma^-1 Psi1
//       + gamma/2 tr(K_uu^-1 Psi2) - gamma/2 sum k0(x_i, x_i) + const.
// With a = Sigma^-1 Psi1 = L^-T B^-1 L^-1 Psi1:
//   dF/dK_uu  = 1/2 (K_uu^-1 - Sigma^-1) - gamma/2 K_uu^-1 Psi2 K_uu^-1 - gamma/(2 sn2) a a'
//   dF/dPsi2  = gamma/2 (K_uu^-1 - Sigma^-1) - gamma^2/(2 sn2) a a'
//   dF/dk_u(x_i) = 2 dF/dPsi2 k_u(x_i) + gamma/sn2 a r_i       (a column of dF/dK_uf)
// with K_uu^-1 Psi2 K_uu^-1 = L^-T Phi L^-1: Cholesky factors and triangular products only.
// Because s2, sn2 and beta are at their optimum for these sums, this partial gradient is also
// the gradient of the optimised bound (envelope theorem).
bool Vfe::gradient(const Hyperparameters& h, std::span<const Reading> data, const ModelConfig& cfg,
                   const PairKernel& kernel, const MatM4& zs, const KernelSums& ks, MatM4& grad, double dlog_len[2]) {
  const double sn2 = h.noise_var, gamma = h.signal_var / h.noise_var;
  VecP beta(p_);
  for (int u = 0; u < p_; ++u) beta(u) = h.beta[u];
  if (!factor_b(gamma)) {
    grad.setConstant(m_, kInputDim, NAN);
    dlog_len[0] = dlog_len[1] = NAN;
    return false;
  }
  VecM a = ks.kuf_y - ks.kuf_h * beta;
  l_.matrixL().solveInPlace(a);
  l_b_.solveInPlace(a);
  l_.matrixU().solveInPlace(a);
  kuu_inv_minus_sigma_inv(d_psi2_);
  phi_l_inv_.noalias() = phi_ * l_inv_;
  d_kuu_.noalias() = 0.5 * d_psi2_;
  d_kuu_.noalias() -= (0.5 * gamma) * (l_inv_.transpose() * phi_l_inv_);
  d_kuu_.noalias() -= (gamma / (2.0 * sn2)) * a * a.transpose();
  d_psi2_ *= 0.5 * gamma;
  d_psi2_.noalias() -= (gamma * gamma / (2.0 * sn2)) * a * a.transpose();
  grad.setZero(m_, kInputDim);
  dlog_len[0] = dlog_len[1] = 0.0;
  kernel.add_gram_gradient(d_kuu_, zs, grad, dlog_len, kgs_);
  // The data term, block by block; y_ holds the residuals r.
  const Coords xs = block_coords();
  for (std::size_t start = 0; start < data.size(); start += kBlock) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBlock, data.size() - start));
    load_block(data, start, nb, cfg, kernel);
    y_.noalias() -= h_.transpose() * beta;
    kernel.cross(zs, xs, nb, kb_);
    d_kuf_.noalias() = 2.0 * (d_psi2_.selfadjointView<Eigen::Lower>() * kb_.k);
    d_kuf_.noalias() += (gamma / sn2) * a * y_.transpose();
    kernel.add_cross_gradient(d_kuf_, kb_, xs, nb, zs, grad, dlog_len, kgs_);
    // The bound's -gamma/2 sum k0(x_i, x_i) term, which depends on the lengthscale with the
    // reciprocal kernel.
    double d_kdiag[2] = {0.0, 0.0};
    kernel.add_diag_gradient(xs, nb, d_kdiag);
    for (int g = 0; g < 2; ++g) dlog_len[g] -= 0.5 * gamma * d_kdiag[g];
  }
  return true;
}

}  // namespace commap::estimation
