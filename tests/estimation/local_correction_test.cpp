// The local exact correction (estimation/local_correction.*): calibration on data drawn from the
// model's own prior (a long-lengthscale field the sparse map resolves plus a short-lengthscale
// one it cannot, plus reading noise), that it beats the sparse map alone there, that it keeps the
// reciprocal symmetry, and its leave-one-out choice of lengthscale.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <random>
#include <vector>

#include "estimation/comm_map.hpp"

namespace commap::estimation {
namespace {

// Unit-variance kernels of the prior: the reciprocal RBF (the sparse map's kernel) and its
// form normalised to a constant variance (the local correction's).
double rbf(const LocationPair& a, const LocationPair& b, double l, bool swap) {
  const Vec2 bs = swap ? b.dst : b.src, bd = swap ? b.src : b.dst;
  const double d2 = (a.src.x - bs.x) * (a.src.x - bs.x) + (a.src.y - bs.y) * (a.src.y - bs.y) +
                    (a.dst.x - bd.x) * (a.dst.x - bd.x) + (a.dst.y - bd.y) * (a.dst.y - bd.y);
  return std::exp(-0.5 * d2 / (l * l));
}
double reciprocal(const LocationPair& a, const LocationPair& b, double l) {
  return 0.5 * (rbf(a, b, l, false) + rbf(a, b, l, true));
}
double normalised(const LocationPair& a, const LocationPair& b, double l) {
  return reciprocal(a, b, l) / std::sqrt(reciprocal(a, a, l) * reciprocal(b, b, l));
}

// The prior's draw: mean -60 dBm, a 9 dB^2 field over 8 m, a 9 dB^2 field over 2.5 m, noise
// 1 dB; readings on pairs in a 16 m x 8 m room (dense enough in 4-D for neighbours within the
// short lengthscale), test pairs in the same room.
struct PriorDraw {
  static constexpr double kLong = 8.0, kShort = 2.5, kVar = 9.0, kNoiseSd = 1.0;
  std::vector<Reading> readings;
  std::vector<LocationPair> test;
  std::vector<double> truth;
  PriorDraw(int n_train, int n_test, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> ux(0.0, 16.0), uy(0.0, 8.0);
    std::normal_distribution<double> g(0.0, 1.0);
    const int n = n_train + n_test;
    std::vector<LocationPair> x(static_cast<std::size_t>(n));
    for (auto& p : x) p = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 0};
    Eigen::MatrixXd k(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        const auto& a = x[static_cast<std::size_t>(i)];
        const auto& b = x[static_cast<std::size_t>(j)];
        k(i, j) = k(j, i) = kVar * reciprocal(a, b, kLong) + kVar * normalised(a, b, kShort) + (i == j ? 1e-8 : 0.0);
      }
    Eigen::LLT<Eigen::MatrixXd> llt(k);
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i) z(i) = g(rng);
    const Eigen::VectorXd f = (llt.matrixL() * z).array() - 60.0;
    for (int i = 0; i < n; ++i) {
      const auto& p = x[static_cast<std::size_t>(i)];
      if (i < n_train) {
        readings.push_back({p, f(i) + kNoiseSd * g(rng), 1, static_cast<std::uint32_t>(i)});
      } else {
        test.push_back(p);
        truth.push_back(f(i));
      }
    }
  }
};

// A draw whose short structure is far below the readings' spacing: the long field as above plus
// a white latent field (iid per pair, the limit of a lengthscale shorter than any neighbour
// distance; a pair and its reverse share it) of 9 dB^2, and reading noise. Each training pair is
// read `repeats` times (repeated polls of one place) with fresh noise.
struct WhiteDraw {
  static constexpr double kLong = 8.0, kVar = 9.0, kWhiteVar = 9.0;
  std::vector<Reading> readings;
  std::vector<LocationPair> test;
  std::vector<double> truth;
  WhiteDraw(int n_train, int repeats, int n_test, double noise_sd, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> ux(0.0, 16.0), uy(0.0, 8.0);
    std::normal_distribution<double> g(0.0, 1.0);
    const int n = n_train + n_test;
    std::vector<LocationPair> x(static_cast<std::size_t>(n));
    for (auto& p : x) p = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 0};
    Eigen::MatrixXd k(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j)
        k(i, j) = k(j, i) = kVar * reciprocal(x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(j)], kLong) +
                            (i == j ? 1e-8 : 0.0);
    Eigen::LLT<Eigen::MatrixXd> llt(k);
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i) z(i) = g(rng);
    Eigen::VectorXd f = (llt.matrixL() * z).array() - 60.0;
    for (int i = 0; i < n; ++i) f(i) += std::sqrt(kWhiteVar) * g(rng);
    std::uint32_t seq = 0;
    for (int i = 0; i < n; ++i) {
      const auto& p = x[static_cast<std::size_t>(i)];
      if (i < n_train) {
        for (int r = 0; r < repeats; ++r) readings.push_back({p, f(i) + noise_sd * g(rng), 1, seq++});
      } else {
        test.push_back(p);
        truth.push_back(f(i));
      }
    }
  }
};

