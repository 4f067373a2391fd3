// Per-wall-piece offsets (estimation/wall_offsets.*): the ridge recovers known offsets, shrinks
// them to 0 with few readings (the exact solution where pieces do not interact), its intervals
// cover the true offsets, the held-out choice turns them off when walls do not differ, no
// allocation; and in CommMap: walls of very different losses are learnt, a null lookup changes
// nothing.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "estimation/comm_map.hpp"
#include "estimation/model_prior.hpp"
#include "estimation/wall_offsets.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::estimation {
namespace {

// A lookup from a table: pair.walls is the row (a test device: the offsets only see the lists).
struct TableLookup final : WallPieceLookup {
  std::vector<std::vector<std::uint16_t>> rows;
  int crossed(const LocationPair& x, std::span<std::uint16_t> out) const override {
    const auto& r = rows[x.walls];
    const int n = static_cast<int>(std::min(r.size(), out.size()));
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = r[static_cast<std::size_t>(i)];
    return n;
  }
};

// Readings crossing 1-4 random pieces of `pieces` whose offsets are drawn from N(0, tau_sd^2);
// the residual is their sum plus N(0, noise_sd^2).
struct Draw {
  TableLookup lookup;
  std::vector<Reading> readings;
  std::vector<double> residual, truth;
  Draw(int n, int pieces, double tau_sd, double noise_sd, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_int_distribution<int> piece(0, pieces - 1), many(1, 4);
    for (int p = 0; p < pieces; ++p) truth.push_back(tau_sd * g(rng));
    for (int i = 0; i < n; ++i) {
      std::vector<std::uint16_t> row;
      const int k = many(rng);
      double s = 0.0;
      for (int j = 0; j < k; ++j) {
        row.push_back(static_cast<std::uint16_t>(piece(rng)));
        s += truth[row.back()];
      }
      lookup.rows.push_back(row);
      Reading r;
      r.pair = {{0, 0}, {1, 1}, static_cast<std::uint16_t>(i)};
      r.seq = static_cast<std::uint32_t>(i);
      readings.push_back(r);
      residual.push_back(s + noise_sd * g(rng));
    }
  }
};

TEST(WallOffsets, RecoversKnownOffsets) {
  const Draw d(4000, 50, 3.0, 1.0, 11);
  auto wo = std::make_unique<WallOffsets>();
  wo->build(d.readings, d.residual.data(), d.lookup, 1.0, 8);
  ASSERT_TRUE(wo->ready());
  EXPECT_EQ(wo->pieces_seen(), 50);
  EXPECT_GE(wo->tau2(), 4.0);  // the truth's 9 dB^2 lies between 8 and 16
  for (int p = 0; p < 50; ++p) {
    EXPECT_NEAR(wo->offset(p), d.truth[static_cast<std::size_t>(p)], 0.25) << p;
    // About 200 crossings a piece with unit noise: an sd near 0.07 dB.
    EXPECT_LT(std::sqrt(wo->offset_var(p)), 0.1);
  }
  // The fitted sums are the offsets of the readings' lists.
  for (std::size_t i = 0; i < 20; ++i) {
    double s = 0.0;
    for (std::uint16_t p : d.lookup.rows[i]) s += wo->offset(p);
    EXPECT_NEAR(wo->fitted(i), s, 1e-12);
  }
}

// Where every reading crosses one piece, the ridge is exact per piece: w = sum r / (c + lambda).
TEST(WallOffsets, ShrinksToZeroWithFewReadings) {
  TableLookup lookup;
  std::vector<Reading> readings;
  std::vector<double> residual;
  // Piece 0: 2 readings of +6 dB; piece 1: 200 of +6 dB; piece 2: 200 of -6 dB (so the held-out
  // choice wants offsets); piece 3 crossed by none.
  auto add = [&](std::uint16_t piece, double r, int times) {
    for (int i = 0; i < times; ++i) {
      lookup.rows.push_back({piece});
      Reading rd;
      rd.pair = {{0, 0}, {1, 1}, static_cast<std::uint16_t>(readings.size())};
      rd.seq = static_cast<std::uint32_t>(readings.size());
      readings.push_back(rd);
      residual.push_back(r + ((i % 2 == 0) ? 0.5 : -0.5));
    }
  };
  add(1, 6.0, 200);
  add(0, 6.0, 2);
  add(2, -6.0, 200);
  lookup.rows.push_back({3});  // a row for the prediction below, no reading
  auto wo = std::make_unique<WallOffsets>();
  const double noise = 4.0;
  wo->build(readings, residual.data(), lookup, noise, 8);
  ASSERT_TRUE(wo->ready());
  const double lambda = noise / wo->tau2();
  EXPECT_NEAR(wo->offset(0), 12.0 / (2.0 + lambda), 1e-6);
  EXPECT_NEAR(wo->offset(1), 1200.0 / (200.0 + lambda), 1e-6);
  // Pulled toward 0, the more so the fewer its readings.
  EXPECT_LT(wo->offset(0), 6.0 - 0.1);
  EXPECT_LT(wo->offset(0) / 6.0, wo->offset(1) / 6.0 - 0.05);
  EXPECT_GT(wo->offset(1), 0.99 * 6.0);
  // The variance's tau^2: the prior's kWallPiecePriorVar shrunk towards the chosen one by the 3
  // pieces crossed (model_prior.hpp).
  EXPECT_DOUBLE_EQ(wo->var_tau2(), (kWallPiecePriorWeight * kWallPiecePriorVar + 3.0 * wo->tau2()) / (kWallPiecePriorWeight + 3.0));
  EXPECT_NEAR(wo->offset_var(0), 1.0 / (1.0 / wo->var_tau2() + 2.0 / noise), 1e-12);
  // Out of fold, each of piece 0's two readings (200: +6.5, 201: +5.5, in different folds) sees
  // only the other one.
  EXPECT_NEAR(wo->out_of_fold(200), 5.5 / (1.0 + lambda), 1e-6);
  EXPECT_NEAR(wo->out_of_fold(201), 6.5 / (1.0 + lambda), 1e-6);
  // A piece no reading crossed: offset 0, its prior variance.
  double m = 1.0, v = 0.0;
  wo->predict({{0, 0}, {1, 1}, static_cast<std::uint16_t>(lookup.rows.size() - 1)}, lookup, 8, m, v);
  EXPECT_EQ(m, 0.0);
  EXPECT_DOUBLE_EQ(v, wo->var_tau2());
}

// Too few crossings for the cross-validation to prefer offsets (the first minutes of a
// mission): no offsets' means, but the pieces still vary about the common wall loss, so a
// prediction through a piece keeps that variance, the prior's where no reading crossed it,
// and a piece many readings crossed little of it. Before a build: nothing.
TEST(WallOffsets, WithoutOffsetsAPieceKeepsItsPriorVariance) {
  auto wo = std::make_unique<WallOffsets>();
  EXPECT_FALSE(wo->has_variance());
  TableLookup lookup;
  std::vector<Reading> readings;
  std::vector<double> residual;
  // Pieces 0 and 1, 100 readings each, residuals of pure noise: no offsets beat none out of fold.
  for (int i = 0; i < 200; ++i) {
    lookup.rows.push_back({static_cast<std::uint16_t>(i % 2)});
    Reading rd;
    rd.pair = {{0, 0}, {1, 1}, static_cast<std::uint16_t>(readings.size())};
    rd.seq = static_cast<std::uint32_t>(i);
    readings.push_back(rd);
    residual.push_back((i / 2) % 2 == 0 ? 0.3 : -0.3);
  }
  lookup.rows.push_back({7});     // a piece no reading crossed
  lookup.rows.push_back({0, 7});  // one of each
  const double noise = 4.0;
  wo->build(readings, residual.data(), lookup, noise, 8);
  ASSERT_FALSE(wo->ready());
  ASSERT_TRUE(wo->has_variance());
  EXPECT_DOUBLE_EQ(wo->var_tau2(), kWallPiecePriorWeight * kWallPiecePriorVar / (kWallPiecePriorWeight + 2.0));
  double m = 1.0, v = 0.0;
  wo->predict({{0, 0}, {1, 1}, 200}, lookup, 8, m, v);
  EXPECT_EQ(m, 0.0);
  EXPECT_DOUBLE_EQ(v, wo->var_tau2());
  double m2 = 1.0, v2 = 0.0;
  wo->predict({{0, 0}, {1, 1}, 201}, lookup, 8, m2, v2);
  EXPECT_EQ(m2, 0.0);
  EXPECT_NEAR(v2, wo->var_tau2() + 1.0 / (1.0 / wo->var_tau2() + 100.0 / noise), 1e-12);
  EXPECT_LT(v2 - v, 0.05 * v);  // piece 0, crossed 100 times, adds little
  // A kept rebuild keeps "no offsets" and the variance.
  wo->build(readings, residual.data(), lookup, noise, 8, WallOffsets::Tau2::kKeep);
  EXPECT_FALSE(wo->ready());
  EXPECT_DOUBLE_EQ(wo->var_tau2(), kWallPiecePriorWeight * kWallPiecePriorVar / (kWallPiecePriorWeight + 2.0));
  wo->clear();
  EXPECT_FALSE(wo->has_variance());
}

TEST(WallOffsets, IntervalsCoverTheTrueOffsets) {
  int inside = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Draw d(1500, 100, 2.0, 2.0, seed);
    auto wo = std::make_unique<WallOffsets>();
    wo->build(d.readings, d.residual.data(), d.lookup, 4.0, 8);
    ASSERT_TRUE(wo->ready());
    for (int p = 0; p < 100; ++p) {
      const double e = wo->offset(p) - d.truth[static_cast<std::size_t>(p)];
      inside += std::fabs(e) <= 1.96 * std::sqrt(wo->offset_var(p)) ? 1 : 0;
      ++total;
    }
  }
  // The diagonal approximation of the posterior leaves out the pieces' correlations: expect a
  // little under 95 %, and no less than 88 %.
  const double cover = static_cast<double>(inside) / total;
  EXPECT_GE(cover, 0.88);
  EXPECT_LE(cover, 0.99);
}

