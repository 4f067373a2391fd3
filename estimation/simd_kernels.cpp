// Vector-extension bodies of the GP's inner loops, instantiated for the baseline ISA and for
// AVX2+FMA (see simd_kernels.hpp for why this is not Eigen).
#include "estimation/simd_kernels.hpp"

#include <cstdint>
#include <cstring>

// The vector helpers below are always inlined, so GCC's note that 32-byte vector arguments have
// a different ABI without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace commap::estimation::simd {
namespace {

typedef double v4d __attribute__((vector_size(32)));
typedef std::int64_t v4l __attribute__((vector_size(32)));

#define COMMAP_INLINE inline __attribute__((always_inline))

COMMAP_INLINE v4d load4(const double* p) { v4d v; std::memcpy(&v, p, sizeof v); return v; }
COMMAP_INLINE void store4(double* p, const v4d& v) { std::memcpy(p, &v, sizeof v); }
COMMAP_INLINE v4d splat(double x) { return v4d{x, x, x, x}; }

// exp(x) for x in [-600, 0], 0 below: x = n ln2 + r with |r| <= ln2 / 2, exp(r) by its degree-12 Taylor
// polynomial (Horner), 2^n built in the exponent bits. The rounding uses the 1.5 * 2^52 trick
// so no float-to-int vector conversion is needed (AVX2 has none for 64-bit integers).
COMMAP_INLINE v4d exp4(const v4d& x_in) {
  v4d x = x_in;
  const v4d lo = splat(-700.0);
  x = x < lo ? lo : x;
  const double kShift = 6755399441055744.0;  // 1.5 * 2^52
  v4d t = x * splat(1.4426950408889634) + splat(kShift);
  v4d n = t - splat(kShift);
  v4d r = x - n * splat(0.6931471803691238);   // ln2 high part
  r = r - n * splat(1.9082149292705877e-10);   // ln2 low part
  v4d p = splat(1.0 / 479001600.0);
  p = p * r + splat(1.0 / 39916800.0);
  p = p * r + splat(1.0 / 3628800.0);
  p = p * r + splat(1.0 / 362880.0);
  p = p * r + splat(1.0 / 40320.0);
  p = p * r + splat(1.0 / 5040.0);
  p = p * r + splat(1.0 / 720.0);
  p = p * r + splat(1.0 / 120.0);
  p = p * r + splat(1.0 / 24.0);
  p = p * r + splat(1.0 / 6.0);
  p = p * r + splat(0.5);
  p = p * r + splat(1.0);
  p = p * r + splat(1.0);
  v4l tb;
  std::memcpy(&tb, &t, sizeof tb);
  v4l shift_bits;
  const v4d shift = splat(kShift);
  std::memcpy(&shift_bits, &shift, sizeof shift_bits);
  v4l e = (tb - shift_bits + 1023) << 52;
  v4d scale;
  std::memcpy(&scale, &e, sizeof scale);
  // Below e^-600 (1e-261) the value is 0: kernel values that small change nothing, and the
  // products of the triangular solves would otherwise fall into subnormals, which cost a
  // hundred times more (a map with a short lengthscale predicted far from its data 50x slower).
  const v4d zero = splat(0.0);
  return x_in < splat(-600.0) ? zero : p * scale;
}

COMMAP_INLINE void exp_body(const double* x, std::size_t n, double* out) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) store4(out + i, exp4(load4(x + i)));
  if (i < n) {
    double buf[4] = {0, 0, 0, 0};
    for (std::size_t k = i; k < n; ++k) buf[k - i] = x[k];
    v4d v = exp4(load4(buf));
    for (std::size_t k = i; k < n; ++k) out[k] = v[k - i];
  }
}

