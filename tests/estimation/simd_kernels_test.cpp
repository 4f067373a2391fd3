// The vectorised exp and kernels against std::exp and the direct formulas, on both ISAs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "estimation/simd_kernels.hpp"

namespace commap::estimation::simd {
namespace {

std::vector<const Kernels*> all_kernels() {
  std::vector<const Kernels*> v{&baseline_kernels()};
  if (avx2_kernels() != nullptr) v.push_back(avx2_kernels());
  return v;
}

TEST(SimdKernels, ExpIsAccurateOverTheKernelRange) {
  std::vector<double> x, out;
  for (double v = -700.0; v <= 0.0; v += 0.0137) x.push_back(v);
  x.push_back(0.0);
  x.push_back(-1e-300);
  out.resize(x.size());
  for (const Kernels* k : all_kernels()) {
    k->exp_nonpositive(x.data(), x.size(), out.data());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double ref = std::exp(x[i]);
      // Below e^-600 it is exactly 0 (no subnormal products downstream).
      if (x[i] < -600.0) ASSERT_EQ(out[i], 0.0) << k->isa << " x=" << x[i];
      else ASSERT_NEAR(out[i], ref, 2e-14 * ref) << k->isa << " x=" << x[i];
    }
  }
  for (const Kernels* k : all_kernels()) {
    double below[4] = {-1e4, -600.5, -650.0, -1e300}, r[4] = {1, 1, 1, 1};
    k->exp_nonpositive(below, 4, r);
    for (double v : r) EXPECT_EQ(v, 0.0) << k->isa;
  }
}

TEST(SimdKernels, KernelLayoutsAndTriangularProductMatchDirectFormulas) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const int m = 37;  // not a multiple of the vector width
  std::vector<double> z(static_cast<std::size_t>(m) * 4);
  for (double& v : z) v = u(rng);
  std::vector<double> xv[4];
  for (auto& c : xv) { c.resize(kTile); for (double& v : c) v = u(rng); }
  const double* xs[4] = {xv[0].data(), xv[1].data(), xv[2].data(), xv[3].data()};
  std::vector<double> s(static_cast<std::size_t>(m * m));
  for (double& v : s) v = u(rng);
  auto kref = [&](int j, int t) {
    double d = 0.0;
    for (int c = 0; c < 4; ++c) { const double e = z[static_cast<std::size_t>(j + c * m)] - xv[c][t]; d += e * e; }
    return std::exp(-0.5 * d);
  };
  for (const Kernels* k : all_kernels()) {
    std::vector<double> col(static_cast<std::size_t>(m * kTile)), tile(static_cast<std::size_t>(m * kTile));
    k->kernel_colmajor(z.data(), m, m, xs, kTile, col.data(), m);
    k->kernel_tile(z.data(), m, m, xs, tile.data());
    for (int t = 0; t < kTile; ++t)
      for (int j = 0; j < m; ++j) {
        ASSERT_NEAR(col[static_cast<std::size_t>(j + t * m)], kref(j, t), 1e-14) << k->isa;
        ASSERT_NEAR(tile[static_cast<std::size_t>(j * kTile + t)], kref(j, t), 1e-14) << k->isa;
      }
    // The reciprocal tile: the mean of the RBF at x and at its swap (x2, x3, x0, x1).
    std::vector<double> rec(static_cast<std::size_t>(m * kTile));
    k->kernel_tile_reciprocal(z.data(), m, m, xs, rec.data());
    for (int t = 0; t < kTile; ++t)
      for (int j = 0; j < m; ++j) {
        double d = 0.0;
        const int sw[4] = {2, 3, 0, 1};
        for (int c = 0; c < 4; ++c) { const double e = z[static_cast<std::size_t>(j + c * m)] - xv[sw[c]][t]; d += e * e; }
        ASSERT_NEAR(rec[static_cast<std::size_t>(j * kTile + t)], 0.5 * (kref(j, t) + std::exp(-0.5 * d)), 1e-14) << k->isa;
      }
    // The norm and 1 to kMaxDots dot products in one pass (a[j * na + r]: row r).
    for (int na = 1; na <= kMaxDots; ++na) {
      std::vector<double> ad(static_cast<std::size_t>(m * na));
      for (double& v : ad) v = u(rng);
      double sq[kTile], dt[kMaxDots * kTile];
      k->tri_sqnorm_dot(s.data(), m, ad.data(), na, tile.data(), m, sq, dt);
      for (int t = 0; t < kTile; ++t) {
        double ref_sq = 0.0;
        for (int i = 0; i < m; ++i) {
          double v = 0.0;
          for (int j = i; j < m; ++j) v += s[static_cast<std::size_t>(i * m + j)] * kref(j, t);
          ref_sq += v * v;
        }
        EXPECT_NEAR(sq[t], ref_sq, 1e-10 * (1.0 + ref_sq)) << k->isa;
        for (int r = 0; r < na; ++r) {
          double ref_dot = 0.0;
          for (int i = 0; i < m; ++i) ref_dot += ad[static_cast<std::size_t>(i * na + r)] * kref(i, t);
          EXPECT_NEAR(dt[r * kTile + t], ref_dot, 1e-12 * (1.0 + std::abs(ref_dot))) << k->isa << " na=" << na << " r=" << r;
        }
      }
    }
  }
}

