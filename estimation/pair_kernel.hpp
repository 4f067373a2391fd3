// The unit-variance kernels over location pairs, k0 = k / s2 (GPflow's kernels' role): the RBF
// (isotropic or ARD) and the reciprocal RBF. K_uf, K_uu, the diagonal and their gradients; the
// only code that knows which kernel is in use, and the one place the source/destination swap is.
#pragma once

#include <array>

#include "estimation/eigen_config.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

// The swap exchanges the source and destination coordinates, (a, b) -> (b, a). It is an
// isometry of the scaled input space only if both groups share one lengthscale, so the kernel
// built on it (reciprocal) must have one; the runtime check is in PairKernel's constructor.
static_assert(shared_lengthscale(KernelKind::kReciprocal), "the reciprocal kernel swaps source and destination");

// Scaled inputs (x_src, y_src, x_dst, y_dst), each coordinate divided by its group's lengthscale,
// as four coordinate arrays (the layout of the vectorised kernels).
using Coords = std::array<const double*, kInputDim>;
// Coordinate c of swap(x) is coordinate swap_coord(c) of x.
constexpr int swap_coord(int c) { return (c + 2) % kInputDim; }
inline Coords swapped(const Coords& x) { return {x[swap_coord(0)], x[swap_coord(1)], x[swap_coord(2)], x[swap_coord(3)]}; }

// Scaled inducing pairs, one row each (M x 4).
using MatM4 = Eigen::Matrix<double, Eigen::Dynamic, kInputDim, Eigen::ColMajor, kMaxInducing, kInputDim>;
// A block's scaled inputs, one row per coordinate (the gradient's right-hand side).
using InputBlock = Eigen::Matrix<double, kInputDim, Eigen::Dynamic, Eigen::RowMajor, kInputDim, kBlock>;

// K_uf for a block of inputs. For the reciprocal kernel k = (rbf + rbf_swapped) / 2, and the
// gradient needs both halves; for the RBF only `k` is filled.
struct CrossBlock {
  MatMB k;
  MatMB rbf, rbf_swapped;
};

// Work space of the gradients (members of the caller, so nothing large lives on the stack).
struct KernelGradientScratch {
  MatMM weights;       // dF/dK o (an RBF half) on the inducing pairs
  MatMB block_weights; // the same for the second half of a data block
  MatM4 zs_swapped;    // swap of every inducing pair
  InputBlock x, x_swapped;
  MatM4 product;       // weights * inputs'
};

class PairKernel {
 public:
  // Aborts (a programming error, not a data error) if `kind` shares one lengthscale and the two
  // differ: CommMap keeps them equal for those kinds (tested).
  PairKernel(KernelKind kind, double lengthscale_src, double lengthscale_dst);
  PairKernel(KernelKind kind, const double lengthscale[2]) : PairKernel(kind, lengthscale[0], lengthscale[1]) {}

  KernelKind kind() const { return kind_; }
  bool reciprocal() const { return kind_ == KernelKind::kReciprocal; }
  // 1 / lengthscale of group g (0 source, 1 destination).
  double inverse_lengthscale(int g) const { return inv_len_[g]; }
  // A pair's scaled coordinates.
  void scale(const LocationPair& x, double out[kInputDim]) const {
    out[0] = x.src.x * inv_len_[0]; out[1] = x.src.y * inv_len_[0];
    out[2] = x.dst.x * inv_len_[1]; out[3] = x.dst.y * inv_len_[1];
  }
  // Inducing pairs in metres (4 x M) to scaled coordinates (M x 4), and back.
  void scale(const MatZ& z, MatM4& zs) const;
  void unscale(const MatM4& zs, MatZ& z) const;

  // k0(x, x) at scaled x: 1, or for the reciprocal kernel (1 + exp(-|x - swap x|^2 / 2)) / 2,
  // which falls from 1 (source at the destination) to 1/2 (far apart).
  double diag(const double x[kInputDim]) const;
  // d/dlog l_g of sum_b k0(x_b, x_b) over nb scaled inputs, added to out[g].
  void add_diag_gradient(const Coords& x, int nb, double out[2]) const;
  // K_uf (M x nb) between the scaled inducing pairs and nb scaled inputs.
  void cross(const MatM4& zs, const Coords& x, int nb, CrossBlock& out) const;
  // K_uu (M x M) without jitter; `scratch` holds the swapped half of the reciprocal kernel.
  void gram(const MatM4& zs, MatMM& out, MatMM& scratch) const;
  // Prediction tile: out[j * simd::kTile + t] = k0(z_j, x_t) (the reciprocal kernel's two halves
  // in one pass).
  void tile(const MatM4& zs, const Coords& x, double* out) const;

  // Gradients through K_uu and K_uf: with G = dF/dK (for K_uu the symmetric G, for K_uf the
  // M x nb G of the block `kb` at inputs x), add dF/dzs (M x 4, scaled coordinates) into `grad`
  // and dF/dlog l_g (pairs fixed in metres) into dlog_len[g]. `g` is overwritten.
  void add_gram_gradient(const MatMM& g, const MatM4& zs, MatM4& grad, double dlog_len[2],
                         KernelGradientScratch& s) const;
  void add_cross_gradient(MatMB& g, const CrossBlock& kb, const Coords& x, int nb, const MatM4& zs, MatM4& grad,
                          double dlog_len[2], KernelGradientScratch& s) const;

 private:
  KernelKind kind_;
  double len_[2], inv_len_[2];
};

}  // namespace commap::estimation