COMMAP_INLINE void kernel_colmajor_body(const double* z, int ldz, int m, const double* const x[4],
                                        int nb, double* out, int ld) {
  const double* z0 = z;
  const double* z1 = z + ldz;
  const double* z2 = z + 2 * ldz;
  const double* z3 = z + 3 * ldz;
  for (int b = 0; b < nb; ++b) {
    const v4d x0 = splat(x[0][b]), x1 = splat(x[1][b]), x2 = splat(x[2][b]), x3 = splat(x[3][b]);
    double* o = out + static_cast<std::ptrdiff_t>(b) * ld;
    int j = 0;
    for (; j + 4 <= m; j += 4) {
      v4d d0 = load4(z0 + j) - x0, d1 = load4(z1 + j) - x1, d2 = load4(z2 + j) - x2, d3 = load4(z3 + j) - x3;
      v4d s = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
      store4(o + j, exp4(splat(-0.5) * s));
    }
    for (; j < m; ++j) {
      double d0 = z0[j] - x[0][b], d1 = z1[j] - x[1][b], d2 = z2[j] - x[2][b], d3 = z3[j] - x[3][b];
      v4d s = splat(-0.5 * (d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3));
      o[j] = exp4(s)[0];
    }
  }
}

// Tile layout for predictions; with kReciprocal the mean of the RBF at x and at its swap (x2,
// x3, x0, x1), both exponentials in one pass over z (no second tile to store and average).
template <bool kReciprocal>
COMMAP_INLINE void kernel_tile_body(const double* z, int ldz, int m, const double* const x[4], double* out) {
  v4d xs[4][kTile / 4];
  for (int c = 0; c < 4; ++c)
    for (int q = 0; q < kTile / 4; ++q) xs[c][q] = load4(x[c] + 4 * q);
  for (int j = 0; j < m; ++j) {
    const v4d a0 = splat(z[j]), a1 = splat(z[j + ldz]), a2 = splat(z[j + 2 * ldz]), a3 = splat(z[j + 3 * ldz]);
    for (int q = 0; q < kTile / 4; ++q) {
      v4d d0 = a0 - xs[0][q], d1 = a1 - xs[1][q], d2 = a2 - xs[2][q], d3 = a3 - xs[3][q];
      const v4d s = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
      v4d k = exp4(splat(-0.5) * s);
      if constexpr (kReciprocal) {
        d0 = a0 - xs[2][q]; d1 = a1 - xs[3][q]; d2 = a2 - xs[0][q]; d3 = a3 - xs[1][q];
        const v4d w = d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3;
        k = splat(0.5) * (k + exp4(splat(-0.5) * w));
      }
      store4(out + j * kTile + 4 * q, k);
    }
  }
}

// Two rows of s at a time, so each load of k feeds eight multiply-adds (the loop is otherwise
// bound by loads, not arithmetic).
COMMAP_INLINE void tri_sqnorm_dot_body(const double* s, int lds, const double* a, int na, const double* k, int m,
                                       double* sq, double* dot) {
  static_assert(kTile == 16, "the accumulators below hold one tile of 16 pairs");
  v4d acc0{}, acc1{}, acc2{}, acc3{};
  v4d dt[kMaxDots][4] = {};
  int i = 0;
  for (; i + 1 < m; i += 2) {
    const double* s0 = s + static_cast<std::ptrdiff_t>(i) * lds;
    const double* s1 = s0 + lds;
    const double* ki = k + i * kTile;
    const v4d d = splat(s0[i]);
    v4d c0 = d * load4(ki), c1 = d * load4(ki + 4), c2 = d * load4(ki + 8), c3 = d * load4(ki + 12);
    v4d e0{}, e1{}, e2{}, e3{};
    for (int j = i + 1; j < m; ++j) {
      const v4d u = splat(s0[j]), w = splat(s1[j]);
      const double* kj = k + j * kTile;
      const v4d k0 = load4(kj), k1 = load4(kj + 4), k2 = load4(kj + 8), k3 = load4(kj + 12);
      c0 += u * k0; c1 += u * k1; c2 += u * k2; c3 += u * k3;
      e0 += w * k0; e1 += w * k1; e2 += w * k2; e3 += w * k3;
    }
    acc0 += c0 * c0 + e0 * e0; acc1 += c1 * c1 + e1 * e1;
    acc2 += c2 * c2 + e2 * e2; acc3 += c3 * c3 + e3 * e3;
    const double* ki1 = ki + kTile;
    const v4d ka[4] = {load4(ki), load4(ki + 4), load4(ki + 8), load4(ki + 12)};
    const v4d kb[4] = {load4(ki1), load4(ki1 + 4), load4(ki1 + 8), load4(ki1 + 12)};
    for (int r = 0; r < na; ++r) {
      const v4d a0 = splat(a[i * na + r]), a1 = splat(a[(i + 1) * na + r]);
      for (int q = 0; q < 4; ++q) dt[r][q] += a0 * ka[q] + a1 * kb[q];
    }
  }
  if (i < m) {  // odd m: the last row has only its diagonal
    const double* ki = k + i * kTile;
    const v4d d = splat(s[static_cast<std::ptrdiff_t>(i) * lds + i]);
    const v4d c0 = d * load4(ki), c1 = d * load4(ki + 4), c2 = d * load4(ki + 8), c3 = d * load4(ki + 12);
    acc0 += c0 * c0; acc1 += c1 * c1; acc2 += c2 * c2; acc3 += c3 * c3;
    for (int r = 0; r < na; ++r) {
      const v4d ai = splat(a[i * na + r]);
      for (int q = 0; q < 4; ++q) dt[r][q] += ai * load4(ki + 4 * q);
    }
  }
  store4(sq, acc0); store4(sq + 4, acc1); store4(sq + 8, acc2); store4(sq + 12, acc3);
  for (int r = 0; r < na; ++r)
    for (int q = 0; q < 4; ++q) store4(dot + r * kTile + 4 * q, dt[r][q]);
}