struct Score {
  double rmse = 0.0, cover95 = 0.0;
};
template <class Draw>
Score score(const CommMap& map, const Draw& d) {
  Score s;
  for (std::size_t i = 0; i < d.test.size(); ++i) {
    const Prediction p = map.predict(d.test[i]);
    const double e = p.mean_dbm - d.truth[i];
    s.rmse += e * e;
    s.cover95 += std::abs(e) <= 1.96 * std::sqrt(p.latent_var) ? 1.0 : 0.0;
  }
  s.rmse = std::sqrt(s.rmse / static_cast<double>(d.test.size()));
  s.cover95 /= static_cast<double>(d.test.size());
  return s;
}

template <class Draw>
std::unique_ptr<CommMap> fitted(const Draw& d, bool local) {
  ModelConfig cfg;
  cfg.mean = MeanKind::kConstant;
  cfg.inducing = 64;
  cfg.local_correction = local;
  auto map = CommMap::create(cfg);
  for (const Reading& r : d.readings) EXPECT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  EXPECT_TRUE(map->fit(EvaluationBudget(60)).fitted);
  return map;
}

const PriorDraw& draw() {
  static const PriorDraw d(1200, 600, 7);
  return d;
}

TEST(LocalCorrection, NinetyFivePercentIntervalCoversTheTruthOfThePriorsDraw) {
  const auto map = fitted(draw(), true);
  ASSERT_TRUE(map->local_correction().ready());
  const Score s = score(*map, draw());
  // 600 test pairs: the binomial sd of a 95 % coverage is 0.9 %; three of them either side.
  EXPECT_GE(s.cover95, 0.95 - 3 * 0.0089) << "rmse " << s.rmse;
  EXPECT_LE(s.cover95, 0.95 + 3 * 0.0089) << "rmse " << s.rmse;
}

// The figure this part exists for: the sparse map alone calls the short field noise, covers far
// less than 95 % and has a larger error; the correction recovers part of the short field.
TEST(LocalCorrection, BeatsTheSparseMapAloneInErrorAndCoverage) {
  const auto sparse = fitted(draw(), false);
  const auto local = fitted(draw(), true);
  EXPECT_FALSE(sparse->local_correction().ready());
  const Score a = score(*sparse, draw()), b = score(*local, draw());
  EXPECT_LT(b.rmse, 0.95 * a.rmse) << "sparse " << a.rmse << " local " << b.rmse;
  EXPECT_GT(b.cover95, a.cover95 + 0.1) << "sparse " << a.cover95 << " local " << b.cover95;
}

TEST(LocalCorrection, LeaveOneOutFindsTheShortLengthscale) {
  const auto map = fitted(draw(), true);
  const LocalHyper& h = map->local_correction().hyper();
  // The grid's neighbours of the true 2.5 m; the signal variance near the short field's 9 dB^2.
  EXPECT_GE(h.lengthscale, 1.6);
  EXPECT_LE(h.lengthscale, 4.0);
  EXPECT_GT(h.signal_var, 9.0 / 3.0);
  EXPECT_LT(h.signal_var, 9.0 * 3.0);
}

TEST(LocalCorrection, KeepsTheReciprocalSymmetry) {
  const auto map = fitted(draw(), true);
  for (std::size_t i = 0; i < 50; ++i) {
    const LocationPair q = draw().test[i];
    const LocationPair r{q.dst, q.src, q.walls};
    const Prediction a = map->predict(q), b = map->predict(r);
    EXPECT_NEAR(a.mean_dbm, b.mean_dbm, 1e-9);
    EXPECT_NEAR(a.latent_var, b.latent_var, 1e-9);
  }
}

TEST(LocalCorrection, FarFromEveryReadingAddsItsPriorVariance) {
  const auto map = fitted(draw(), true);
  const LocationPair far{{500.0, 500.0}, {520.0, 500.0}, 0};
  double m = 1.0, v = 0.0;
  map->local_correction().predict(far, m, v);
  EXPECT_EQ(m, 0.0);
  const LocalHyper& h = map->local_correction().hyper();
  EXPECT_DOUBLE_EQ(v, h.signal_var + h.unresolved_var);
}

// The prior's draw has 1 dB noise, below the 2 dB reading-noise prior, and no repeats: nothing
// is unresolved, the noise is the leave-one-out's.
TEST(LocalCorrection, NoiseBelowTheReadingNoisePriorLeavesNothingUnresolved) {
  const auto map = fitted(draw(), true);
  const LocalHyper& h = map->local_correction().hyper();
  EXPECT_LT(h.duplicates, LocalCorrection::kMinDuplicates);
  EXPECT_DOUBLE_EQ(h.reading_noise_var, LocalCorrection::kReadingNoisePriorVar);
  EXPECT_EQ(h.unresolved_var, 0.0);
}