// The fit's block product, general and lower (a symmetric rank-k update), overwriting and
// accumulating, at sizes that are and are not multiples of its 8 x 4 register tile, with leading
// dimensions beyond the rows: every entry against the direct sum, and the upper triangle of a
// lower update untouched.
TEST(SimdKernels, BlockProductMatchesTheDirectSum) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int sizes[][3] = {{8, 4, 5}, {16, 16, 128}, {37, 21, 13}, {1, 1, 1}, {128, 128, 128}, {3, 9, 2}, {0, 4, 3}};
  for (const Kernels* k : all_kernels()) {
    for (const auto& sz : sizes) {
      const int m = sz[0], n = sz[1], kd = sz[2];
      const int ldx = m + 3, ldc = m + 5, ldy = kd + 2;
      std::vector<double> x(static_cast<std::size_t>(ldx * kd)), y(static_cast<std::size_t>(ldy * n));
      for (double& v : x) v = u(rng);
      for (double& v : y) v = u(rng);
      for (const bool acc : {false, true}) {
        std::vector<double> c(static_cast<std::size_t>(ldc * n)), c0;
        for (double& v : c) v = u(rng);
        c0 = c;
        // y(k, j) = y[k + j ldy]: column-major k x n.
        k->gemm(c.data(), ldc, x.data(), ldx, y.data(), 1, ldy, m, n, kd, 1.5, acc, false);
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < m; ++i) {
            double s = 0.0;
            for (int q = 0; q < kd; ++q) s += x[static_cast<std::size_t>(i + q * ldx)] * y[static_cast<std::size_t>(q + j * ldy)];
            const double want = (acc ? c0[static_cast<std::size_t>(i + j * ldc)] : 0.0) + 1.5 * s;
            ASSERT_NEAR(c[static_cast<std::size_t>(i + j * ldc)], want, 1e-12 * (1.0 + std::abs(want)))
                << k->isa << " m=" << m << " n=" << n << " kd=" << kd << " (" << i << ", " << j << ")";
          }
        // Lower: c += x x' over the lower triangle (y is x read transposed).
        std::vector<double> g(static_cast<std::size_t>(ldc * m));
        for (double& v : g) v = u(rng);
        const std::vector<double> g0 = g;
        k->gemm(g.data(), ldc, x.data(), ldx, x.data(), ldx, 1, m, m, kd, 1.0, acc, true);
        for (int j = 0; j < m; ++j)
          for (int i = 0; i < m; ++i) {
            const std::size_t at = static_cast<std::size_t>(i + j * ldc);
            if (i < j) { ASSERT_EQ(g[at], g0[at]) << k->isa << " upper (" << i << ", " << j << ") written"; continue; }
            double s = 0.0;
            for (int q = 0; q < kd; ++q) s += x[static_cast<std::size_t>(i + q * ldx)] * x[static_cast<std::size_t>(j + q * ldx)];
            const double want = (acc ? g0[at] : 0.0) + s;
            ASSERT_NEAR(g[at], want, 1e-12 * (1.0 + std::abs(want))) << k->isa << " lower m=" << m << " (" << i << ", " << j << ")";
          }
      }
    }
  }
}

}  // namespace
}  // namespace commap::estimation::simd
