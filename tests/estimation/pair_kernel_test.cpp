// The pair kernels: one shared lengthscale where the kernel needs it (checked at construction),
// and K_uf, K_uu and the diagonal agreeing with each other and with the definition.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "estimation/comm_map.hpp"
#include "estimation/pair_kernel.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

TEST(PairKernelDeathTest, KernelsWithOneLengthscaleRefuseTwo) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(PairKernel(KernelKind::kReciprocal, 10.0, 12.0), "one shared lengthscale");
  EXPECT_DEATH(PairKernel(KernelKind::kIsotropic, 10.0, 12.0), "one shared lengthscale");
}

TEST(PairKernel, ArdTakesTwoLengthscalesAndTheOthersOne) {
  const PairKernel ard(KernelKind::kArd, 10.0, 12.0);
  EXPECT_DOUBLE_EQ(ard.inverse_lengthscale(0), 0.1);
  EXPECT_DOUBLE_EQ(ard.inverse_lengthscale(1), 1.0 / 12.0);
  const PairKernel rec(KernelKind::kReciprocal, 8.0, 8.0);
  EXPECT_TRUE(rec.reciprocal());
  EXPECT_EQ(rec.inverse_lengthscale(0), rec.inverse_lengthscale(1));
}

TEST(PairKernel, CommMapKeepsOneLengthscaleForTheReciprocalKernel) {
  test::SyntheticWorld w;
  const auto data = w.readings(80, 5);
  ModelConfig cfg;
  cfg.kernel = KernelKind::kReciprocal;
  auto map = CommMap::create(cfg);
  for (const auto& r : data) map->add(r);
  Hyperparameters h = test::test_hyper();
  h.lengthscale[0] = 9.0;
  h.lengthscale[1] = 14.0;
  ASSERT_TRUE(map->set_model(test::pairs_of(data, 12), h));
  EXPECT_EQ(map->hyper().lengthscale[0], 9.0);
  EXPECT_EQ(map->hyper().lengthscale[1], 9.0);
  ASSERT_TRUE(map->fit(EvaluationBudget(12)).fitted);
  EXPECT_EQ(map->hyper().lengthscale[0], map->hyper().lengthscale[1]);
}

// k_r(x, x') = (rbf(x, x') + rbf(x, swap x')) / 2, against the direct formula, for K_uf, K_uu
// and the diagonal.
TEST(PairKernel, CrossGramAndDiagonalMatchTheDefinition) {
  for (const KernelKind kind : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
    const PairKernel k(kind, 7.0, 7.0);
    const std::vector<LocationPair> pairs = {{{1, 2}, {9, 4}, 0}, {{9, 4}, {1, 2}, 0}, {{3, 3}, {3.5, 2}, 0}};
    MatZ z(4, 3);
    for (int j = 0; j < 3; ++j) {
      const auto& q = pairs[static_cast<std::size_t>(j)];
      z(0, j) = q.src.x; z(1, j) = q.src.y; z(2, j) = q.dst.x; z(3, j) = q.dst.y;
    }
    MatM4 zs;
    k.scale(z, zs);
    MatMM gram, scratch;
    k.gram(zs, gram, scratch);
    CrossBlock cross;
    const Coords xs = {zs.col(0).data(), zs.col(1).data(), zs.col(2).data(), zs.col(3).data()};
    k.cross(zs, xs, 3, cross);
    auto rbf = [](const double* a, const double* b) {
      double d2 = 0.0;
      for (int c = 0; c < 4; ++c) d2 += (a[c] - b[c]) * (a[c] - b[c]);
      return std::exp(-0.5 * d2);
    };
    for (int i = 0; i < 3; ++i) {
      const double xi[4] = {zs(i, 0), zs(i, 1), zs(i, 2), zs(i, 3)};
      const double xi_swapped[4] = {xi[2], xi[3], xi[0], xi[1]};
      for (int j = 0; j < 3; ++j) {
        const double zj[4] = {zs(j, 0), zs(j, 1), zs(j, 2), zs(j, 3)};
        const double want = kind == KernelKind::kReciprocal ? 0.5 * (rbf(zj, xi) + rbf(zj, xi_swapped)) : rbf(zj, xi);
        EXPECT_NEAR(cross.k(j, i), want, 1e-13) << to_string(kind) << " " << i << " " << j;
        EXPECT_NEAR(gram(j, i), want, 1e-13);
      }
      EXPECT_NEAR(k.diag(xi), gram(i, i), 1e-13);
    }
    // Under the reciprocal kernel a pair and its reverse are the same point.
    if (kind == KernelKind::kReciprocal) {
      EXPECT_NEAR(gram(0, 1), gram(0, 0), 1e-13);
    }
    MatZ back;
    k.unscale(zs, back);
    EXPECT_LT((back - z).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
}  // namespace commap::estimation