// Structure far below the readings' spacing: the leave-one-out cannot tell it from noise and
// calls it noise (about 9 + 4 dB^2); with the reading noise at its prior (2 dB, the draw's),
// the rest counts as latent and the 95 % interval covers the truth. Counting it as noise, the
// interval holds only the long field's posterior and covers far less.
TEST(LocalCorrection, StructureShorterThanTheNeighboursCountsAsLatentVariance) {
  static const WhiteDraw d(1200, 1, 600, 2.0, 11);
  const auto map = fitted(d, true);
  ASSERT_TRUE(map->local_correction().ready());
  const LocalHyper& h = map->local_correction().hyper();
  EXPECT_GT(h.unresolved_var, WhiteDraw::kWhiteVar / 2.0);
  EXPECT_LT(h.unresolved_var, WhiteDraw::kWhiteVar * 2.0);
  const Score s = score(*map, d);
  EXPECT_GE(s.cover95, 0.95 - 3 * 0.0089) << "rmse " << s.rmse;
  EXPECT_LE(s.cover95, 0.95 + 3 * 0.0089) << "rmse " << s.rmse;
}

// Every pair read twice with 1 dB noise: the repeats measure the reading noise (not the 2 dB
// prior), and the 95 % interval covers the truth.
TEST(LocalCorrection, RepeatedReadingsMeasureTheReadingNoise) {
  static const WhiteDraw d(700, 2, 600, 1.0, 13);
  const auto map = fitted(d, true);
  ASSERT_TRUE(map->local_correction().ready());
  const LocalHyper& h = map->local_correction().hyper();
  EXPECT_GE(h.duplicates, 1000);  // both readings of (nearly) every pair
  EXPECT_GT(h.reading_noise_var, 0.7);
  EXPECT_LT(h.reading_noise_var, 1.4);
  const Score s = score(*map, d);
  EXPECT_GE(s.cover95, 0.95 - 3 * 0.0089) << "rmse " << s.rmse;
  EXPECT_LE(s.cover95, 0.95 + 3 * 0.0089) << "rmse " << s.rmse;
}

// The held-out readings are a function of the readings' ids: 1 % more readings leave nearly all
// of them held out (a strided sample over the grid's order shifted with every reading, and the
// choice flipped with it), and the readings' order changes nothing.
std::vector<double> residuals(std::span<const Reading> rs) {
  std::vector<double> r;
  for (const Reading& x : rs) r.push_back(x.rssi_dbm + 60.0);
  return r;
}

TEST(LocalCorrection, HoldsOutNearlyTheSameReadingsWhenAFewMoreArrive) {
  const std::span<const Reading> all(draw().readings);
  const auto a = std::make_unique<LocalCorrection>(), b = std::make_unique<LocalCorrection>();
  const std::span<const Reading> first = all.first(1188);
  a->build(first, residuals(first).data(), true);
  b->build(all, residuals(all).data(), true);
  ASSERT_EQ(a->held_out().size(), static_cast<std::size_t>(LocalCorrection::kSubsample));
  ASSERT_EQ(b->held_out().size(), static_cast<std::size_t>(LocalCorrection::kSubsample));
  std::vector<std::uint64_t> x(a->held_out().begin(), a->held_out().end()), y(b->held_out().begin(), b->held_out().end());
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  std::vector<std::uint64_t> common;
  std::set_intersection(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(common));
  // 12 new readings, each among the lowest 512 hashes of 1200 with probability 0.43: about 5
  // held out in place of 5 old ones.
  EXPECT_GE(common.size(), 495u);
}

TEST(LocalCorrection, TheReadingsOrderDoesNotChangeTheChoice) {
  std::vector<Reading> rev(draw().readings.rbegin(), draw().readings.rend());
  const auto a = std::make_unique<LocalCorrection>(), b = std::make_unique<LocalCorrection>();
  a->build(draw().readings, residuals(draw().readings).data(), true);
  b->build(rev, residuals(rev).data(), true);
  ASSERT_TRUE(a->ready());
  ASSERT_TRUE(b->ready());
  EXPECT_TRUE(std::equal(a->held_out().begin(), a->held_out().end(), b->held_out().begin(), b->held_out().end()));
  EXPECT_EQ(a->hyper().lengthscale, b->hyper().lengthscale);
  EXPECT_NEAR(a->hyper().signal_var, b->hyper().signal_var, 1e-9 * a->hyper().signal_var);
  EXPECT_NEAR(a->hyper().noise_var, b->hyper().noise_var, 1e-9 * a->hyper().noise_var);
}

}  // namespace
}  // namespace commap::estimation