TEST(WallOffsetsBuild, NoOffsetsWhenWallsDoNotDiffer) {
  const Draw d(2000, 40, 0.0, 2.0, 5);  // every offset is 0: the residual is noise
  auto wo = std::make_unique<WallOffsets>();
  wo->build(d.readings, d.residual.data(), d.lookup, 4.0, 8);
  // Either turned off or shrunk to almost nothing.
  if (wo->ready()) {
    for (int p = 0; p < 40; ++p) EXPECT_LT(std::fabs(wo->offset(p)), 0.6) << p;
  }
}

// The ridge solution at lambda over the readings with use(i), densely: (X'X + lambda I)^-1 X'r.
template <class Use>
Eigen::VectorXd dense_ridge(const Draw& d, std::size_t n, int pieces, double lambda, Use use) {
  Eigen::MatrixXd a = lambda * Eigen::MatrixXd::Identity(pieces, pieces);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(pieces);
  for (std::size_t i = 0; i < n; ++i) {
    if (!use(i)) continue;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(pieces);
    for (std::uint16_t p : d.lookup.rows[i]) x(p) += 1.0;
    a += x * x.transpose();
    b += d.residual[i] * x;
  }
  return a.ldlt().solve(b);
}

// A warm refit's rebuild (Tau2::kKeep): the previous build's tau^2, the exact ridge solution
// and out-of-fold sums at it on the grown data, only the new readings' segments walked, and
// fewer CG iterations than choosing; a choice of no offsets stays none.
TEST(WallOffsets, AKeptChoiceIsTheExactSolutionOnTheGrownDataAndWalksOnlyTheNewReadings) {
  const Draw d(2100, 50, 3.0, 1.0, 21);
  auto wo = std::make_unique<WallOffsets>();
  const std::span<const Reading> all(d.readings);
  wo->build(all.first(2000), d.residual.data(), d.lookup, 1.0, 8);
  ASSERT_TRUE(wo->ready());
  const double tau2 = wo->tau2();
  const int choose_iterations = wo->total_iterations();
  EXPECT_EQ(wo->walked(), 2000u);
  wo->build(all, d.residual.data(), d.lookup, 1.0, 8, WallOffsets::Tau2::kKeep);
  ASSERT_TRUE(wo->ready());
  EXPECT_EQ(wo->tau2(), tau2);
  EXPECT_EQ(wo->walked(), 100u);
  EXPECT_LT(wo->total_iterations(), choose_iterations / 3) << choose_iterations;
  const auto w = dense_ridge(d, 2100, 50, 1.0 / tau2, [](std::size_t) { return true; });
  for (int p = 0; p < 50; ++p) EXPECT_NEAR(wo->offset(p), w(p), 1e-5) << p;
  const auto w0 = dense_ridge(d, 2100, 50, 1.0 / tau2, [](std::size_t i) { return i % WallOffsets::kFolds != 0; });
  for (std::size_t i = 0; i < 2100; i += 5 * WallOffsets::kFolds) {
    double s = 0.0;
    for (std::uint16_t p : d.lookup.rows[i]) s += w0(p);
    EXPECT_NEAR(wo->out_of_fold(i), s, 1e-5) << i;
  }
  // A kChoose build afterwards walks every segment again and may choose anew.
  wo->build(all, d.residual.data(), d.lookup, 1.0, 8);
  EXPECT_EQ(wo->walked(), 2100u);

  // No offsets chosen: a kept rebuild has none and does no work.
  const Draw flat(2000, 40, 0.0, 2.0, 5);
  auto off = std::make_unique<WallOffsets>();
  off->build(flat.readings, flat.residual.data(), flat.lookup, 4.0, 8);
  if (!off->ready()) {
    off->build(flat.readings, flat.residual.data(), flat.lookup, 4.0, 8, WallOffsets::Tau2::kKeep);
    EXPECT_FALSE(off->ready());
    EXPECT_EQ(off->walked(), 0u);
    EXPECT_EQ(off->total_iterations(), 0);
  }
  // kKeep before any choice chooses.
  auto fresh = std::make_unique<WallOffsets>();
  fresh->build(all, d.residual.data(), d.lookup, 1.0, 8, WallOffsets::Tau2::kKeep);
  EXPECT_TRUE(fresh->ready());
  EXPECT_EQ(fresh->walked(), 2100u);
}

