// The pair kernels' values and gradients over the vectorised RBF blocks of simd_kernels.
#include "estimation/pair_kernel.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "estimation/simd_kernels.hpp"

namespace commap::estimation {
namespace {

Coords columns(const MatM4& zs) { return {zs.col(0).data(), zs.col(1).data(), zs.col(2).data(), zs.col(3).data()}; }

// Every kernel gradient term has one form, that of the RBF: weights E (M x k) on k scaled
// inputs w (4 x k), where E_ji = G_ji rbf(z_j, w_i) and dk(z, w)/dz = k (w - z), so
//   dF/dz_j   += wg sum_i E_ji (w_i - z_j)
//   dF/dlog l += wl sum_ji E_ji |w_i - z_j|^2 (per coordinate group)
//              = wl (cols . w_c^2 - 2 (E w')_c . z_c + rows . z_c^2) per coordinate c.
template <class E, class W>
void add_rbf_term(const E& e, const W& w, double wg, double wl, const MatM4& zs, MatM4& grad, double dlog_len[2],
                  MatM4& product) {
  product.noalias() = e * w.transpose();
  const VecM rows = e.rowwise().sum();
  const auto cols = e.colwise().sum().eval();
  grad.noalias() += wg * product;
  grad.noalias() -= wg * (rows.asDiagonal() * zs);
  for (int c = 0; c < kInputDim; ++c) {
    const double v = cols.dot(w.row(c).cwiseAbs2()) - 2.0 * product.col(c).dot(zs.col(c)) +
                     rows.dot(zs.col(c).cwiseAbs2());
    dlog_len[c < 2 ? 0 : 1] += wl * v;
  }
}

}  // namespace

PairKernel::PairKernel(KernelKind kind, double lengthscale_src, double lengthscale_dst) : kind_(kind) {
  // (A NaN copied into both groups is one lengthscale too: garbage, but not this error.)
  const bool one = lengthscale_src == lengthscale_dst || (std::isnan(lengthscale_src) && std::isnan(lengthscale_dst));
  // A broken invariant, not bad input (pair_kernel.hpp): CommMap shares the lengthscale for these
  // kinds, a map file's included (CommMap::scale_inducing). Tested by PairKernelDeathTest.
  if (shared_lengthscale(kind) && !one) {
    std::fprintf(stderr, "PairKernel: kernel %s has one shared lengthscale, got %g and %g\n", to_string(kind),
                 lengthscale_src, lengthscale_dst);
    std::abort();
  }
  len_[0] = lengthscale_src;
  len_[1] = lengthscale_dst;
  inv_len_[0] = 1.0 / lengthscale_src;
  inv_len_[1] = 1.0 / lengthscale_dst;
}

void PairKernel::scale(const MatZ& z, MatM4& zs) const {
  const int m = static_cast<int>(z.cols());
  zs.resize(m, kInputDim);
  for (int j = 0; j < m; ++j)
    for (int c = 0; c < kInputDim; ++c) zs(j, c) = z(c, j) * inv_len_[c < 2 ? 0 : 1];
}

void PairKernel::unscale(const MatM4& zs, MatZ& z) const {
  const int m = static_cast<int>(zs.rows());
  z.resize(kInputDim, m);
  for (int j = 0; j < m; ++j)
    for (int c = 0; c < kInputDim; ++c) z(c, j) = zs(j, c) * len_[c < 2 ? 0 : 1];
}

double PairKernel::diag(const double x[kInputDim]) const {
  if (!reciprocal()) return 1.0;
  const double d0 = x[0] - x[2], d1 = x[1] - x[3];
  return 0.5 * (1.0 + std::exp(-(d0 * d0 + d1 * d1)));  // |x - swap x|^2 / 2 = d0^2 + d1^2
}

// d/dlog l of (1 + e) / 2 is e |x - swap x|^2 / 2 with e = exp(-|x - swap x|^2 / 2), since
// |x - swap x|^2 scales as l^-2; the source and destination coordinates carry half each.
void PairKernel::add_diag_gradient(const Coords& x, int nb, double out[2]) const {
  if (!reciprocal()) return;
  double sum = 0.0;
  for (int b = 0; b < nb; ++b) {
    const double d0 = x[0][b] - x[2][b], d1 = x[1][b] - x[3][b];
    const double dist2 = 2.0 * (d0 * d0 + d1 * d1);
    sum += 0.5 * std::exp(-0.5 * dist2) * dist2;
  }
  out[0] += 0.5 * sum;
  out[1] += 0.5 * sum;
}

void PairKernel::cross(const MatM4& zs, const Coords& x, int nb, CrossBlock& out) const {
  const auto& kern = simd::kernels();
  const int m = static_cast<int>(zs.rows());
  MatMB& first = reciprocal() ? out.rbf : out.k;
  first.resize(m, nb);
  kern.kernel_colmajor(zs.data(), m, m, x.data(), nb, first.data(), m);
  if (!reciprocal()) return;
  out.rbf_swapped.resize(m, nb);
  kern.kernel_colmajor(zs.data(), m, m, swapped(x).data(), nb, out.rbf_swapped.data(), m);
  out.k = 0.5 * (out.rbf + out.rbf_swapped);
}

void PairKernel::gram(const MatM4& zs, MatMM& out, MatMM& scratch) const {
  const auto& kern = simd::kernels();
  const int m = static_cast<int>(zs.rows());
  const Coords zc = columns(zs);
  out.resize(m, m);
  kern.kernel_colmajor(zs.data(), m, m, zc.data(), m, out.data(), m);
  if (!reciprocal()) return;
  scratch.resize(m, m);
  kern.kernel_colmajor(zs.data(), m, m, swapped(zc).data(), m, scratch.data(), m);
  out = 0.5 * (out + scratch);
}

void PairKernel::tile(const MatM4& zs, const Coords& x, double* out) const {
  const auto& kern = simd::kernels();
  const int m = static_cast<int>(zs.rows());
  if (reciprocal()) kern.kernel_tile_reciprocal(zs.data(), m, m, x.data(), out);
  else kern.kernel_tile(zs.data(), m, m, x.data(), out);
}

// K_uu = K1 (K1_jl = rbf(z_j, z_l)), or for the reciprocal kernel (K1 + K2) / 2 with
// K2_jl = rbf(z_j, swap z_l), also symmetric. F depends on K_uu's entries (j, l) and (l, j)
// both (and K2's diagonal on z_j through both sides), so with E1 = G o K1 and E2 = G o K2 the
// terms are E1 on the pairs with (wg, wl) = (2, 1) for the RBF, and E1 on the pairs and E2 on
// the swapped pairs with (1, 1/2) each for the reciprocal kernel.
void PairKernel::add_gram_gradient(const MatMM& g, const MatM4& zs, MatM4& grad, double dlog_len[2],
                                   KernelGradientScratch& s) const {
  const auto& kern = simd::kernels();
  const int m = static_cast<int>(zs.rows());
  const Coords zc = columns(zs);
  const bool rec = reciprocal();
  s.weights.resize(m, m);
  kern.kernel_colmajor(zs.data(), m, m, zc.data(), m, s.weights.data(), m);
  s.weights.array() *= g.array();
  add_rbf_term(s.weights, zs.transpose(), rec ? 1.0 : 2.0, rec ? 0.5 : 1.0, zs, grad, dlog_len, s.product);
  if (!rec) return;
  kern.kernel_colmajor(zs.data(), m, m, swapped(zc).data(), m, s.weights.data(), m);
  s.weights.array() *= g.array();
  // The swapped pairs as a plain copy: an Eigen indexed view would lose the fixed maximum size
  // in the product and allocate.
  s.zs_swapped.resize(m, kInputDim);
  for (int c = 0; c < kInputDim; ++c) s.zs_swapped.col(c) = zs.col(swap_coord(c));
  add_rbf_term(s.weights, s.zs_swapped.transpose(), 1.0, 0.5, zs, grad, dlog_len, s.product);
}

// E = G o K on the inputs with (1, 1); for the reciprocal kernel E1 = G o K1 / 2 on the inputs
// and E2 = G o K2 / 2 on the swapped inputs.
void PairKernel::add_cross_gradient(MatMB& g, const CrossBlock& kb, const Coords& x, int nb, const MatM4& zs,
                                    MatM4& grad, double dlog_len[2], KernelGradientScratch& s) const {
  s.x.resize(kInputDim, nb);
  for (int c = 0; c < kInputDim; ++c)
    for (int b = 0; b < nb; ++b) s.x(c, b) = x[c][b];
  if (!reciprocal()) {
    g.array() *= kb.k.array();
    add_rbf_term(g, s.x, 1.0, 1.0, zs, grad, dlog_len, s.product);
    return;
  }
  s.block_weights.resize(g.rows(), g.cols());
  s.block_weights.array() = 0.5 * g.array() * kb.rbf_swapped.array();
  g.array() *= 0.5 * kb.rbf.array();
  add_rbf_term(g, s.x, 1.0, 1.0, zs, grad, dlog_len, s.product);
  s.x_swapped.resize(kInputDim, nb);
  for (int c = 0; c < kInputDim; ++c) s.x_swapped.row(c) = s.x.row(swap_coord(c));
  add_rbf_term(s.block_weights, s.x_swapped, 1.0, 1.0, zs, grad, dlog_len, s.product);
}

}  // namespace commap::estimation
