// The GP's inner loops (RBF kernel blocks, the batched variance quadratic form and the fit's block
// products), written once with GCC/Clang vector extensions and compiled twice: for the baseline
// x86-64 ISA and for AVX2+FMA, chosen once at start-up from the CPU's flags. No Eigen inside, so the two builds
// share no inline code (no ODR hazard), and the library still runs on CPUs without AVX2.
#pragma once

#include <cstddef>

namespace commap::estimation::simd {

// Pairs per tile in the batched prediction path.
inline constexpr int kTile = 16;
// Dot products per tile tri_sqnorm_dot computes beside the norm (the mean's weights and beta's
// rows: 1 + kMaxMeanFeatures).
inline constexpr int kMaxDots = 4;

struct Kernels {
  // out[j + b * ld] = exp(-0.5 * |z_j - x_b|^2) for j < m, b < nb. z: m x 4, column-major with
  // leading dimension ldz (coordinates already divided by their lengthscales); x: 4 arrays of nb
  // scaled coordinates (x0, x1, x2, x3).
  void (*kernel_colmajor)(const double* z, int ldz, int m, const double* const x[4], int nb,
                          double* out, int ld);
  // Tile layout for predictions: out[j * kTile + t] = exp(-0.5 * |z_j - x_t|^2), t < kTile.
  void (*kernel_tile)(const double* z, int ldz, int m, const double* const x[4], double* out);
  // The same for the reciprocal kernel: (rbf(z_j, x_t) + rbf(z_j, swap x_t)) / 2, swap x =
  // (x2, x3, x0, x1).
  void (*kernel_tile_reciprocal)(const double* z, int ldz, int m, const double* const x[4], double* out);
  // For one tile k (m x kTile, layout as above) and an upper-triangular m x m matrix s stored
  // row-major with leading dimension lds: sq[t] = |s k_t|^2 and, for na <= kMaxDots rows a_r
  // (a[j * na + r], j < m), dot[r * kTile + t] = a_r . k_t, in the same pass over k.
  void (*tri_sqnorm_dot)(const double* s, int lds, const double* a, int na, const double* k, int m,
                         double* sq, double* dot);
  // c[i + j * ldc] = alpha * sum_k x[i + k * ldx] * y[k * ysk + j * ysj] for i < m, j < n, added to
  // c with accumulate; with lower, only the entries i >= j (n == m). The fit's two large products:
  // Psi2 += K K' (y = x transposed, lower) and the gradient's S K (S symmetric, stored full).
  void (*gemm)(double* c, int ldc, const double* x, int ldx, const double* y, std::ptrdiff_t ysk, std::ptrdiff_t ysj,
               int m, int n, int kd, double alpha, bool accumulate, bool lower);
  // Vectorised exp for x <= 0, exactly 0 below -600 (no subnormals); relative error below 1e-14.
  void (*exp_nonpositive)(const double* x, std::size_t n, double* out);
  const char* isa;  // "avx2+fma" or "baseline"
};

// The implementation for this CPU (decided once, on first use).
const Kernels& kernels();
// Both implementations, for tests that compare them.
const Kernels& baseline_kernels();
const Kernels* avx2_kernels();  // nullptr when the CPU lacks AVX2 or FMA

}  // namespace commap::estimation::simd