TEST(WallOffsets, BuildAndPredictDoNotAllocate) {
  const Draw d(3000, 200, 2.0, 2.0, 3);
  auto wo = std::make_unique<WallOffsets>();
  double m = 0.0, v = 0.0, sum = 0.0;
  {
    test::HeapTripwire trip(test::HeapTripwire::Mode::kFail);
    wo->build(d.readings, d.residual.data(), d.lookup, 4.0, 8);
    wo->build(d.readings, d.residual.data(), d.lookup, 4.0, 8, WallOffsets::Tau2::kKeep);
    for (const Reading& r : d.readings) {
      wo->predict(r.pair, d.lookup, 8, m, v);
      sum += v;
    }
    EXPECT_EQ(trip.violations(), 0u);
  }
  EXPECT_TRUE(wo->ready());
  EXPECT_GT(sum, 0.0);
}

// ---- in the map ----

// A 40 m x 10 m hall cut by 7 walls at x = 5, 10, ..., 35 of very different losses; the mean's
// wall count is their number, the lookup names them.
constexpr double kLoss[7] = {1.0, 9.0, 2.0, 8.0, 3.0, 10.0, 1.5};
struct HallLookup final : WallPieceLookup {
  int crossed(const LocationPair& x, std::span<std::uint16_t> out) const override {
    const double lo = std::min(x.src.x, x.dst.x), hi = std::max(x.src.x, x.dst.x);
    int n = 0;
    for (int k = 0; k < 7 && n < static_cast<int>(out.size()); ++k)
      if (lo < 5.0 * (k + 1) && 5.0 * (k + 1) < hi) out[static_cast<std::size_t>(n++)] = static_cast<std::uint16_t>(k);
    return n;
  }
};
LocationPair hall_pair(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(0.0, 40.0), uy(0.0, 10.0);
  LocationPair q{{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 0};
  std::uint16_t buf[8];
  q.walls = static_cast<std::uint16_t>(HallLookup().crossed(q, buf));
  return q;
}
double hall_truth(const LocationPair& q) {
  std::uint16_t buf[8];
  const int n = HallLookup().crossed(q, buf);
  double loss = 0.0;
  for (int k = 0; k < n; ++k) loss += kLoss[buf[k]];
  return -40.0 - 20.0 * std::log10(std::max(distance(q.src, q.dst), 1.0)) - loss;
}

TEST(WallOffsetsMap, LearnsWallsOfDifferentLossesAndANullLookupChangesNothing) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> noise(0.0, 2.0);
  ModelConfig cfg;
  cfg.inducing = 48;
  auto map = CommMap::create(cfg);
  for (int i = 0; i < 1500; ++i) {
    Reading r;
    r.pair = hall_pair(rng);
    r.rssi_dbm = hall_truth(r.pair) + noise(rng);
    r.seq = static_cast<std::uint32_t>(i);
    ASSERT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  }
  std::vector<LocationPair> test;
  for (int i = 0; i < 800; ++i) test.push_back(hall_pair(rng));
  auto score = [&](double& rmse, double& cover) {
    rmse = cover = 0.0;
    for (const auto& q : test) {
      const Prediction p = map->predict(q);
      const double e = p.mean_dbm - hall_truth(q);
      rmse += e * e;
      cover += std::fabs(e) <= 1.96 * std::sqrt(p.latent_var) ? 1.0 : 0.0;
    }
    rmse = std::sqrt(rmse / test.size());
    cover /= test.size();
  };
  ASSERT_TRUE(map->fit(EvaluationBudget(40)).fitted);
  double rmse0, cover0;
  score(rmse0, cover0);
  const Prediction before = map->predict(test[0]);
  const HallLookup lookup;
  map->set_wall_pieces(&lookup);
  ASSERT_TRUE(map->wall_offsets().ready());
  double rmse1, cover1;
  score(rmse1, cover1);
  EXPECT_LT(rmse1, 0.8 * rmse0) << "without " << rmse0 << " with " << rmse1;
  EXPECT_GE(cover1, 0.85) << "rmse " << rmse1;
  // The offsets order the walls as their losses (a higher loss, a more negative offset), up to
  // the common wall loss and the sparse map's share.
  EXPECT_LT(map->wall_offsets().offset(5), map->wall_offsets().offset(0));
  EXPECT_LT(map->wall_offsets().offset(1), map->wall_offsets().offset(2));
  // A null lookup restores the map exactly (the sparse posterior never changed).
  map->set_wall_pieces(nullptr);
  EXPECT_FALSE(map->wall_offsets().ready());
  const Prediction after = map->predict(test[0]);
  EXPECT_EQ(after.mean_dbm, before.mean_dbm);
  EXPECT_EQ(after.latent_var, before.latent_var);
  // A refit with the lookup rebuilds them with its posterior.
  map->set_wall_pieces(&lookup);
  ASSERT_TRUE(map->fit(EvaluationBudget(40), FitMode::kFull).fitted);
  EXPECT_TRUE(map->wall_offsets().ready());
  map->set_wall_pieces(nullptr);
}

