// The GP's inner loops (RBF kernel blocks and the batched variance quadratic form), written once
// with GCC/Clang vector extensions and compiled twice: for the baseline x86-64 ISA and for
// AVX2+FMA, chosen once at start-up from the CPU's flags. No Eigen inside, so the two builds
// share no inline code (no ODR hazard), and the library still runs on CPUs without AVX2.
#pragma once

#include <cstddef>

namespace commap::estimation::simd {

// Pairs per tile in the batched prediction path.
inline constexpr int kTile = 16;

struct Kernels {
  // out[j + b * ld] = exp(-0.5 * |z_j - x_b|^2) for j < m, b < nb. z: m x 4, column-major with
  // leading dimension ldz (coordinates already divided by their lengthscales); x: 4 arrays of nb
  // scaled coordinates (x0, x1, x2, x3).
  void (*kernel_colmajor)(const double* z, int ldz, int m, const double* const x[4], int nb,
                          double* out, int ld);
  // Tile layout for predictions: out[j * kTile + t] = exp(-0.5 * |z_j - x_t|^2), t < kTile.
  void (*kernel_tile)(const double* z, int ldz, int m, const double* const x[4], double* out);
  // For one tile k (m x kTile, layout as above) and an upper-triangular m x m matrix s stored
  // row-major with leading dimension lds: sq[t] = |s k_t|^2 and dot[t] = a . k_t.
  void (*tri_sqnorm_dot)(const double* s, int lds, const double* a, const double* k, int m,
                         double* sq, double* dot);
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