// c[i + j ldc] (+)= alpha sum_k x[i + k ldx] y[k ysk + j ysj]: register tiles of 8 rows x 4
// columns (8 accumulators, two loads of x and four broadcasts of y per step of k), rows outer so
// a tile's rows of x stay in L1 while y streams. `lower`: only entries i >= j (n == m, a
// symmetric rank-kd update when y is x transposed). Edges (m or n not a multiple of the tile)
// in plain loops over the same order of k.
COMMAP_INLINE void gemm_body(double* c, int ldc, const double* x, int ldx, const double* y, std::ptrdiff_t ysk,
                             std::ptrdiff_t ysj, int m, int n, int kd, double alpha, bool accumulate, bool lower) {
  auto put = [&](int i, int j, double v) {
    double& o = c[i + static_cast<std::ptrdiff_t>(j) * ldc];
    o = accumulate ? o + alpha * v : alpha * v;
  };
  for (int i0 = 0; i0 < m; i0 += 8) {
    const int ni = m - i0 < 8 ? m - i0 : 8;
    const int jend = lower ? (i0 + ni < n ? i0 + ni : n) : n;
    for (int j0 = 0; j0 < jend; j0 += 4) {
      const int nj = jend - j0 < 4 ? jend - j0 : 4;
      if (ni == 8 && nj == 4) {
        v4d a00{}, a01{}, a02{}, a03{}, a10{}, a11{}, a12{}, a13{};
        const double* xk = x + i0;
        const double* yk = y + j0 * ysj;
        for (int k = 0; k < kd; ++k, xk += ldx, yk += ysk) {
          const v4d x0 = load4(xk), x1 = load4(xk + 4);
          const v4d y0 = splat(yk[0]), y1 = splat(yk[ysj]), y2 = splat(yk[2 * ysj]), y3 = splat(yk[3 * ysj]);
          a00 += x0 * y0; a10 += x1 * y0;
          a01 += x0 * y1; a11 += x1 * y1;
          a02 += x0 * y2; a12 += x1 * y2;
          a03 += x0 * y3; a13 += x1 * y3;
        }
        const v4d acc[2][4] = {{a00, a01, a02, a03}, {a10, a11, a12, a13}};
        const bool whole = !lower || i0 >= j0 + 3;
        for (int jj = 0; jj < 4; ++jj) {
          for (int h = 0; h < 2; ++h) {
            const int ib = i0 + 4 * h;
            double* o = c + ib + static_cast<std::ptrdiff_t>(j0 + jj) * ldc;
            if (whole) {
              store4(o, accumulate ? load4(o) + splat(alpha) * acc[h][jj] : splat(alpha) * acc[h][jj]);
            } else {
              for (int r = 0; r < 4; ++r)
                if (ib + r >= j0 + jj) put(ib + r, j0 + jj, acc[h][jj][r]);
            }
          }
        }
      } else {
        for (int jj = 0; jj < nj; ++jj) {
          for (int r = 0; r < ni; ++r) {
            const int i = i0 + r, j = j0 + jj;
            if (lower && i < j) continue;
            double s = 0.0;
            for (int k = 0; k < kd; ++k) s += x[i + static_cast<std::ptrdiff_t>(k) * ldx] * y[k * ysk + j * ysj];
            put(i, j, s);
          }
        }
      }
    }
  }
}