// The PM utility carries the offsets' variance as predict() does: a pair through a piece no
// reading has crossed keeps the piece's prior tau^2 both ways, one through a well-measured
// piece little of it. The sparse posterior is the same with and without the lookup, so the
// difference is the offsets' share alone.
TEST(WallOffsetsMap, PmUtilityValuesAPairThroughAPieceNobodyMeasured) {
  std::mt19937_64 rng(22);
  std::normal_distribution<double> noise(0.0, 2.0);
  ModelConfig cfg;
  cfg.inducing = 48;
  auto map = CommMap::create(cfg);
  // Readings in the west half only: the walls at x = 25, 30 and 35 (pieces 4, 5, 6) are never crossed.
  for (int i = 0; map->store().size() < 1200; ++i) {
    Reading r;
    r.pair = hall_pair(rng);
    if (std::max(r.pair.src.x, r.pair.dst.x) > 22.0) continue;
    r.rssi_dbm = hall_truth(r.pair) + noise(rng);
    r.seq = static_cast<std::uint32_t>(i);
    ASSERT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
  }
  const HallLookup lookup;
  map->set_wall_pieces(&lookup);
  ASSERT_TRUE(map->fit(EvaluationBudget(40)).fitted);
  ASSERT_TRUE(map->wall_offsets().ready());
  ASSERT_GT(map->wall_offsets().tau2(), 0.0);
  const double t2 = map->wall_offsets().var_tau2();  // the variance's tau^2
  double om = 0.0, ov = 0.0;
  const LocationPair measured{{8.0, 5.0}, {12.0, 5.0}, 1};    // through piece 1 (x = 10)
  const LocationPair unmeasured{{28.0, 5.0}, {32.0, 5.0}, 1};  // through piece 5 (x = 30)
  const std::vector<LocationPair> q = {measured, unmeasured};
  std::vector<double> with(2), without(2);
  map->pm_utility(q, with);
  // The same share predict() adds to the latent variance, once per direction.
  map->wall_offsets().predict(unmeasured, lookup, cfg.wall_cap, om, ov);
  EXPECT_NEAR(ov, t2, 1e-9);
  map->set_wall_pieces(nullptr);
  map->pm_utility(q, without);
  EXPECT_NEAR(with[1] - without[1], 2.0 * t2, 1e-9) << "an unmeasured piece adds its prior both ways";
  EXPECT_GT(with[0] - without[0], 0.0);
  EXPECT_LT(with[0] - without[0], 0.25 * (with[1] - without[1])) << "a measured piece adds little";
}

}  // namespace
}  // namespace commap::estimation
