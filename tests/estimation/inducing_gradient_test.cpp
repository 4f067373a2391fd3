// The analytic gradient of the VFE bound with respect to the inducing pairs and the
// lengthscales, against central finite differences of the bound, and the fit's use of it.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <vector>

#include "estimation/comm_map.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

// The analytic gradient at (z, h) against central differences of the bound: in the pairs
// listed (every coordinate) and in the lengthscale(s): per group for ARD, the two groups' sum
// for kernels with one shared lengthscale.
void expect_gradient_matches_finite_differences(CommMap& map, const std::vector<LocationPair>& z,
                                                const Hyperparameters& h, std::initializer_list<int> pairs) {
  ASSERT_TRUE(map.set_model(z, h));
  CommMap::MatM4 grad;
  double gl[2];
  map.inducing_gradient(h, grad, gl);
  const double eps = 1e-4;
  auto bound_with = [&](int j, int c, double dz) {
    auto zz = z;
    auto& q = zz[static_cast<std::size_t>(j)];
    double* v[4] = {&q.src.x, &q.src.y, &q.dst.x, &q.dst.y};
    *v[c] += dz;
    EXPECT_TRUE(map.set_model(zz, h));
    return map.bound();
  };
  double max_abs = 0.0;
  for (int j = 0; j < static_cast<int>(z.size()); ++j)
    for (int c = 0; c < 4; ++c) max_abs = std::max(max_abs, std::abs(grad(j, c)));
  ASSERT_GT(max_abs, 1e-3);  // the pairs are not at a stationary point
  for (int j : pairs) {
    for (int c = 0; c < 4; ++c) {
      const double len = h.lengthscale[c < 2 ? 0 : 1];
      const double fd = (bound_with(j, c, eps) - bound_with(j, c, -eps)) / (2.0 * eps);
      // grad is per scaled coordinate zs = z / l.
      EXPECT_NEAR(grad(j, c) / len, fd, 1e-4 * max_abs + 1e-3 * std::abs(fd)) << j << " " << c;
    }
  }
  if (map.config().kernel == KernelKind::kArd) {
    for (int g = 0; g < 2; ++g) {
      Hyperparameters hp = h, hm = h;
      hp.lengthscale[g] *= std::exp(eps);
      hm.lengthscale[g] *= std::exp(-eps);
      const double fd = (map.bound_at(hp) - map.bound_at(hm)) / (2.0 * eps);
      EXPECT_NEAR(gl[g], fd, 1e-4 * std::abs(fd) + 1e-3) << g;
    }
  } else {
    Hyperparameters hp = h, hm = h;
    hp.lengthscale[0] = hp.lengthscale[1] = h.lengthscale[0] * std::exp(eps);
    hm.lengthscale[0] = hm.lengthscale[1] = h.lengthscale[0] * std::exp(-eps);
    const double fd = (map.bound_at(hp) - map.bound_at(hm)) / (2.0 * eps);
    EXPECT_NEAR(gl[0] + gl[1], fd, 1e-4 * std::abs(fd) + 1e-3);
  }
}

// 24 pairs on every eleventh reading, moved off the readings.
std::vector<LocationPair> pairs_near(const std::vector<Reading>& data) {
  std::vector<LocationPair> z;
  for (int j = 0; j < 24; ++j) z.push_back(data[static_cast<std::size_t>(j * 11)].pair);
  for (auto& q : z) { q.src.x += 0.7; q.dst.y -= 0.4; }
  return z;
}

std::unique_ptr<CommMap> map_of(const std::vector<Reading>& data, KernelKind kernel) {
  ModelConfig cfg;
  cfg.mean = MeanKind::kMapAware;
  cfg.kernel = kernel;
  cfg.inducing = 24;
  auto map = CommMap::create(cfg);
  for (const auto& r : data) map->add(r);
  return map;
}

TEST(InducingGradient, MatchesFiniteDifferencesOfTheBound) {
  test::SyntheticWorld w;
  const auto data = w.readings(300, 31);
  auto map = map_of(data, KernelKind::kArd);
  Hyperparameters h;
  h.lengthscale[0] = 9.0;
  h.lengthscale[1] = 13.0;
  h.signal_var = 30.0;
  h.noise_var = 5.0;
  h.beta[0] = -45.0; h.beta[1] = 2.2; h.beta[2] = 2.5;
  expect_gradient_matches_finite_differences(*map, pairs_near(data), h, {0, 5, 17, 23});
}

TEST(InducingGradient, MatchesFiniteDifferencesOfTheBoundWithTheReciprocalKernel) {
  test::SyntheticWorld w;
  const auto data = w.readings(300, 26);
  auto map = map_of(data, KernelKind::kReciprocal);
  auto z = pairs_near(data);
  // One pair near the reverse of another and one near its own reverse (src close to dst), where
  // K2's diagonal and off-diagonal terms matter most.
  z[3] = {{z[7].dst.x + 1.0, z[7].dst.y}, {z[7].src.x, z[7].src.y - 1.5}, 0};
  z[5].dst = {z[5].src.x + 2.0, z[5].src.y + 1.0};
  Hyperparameters h;
  h.lengthscale[0] = h.lengthscale[1] = 10.0;
  h.signal_var = 12.0;
  h.noise_var = 1.3;
  h.beta[0] = -41.0; h.beta[1] = 2.2; h.beta[2] = 3.0;
  expect_gradient_matches_finite_differences(*map, z, h, {0, 3, 5, 7, 23});
}

TEST(InducingGradient, StepsOnThePairsRaiseTheBoundWithinTheBudget) {
  test::SyntheticWorld w;
  const auto data = w.readings(600, 32);
  ModelConfig cfg;
  cfg.mean = MeanKind::kConstant;
  cfg.inducing = 32;
  cfg.inducing_steps = 0;
  auto base = CommMap::create(cfg);
  cfg.inducing_steps = 15;
  auto moved = CommMap::create(cfg);
  for (const auto& r : data) { base->add(r); moved->add(r); }
  const FitReport b = base->fit(EvaluationBudget(1000));
  const FitReport m = moved->fit(EvaluationBudget(1000));
  ASSERT_TRUE(b.fitted && m.fitted);
  EXPECT_GT(m.bound, b.bound + 1.0);
  EXPECT_LE(m.evaluations, b.evaluations + 30u);  // two passes a step
  // The budget caps the steps too, and the result stays at least as good as k-means alone.
  auto capped = CommMap::create(cfg);
  for (const auto& r : data) capped->add(r);
  const FitReport c = capped->fit(EvaluationBudget(b.evaluations + 6));
  EXPECT_LE(c.evaluations, b.evaluations + 6u);
  EXPECT_GE(c.bound, b.bound - 1e-9 * std::abs(b.bound));
  EXPECT_LE(c.bound, m.bound + 1e-9 * std::abs(m.bound));
}

}  // namespace
}  // namespace commap::estimation
