// The VFE bound's gradient in the inducing pairs and the lengthscales, through dF/dK_uu and
// dF/dK_uf (the kernel turns those into dF/dz and dF/dlog l), as GPflow gets from autodiff.
#include <algorithm>
#include <cmath>

#include "estimation/mean_function.hpp"
#include "estimation/simd_kernels.hpp"
#include "estimation/vfe.hpp"

namespace commap::estimation {

// With s2 and sn2 held fixed, in unit-variance form (Sigma = K_uu + gamma Psi2), and beta at its
// posterior mean (the integrand's mode, so by the envelope theorem beta's own change does not
// enter):
//   F = 1/2 log|K_uu| - 1/2 log|Sigma| + gamma/(2 sn2) Psi1' Sigma^-1 Psi1
//       + gamma/2 tr(K_uu^-1 Psi2) - gamma/2 sum k0(x_i, x_i) - 1/2 log|A| + const,
// Psi1 = K_uf r, r = y - H beta. The -1/2 log|A| of beta's integral (A = Bp^-1 + H'K^-1 H, with
// H'K^-1 H = (H'H - gamma (K_uf H)' Sigma^-1 K_uf H) / sn2) has the form of the data term once
// per column u_j of U, A^-1 = U U': gamma/(2 sn2) (K_uf H u_j)' Sigma^-1 (K_uf H u_j). So with
// the columns a_0 = Sigma^-1 Psi1, a_j = Sigma^-1 K_uf H u_j (Amat = [a_0 .. a_P]) and a
// reading's weights w_i = (r_i, h_i'u_1, .., h_i'u_P):
//   dF/dK_uu  = 1/2 (K_uu^-1 - Sigma^-1) - gamma/2 K_uu^-1 Psi2 K_uu^-1 - gamma/(2 sn2) Amat Amat'
//   dF/dPsi2  = gamma/2 (K_uu^-1 - Sigma^-1) - gamma^2/(2 sn2) Amat Amat'
//   dF/dk_u(x_i) = 2 dF/dPsi2 k_u(x_i) + gamma/sn2 Amat w_i     (a column of dF/dK_uf)
// with K_uu^-1 Psi2 K_uu^-1 = L^-T Phi L^-1: Cholesky factors and triangular products only.
// Because s2 and sn2 are at their optimum for these sums, this partial gradient is also the
// gradient of the optimised bound (envelope theorem).
bool Vfe::gradient(const Hyperparameters& h, std::span<const Reading> data, const ModelConfig& cfg,
                   const PairKernel& kernel, const MatM4& zs, const KernelSums& ks, const TargetSums& ts, MatM4& grad,
                   double dlog_len[2]) {
  const double sn2 = h.noise_var, gamma = h.signal_var / h.noise_var;
  if (!factor_b(gamma)) {
    grad.setConstant(m_, kInputDim, NAN);
    dlog_len[0] = dlog_len[1] = NAN;
    return false;
  }
  // beta's posterior at these sums, and U = La^-T (A^-1 = La^-T La^-1).
  MatPP kihh(p_, p_);
  VecP kihy(p_);
  double kiyy = 0.0;
  VecP beta(p_);
  Eigen::LLT<MatPP> a_llt;
  products(ks, ts, gamma, sn2, kihh, kihy, kiyy);
  double logdet_b = 0.0;
  for (int i = 0; i < m_; ++i) logdet_b += 2.0 * std::log(l_b_.matrixLLT()(i, i));
  const double n = static_cast<double>(ts.n);
  if (!std::isfinite(integrated_likelihood(kihh, kihy, kiyy, n * std::log(sn2) + logdet_b, n, ts.yty / sn2, beta,
                                           &a_llt))) {
    grad.setConstant(m_, kInputDim, NAN);
    dlog_len[0] = dlog_len[1] = NAN;
    return false;
  }
  MatPP u = MatPP::Identity(p_, p_);
  a_llt.matrixU().solveInPlace(u);  // U = La^-T
  amat_.resize(m_, 1 + p_);
  amat_.col(0) = ks.kuf_y - ks.kuf_h * beta;
  amat_.rightCols(p_).noalias() = ks.kuf_h * u;
  l_.matrixL().solveInPlace(amat_);
  l_b_.solveInPlace(amat_);
  l_.matrixU().solveInPlace(amat_);
  kuu_inv_minus_sigma_inv(d_psi2_);
  phi_l_inv_.noalias() = phi_ * l_inv_;
  d_kuu_.noalias() = 0.5 * d_psi2_;
  d_kuu_.noalias() -= (0.5 * gamma) * (l_inv_.transpose() * phi_l_inv_);
  d_kuu_.noalias() -= (gamma / (2.0 * sn2)) * amat_ * amat_.transpose();
  d_psi2_ *= 0.5 * gamma;
  d_psi2_.noalias() -= (gamma * gamma / (2.0 * sn2)) * amat_ * amat_.transpose();
  grad.setZero(m_, kInputDim);
  dlog_len[0] = dlog_len[1] = 0.0;
  kernel.add_gram_gradient(d_kuu_, zs, grad, dlog_len, kgs_);
  // The data term, block by block: the weights are the residuals r and U'h. dF/dPsi2 is
  // symmetric; its upper triangle is made the lower's mirror so the block product S K_uf is a
  // plain one (simd_kernels.hpp), M^2 kBlock multiply-adds a block.
  d_psi2_.triangularView<Eigen::StrictlyUpper>() = d_psi2_.transpose();
  const auto& vec = simd::kernels();
  const Coords xs = block_coords();
  for (std::size_t start = 0; start < data.size(); start += kBlock) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBlock, data.size() - start));
    load_block(data, start, nb, cfg, kernel);
    wts_.resize(1 + p_, nb);
    wts_.row(0) = (y_ - h_.transpose() * beta).transpose();
    wts_.bottomRows(p_).noalias() = u.transpose() * h_;
    kernel.cross(zs, xs, nb, kb_);
    d_kuf_.resize(m_, nb);
    vec.gemm(d_kuf_.data(), static_cast<int>(d_kuf_.outerStride()), d_psi2_.data(), static_cast<int>(d_psi2_.outerStride()),
             kb_.k.data(), 1, kb_.k.outerStride(), m_, nb, m_, 2.0, false, false);
    d_kuf_.noalias() += (gamma / sn2) * amat_ * wts_;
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
