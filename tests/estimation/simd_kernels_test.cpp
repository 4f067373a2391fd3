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
  std::vector<double> s(static_cast<std::size_t>(m * m)), a(static_cast<std::size_t>(m));
  for (double& v : s) v = u(rng);
  for (double& v : a) v = u(rng);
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
    double sq[kTile], dt[kTile];
    k->tri_sqnorm_dot(s.data(), m, a.data(), tile.data(), m, sq, dt);
    for (int t = 0; t < kTile; ++t) {
      double ref_sq = 0.0, ref_dot = 0.0;
      for (int i = 0; i < m; ++i) {
        double v = 0.0;
        for (int j = i; j < m; ++j) v += s[static_cast<std::size_t>(i * m + j)] * kref(j, t);
        ref_sq += v * v;
        ref_dot += a[static_cast<std::size_t>(i)] * kref(i, t);
      }
      EXPECT_NEAR(sq[t], ref_sq, 1e-10 * (1.0 + ref_sq)) << k->isa;
      EXPECT_NEAR(dt[t], ref_dot, 1e-12 * (1.0 + std::abs(ref_dot))) << k->isa;
    }
  }
}

}  // namespace
}  // namespace commap::estimation::simd