// ---- baseline ISA ----
void exp_base(const double* x, std::size_t n, double* out) { exp_body(x, n, out); }
void kcol_base(const double* z, int ldz, int m, const double* const x[4], int nb, double* out, int ld) {
  kernel_colmajor_body(z, ldz, m, x, nb, out, ld);
}
void ktile_base(const double* z, int ldz, int m, const double* const x[4], double* out) {
  kernel_tile_body<false>(z, ldz, m, x, out);
}
void ktile_rec_base(const double* z, int ldz, int m, const double* const x[4], double* out) {
  kernel_tile_body<true>(z, ldz, m, x, out);
}
void tri_base(const double* s, int lds, const double* a, int na, const double* k, int m, double* sq, double* dot) {
  tri_sqnorm_dot_body(s, lds, a, na, k, m, sq, dot);
}
void gemm_base(double* c, int ldc, const double* x, int ldx, const double* y, std::ptrdiff_t ysk, std::ptrdiff_t ysj,
               int m, int n, int kd, double alpha, bool accumulate, bool lower) {
  gemm_body(c, ldc, x, ldx, y, ysk, ysj, m, n, kd, alpha, accumulate, lower);
}

// ---- AVX2 + FMA ----
#define COMMAP_AVX2 __attribute__((target("avx2,fma")))
COMMAP_AVX2 void exp_avx2(const double* x, std::size_t n, double* out) { exp_body(x, n, out); }
COMMAP_AVX2 void kcol_avx2(const double* z, int ldz, int m, const double* const x[4], int nb, double* out, int ld) {
  kernel_colmajor_body(z, ldz, m, x, nb, out, ld);
}
COMMAP_AVX2 void ktile_avx2(const double* z, int ldz, int m, const double* const x[4], double* out) {
  kernel_tile_body<false>(z, ldz, m, x, out);
}
COMMAP_AVX2 void ktile_rec_avx2(const double* z, int ldz, int m, const double* const x[4], double* out) {
  kernel_tile_body<true>(z, ldz, m, x, out);
}
COMMAP_AVX2 void tri_avx2(const double* s, int lds, const double* a, int na, const double* k, int m, double* sq,
                          double* dot) {
  tri_sqnorm_dot_body(s, lds, a, na, k, m, sq, dot);
}
COMMAP_AVX2 void gemm_avx2(double* c, int ldc, const double* x, int ldx, const double* y, std::ptrdiff_t ysk,
                           std::ptrdiff_t ysj, int m, int n, int kd, double alpha, bool accumulate, bool lower) {
  gemm_body(c, ldc, x, ldx, y, ysk, ysj, m, n, kd, alpha, accumulate, lower);
}

const Kernels kBaseline{kcol_base, ktile_base, ktile_rec_base, tri_base, gemm_base, exp_base, "baseline"};
const Kernels kAvx2{kcol_avx2, ktile_avx2, ktile_rec_avx2, tri_avx2, gemm_avx2, exp_avx2, "avx2+fma"};

bool cpu_has_avx2_fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

}  // namespace

const Kernels& baseline_kernels() { return kBaseline; }
const Kernels* avx2_kernels() {
  static const bool has = cpu_has_avx2_fma();
  return has ? &kAvx2 : nullptr;
}
const Kernels& kernels() {
  static const Kernels* chosen = avx2_kernels() != nullptr ? avx2_kernels() : &kBaseline;
  return *chosen;
}

}  // namespace commap::estimation::simd
