// Tests of the realistic test signal (hal/fake/realistic_signal.hpp): its statistics measured
// against its parameters (shadowing sd and correlation length, the spread of the wall losses),
// symmetry, determinism from the seed, the missing obstacles, no allocation per evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/rng.hpp"
#include "hal/fake/env_generators.hpp"
#include "hal/fake/realistic_signal.hpp"
#include "planning/free_space.hpp"
#include "planning/wall_count.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::fake {
namespace {

using namespace commap::planning;

// An empty 200 m square: the shadowing statistics need room (many lengthscales) and no walls.
OccupancyGrid open_square() { return OccupancyGrid(400, 400, 0.5, {0.0, 0.0}, Cell::kFree); }

Vec2 uniform_point(SplitMix64& rng, double lo, double hi) { return {lo + (hi - lo) * rng.uniform(), lo + (hi - lo) * rng.uniform()}; }

struct Moments {
  double mean = 0, sd = 0;
};
Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(m.sd / static_cast<double>(v.size() - 1));
  return m;
}
double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const Moments mx = moments(x), my = moments(y);
  double c = 0;
  for (std::size_t i = 0; i < x.size(); ++i) c += (x[i] - mx.mean) * (y[i] - my.mean);
  return c / static_cast<double>(x.size() - 1) / (mx.sd * my.sd);
}

TEST(RealisticSignal, DefaultsAreDocumented) {
  const RealisticParams p;
  EXPECT_DOUBLE_EQ(p.base.noise_sigma_db, 2.0);
  EXPECT_DOUBLE_EQ(p.base.path_loss, paper_signal_params().path_loss);
  EXPECT_DOUBLE_EQ(p.shadow_sd_db, 4.0);
  EXPECT_DOUBLE_EQ(p.shadow_length_m, 3.0);
  EXPECT_EQ(p.missing_obstacles, 0);
  // The lognormal's mean and sd as the header states them.
  const double s2 = p.wall_loss_log_sd * p.wall_loss_log_sd;
  const double mean = p.wall_loss_median_db * std::exp(s2 / 2);
  EXPECT_NEAR(mean, 5.53, 0.005);
  EXPECT_NEAR(mean * std::sqrt(std::exp(s2) - 1), 2.62, 0.005);
}

TEST(RealisticSignal, ShadowingSdOverManyPairs) {
  const OccupancyGrid g = open_square();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    RealisticParams p;
    p.seed = seed;
    const RealisticSignal s(g, p);
    SplitMix64 rng(100 + seed);
    std::vector<double> v;
    for (int i = 0; i < 20000; ++i) v.push_back(s.shadowing_db(uniform_point(rng, 0, 200), uniform_point(rng, 0, 200)));
    const Moments m = moments(v);
    // One draw of the field over a finite region: its spatial moments scatter around the
    // kernel's (measured over seeds 1-20: sd 3.96-4.06 dB, mean within +-0.08 dB).
    EXPECT_NEAR(m.mean, 0.0, 0.2) << "seed " << seed;
    EXPECT_NEAR(m.sd, p.shadow_sd_db, 0.2) << "seed " << seed;
  }
}

TEST(RealisticSignal, ShadowingSdScalesWithTheParameter) {
  const OccupancyGrid g = open_square();
  RealisticParams p;
  p.shadow_sd_db = 8.0;
  const RealisticSignal s(g, p);
  p.shadow_sd_db = 4.0;
  const RealisticSignal s4(g, p);
  SplitMix64 rng(7);
  for (int i = 0; i < 100; ++i) {
    const Vec2 a = uniform_point(rng, 0, 200), b = uniform_point(rng, 0, 200);
    EXPECT_NEAR(s.shadowing_db(a, b), 2.0 * s4.shadowing_db(a, b), 1e-9);
  }
}

// Pairs with far-apart ends, one end moved by `shift` in a random direction: the correlation of
// their shadowing is the kernel's, exp(-shift^2 / (2 l^2)) (e^-1/2 at one lengthscale). With
// 8000 pairs and 256 features, one lengthscale measured 0.58-0.64 over seeds 1-20 (e^-1/2 = 0.61).
double measured_correlation(const RealisticSignal& s, double shift, bool move_both) {
  SplitMix64 rng(42);
  std::vector<double> x, y;
  while (x.size() < 8000) {
    const Vec2 a = uniform_point(rng, 20, 180), b = uniform_point(rng, 20, 180);
    if (distance(a, b) < 20.0) continue;
    const double t = 2.0 * 3.141592653589793 * rng.uniform(), u = 2.0 * 3.141592653589793 * rng.uniform();
    const double sh = move_both ? shift / std::sqrt(2.0) : shift;
    const Vec2 a2 = a + sh * Vec2{std::cos(t), std::sin(t)};
    const Vec2 b2 = move_both ? b + sh * Vec2{std::cos(u), std::sin(u)} : b;
    x.push_back(s.shadowing_db(a, b));
    y.push_back(s.shadowing_db(a2, b2));
  }
  return correlation(x, y);
}

TEST(RealisticSignal, ShadowingCorrelationLength) {
  const OccupancyGrid g = open_square();
  const RealisticParams p;
  const RealisticSignal s(g, p);
  const double l = p.shadow_length_m;
  EXPECT_NEAR(s.shadowing_correlation({0, 0}, {50, 0}, {l, 0}, {50, 0}), std::exp(-0.5), 1e-6);
  EXPECT_NEAR(measured_correlation(s, l, false), std::exp(-0.5), 0.06);
  EXPECT_NEAR(measured_correlation(s, l, true), std::exp(-0.5), 0.06);  // l^2 split over both ends
  EXPECT_NEAR(measured_correlation(s, 2 * l, false), std::exp(-2.0), 0.06);
  EXPECT_NEAR(measured_correlation(s, 0.25 * l, false), std::exp(-1.0 / 32), 0.03);
  EXPECT_LT(std::fabs(measured_correlation(s, 5 * l, false)), 0.05);
  // A longer lengthscale keeps the correlation at the same absolute shift higher.
  RealisticParams q;
  q.shadow_length_m = 2 * l;
  const RealisticSignal s2(g, q);
  EXPECT_NEAR(measured_correlation(s2, l, false), std::exp(-0.125), 0.06);
}

TEST(RealisticSignal, SymmetricInSourceAndDestination) {
  const OccupancyGrid office = generate_office();
  RealisticParams p;
  p.missing_obstacles = 10;
  const RealisticSignal s(office, p);
  const FreeSpace fs(office);
  std::mt19937_64 rng(5);
  for (int i = 0; i < 500; ++i) {
    const Vec2 a = *fs.sample(rng), b = *fs.sample(rng);
    EXPECT_DOUBLE_EQ(s.shadowing_db(a, b), s.shadowing_db(b, a));
    EXPECT_DOUBLE_EQ(s.wall_loss_db(a, b), s.wall_loss_db(b, a));
    EXPECT_DOUBLE_EQ(s.mean_dbm(a, b), s.mean_dbm(b, a));
  }
}

TEST(RealisticSignal, WallPiecesAreEightConnectedComponents) {
  OccupancyGrid g(20, 10, 1.0, {0, 0}, Cell::kFree);
  g.set({2, 2}, Cell::kOccupied);
  g.set({3, 3}, Cell::kOccupied);  // diagonal neighbour: the same piece
  g.set({8, 0}, Cell::kOccupied);
  for (int r = 0; r < 10; ++r) g.set({12, r}, Cell::kOccupied);  // a wall across the map
  const RealisticSignal s(g, RealisticParams{});
  EXPECT_EQ(s.component_count(), 3);
  EXPECT_EQ(s.component_of({2, 2}), s.component_of({3, 3}));
  EXPECT_NE(s.component_of({2, 2}), s.component_of({8, 0}));
  EXPECT_EQ(s.component_of({12, 0}), s.component_of({12, 9}));
  EXPECT_EQ(s.component_of({0, 0}), -1);
  // One crossing of the long wall subtracts its piece's loss; two pieces add.
  const int wall = s.component_of({12, 5});
  EXPECT_NEAR(s.wall_loss_db({10.5, 5.5}, {14.5, 5.5}), s.component_loss_db(wall), 1e-12);
  EXPECT_NEAR(s.wall_loss_db({1.5, 2.5}, {14.5, 2.5}), s.component_loss_db(wall) + s.component_loss_db(s.component_of({2, 2})), 1e-12);
  EXPECT_DOUBLE_EQ(s.wall_loss_db({0.5, 5.5}, {10.5, 5.5}), 0.0);
  // The crossings are counted as the seed's model counts walls.
  EXPECT_EQ(grid_wall_count(g, {1.5, 2.5}, {14.5, 2.5}), 2);
}

TEST(RealisticSignal, CrossingsBeyondMaxWallsAttenuateNoMore) {
  OccupancyGrid g(30, 3, 1.0, {0, 0}, Cell::kFree);
  for (int c = 2; c < 30; c += 3) g.set({c, 1}, Cell::kOccupied);  // 10 posts in a row
  RealisticParams p;
  p.base.max_walls = 3;
  const RealisticSignal s(g, p);
  const Vec2 a{0.5, 1.5}, b{29.9, 1.5};
  double first3 = 0;
  for (int c = 2; c < 11; c += 3) first3 += s.component_loss_db(s.component_of({c, 1}));
  EXPECT_NEAR(s.wall_loss_db(a, b), first3, 1e-12);
  EXPECT_NEAR(s.wall_loss_db(b, a), first3, 1e-12);  // walked from the same end both ways
}

TEST(RealisticSignal, WallLossSpreadMatchesItsParameters) {
  // Many small pieces: posts on a lattice.
  OccupancyGrid g(600, 600, 0.1, {0, 0}, Cell::kFree);
  for (int r = 1; r < 600; r += 4)
    for (int c = 1; c < 600; c += 4) g.set({c, r}, Cell::kOccupied);
  RealisticParams p;
  const RealisticSignal s(g, p);
  ASSERT_EQ(s.component_count(), 150 * 150);
  std::vector<double> losses, logs;
  for (int k = 0; k < s.component_count(); ++k) {
    losses.push_back(s.component_loss_db(k));
    logs.push_back(std::log(s.component_loss_db(k)));
  }
  const Moments m = moments(losses), ml = moments(logs);
  const double s2 = p.wall_loss_log_sd * p.wall_loss_log_sd;
  const double mean = p.wall_loss_median_db * std::exp(s2 / 2), sd = mean * std::sqrt(std::exp(s2) - 1);
  // 22500 draws: standard errors 0.02 dB (mean), 0.02 dB (sd), 0.003 (log sd).
  EXPECT_NEAR(m.mean, mean, 0.08);
  EXPECT_NEAR(m.sd, sd, 0.1);
  EXPECT_NEAR(ml.mean, std::log(p.wall_loss_median_db), 0.015);
  EXPECT_NEAR(ml.sd, p.wall_loss_log_sd, 0.015);
}

TEST(RealisticSignal, ShippedMapsHaveManyWallPieces) {
  // The model means something on the maps it is measured on only if they have several pieces.
  const RealisticSignal office(generate_office(), RealisticParams{});
  const RealisticSignal cluttered(generate_cluttered(), RealisticParams{});
  std::printf("wall pieces: office %d, cluttered %d\n", office.component_count(), cluttered.component_count());
  EXPECT_GE(office.component_count(), 5);
  EXPECT_GE(cluttered.component_count(), 5);
}

TEST(RealisticSignal, DeterministicFromTheSeed) {
  const OccupancyGrid office = generate_office();
  RealisticParams p;
  p.missing_obstacles = 8;
  const RealisticSignal s1(office, p), s2(office, p);
  p.seed = 2;
  const RealisticSignal s3(office, p);
  const FreeSpace fs(office);
  std::mt19937_64 rng(9);
  int differ = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec2 a = *fs.sample(rng), b = *fs.sample(rng);
    EXPECT_EQ(s1.mean_dbm(a, b), s2.mean_dbm(a, b));
    if (std::fabs(s1.mean_dbm(a, b) - s3.mean_dbm(a, b)) > 0.1) ++differ;
  }
  EXPECT_GT(differ, 150);
  ASSERT_EQ(s1.missing_centres().size(), s2.missing_centres().size());
  for (std::size_t i = 0; i < s1.missing_centres().size(); ++i) EXPECT_EQ(s1.missing_centres()[i], s2.missing_centres()[i]);
  EXPECT_NE(s1.missing_centres()[0], s3.missing_centres()[0]);
  // The same noise seed gives the same readings.
  NormalSource n1(3), n2(3);
  EXPECT_EQ(s1.reading({5, 5}, {9, 7}, 0, n1), s2.reading({5, 5}, {9, 7}, 0, n2));
}

TEST(RealisticSignal, MissingObstaclesAttenuateAndAreAbsentFromTheMap) {
  const OccupancyGrid office = generate_office();
  RealisticParams p;
  p.missing_obstacles = 12;
  p.shadow_sd_db = 0.0;
  const RealisticSignal with(office, p);
  p.missing_obstacles = 0;
  const RealisticSignal without(office, p);
  ASSERT_EQ(with.missing_centres().size(), 12u);
  EXPECT_EQ(without.component_count() + 12, with.component_count());
  for (const Vec2& c : with.missing_centres()) {
    const CellIndex cell = office.cell_of(c);
    EXPECT_EQ(office.at(cell), Cell::kFree) << "the map does not have it";
    EXPECT_EQ(with.truth_grid().at(cell), Cell::kOccupied) << "the true world does";
    // A segment straight through the obstacle, from beside it (still free in the truth).
    const double r = p.missing_radius_m + 0.15;
    const Vec2 a{c.x - r, c.y + 0.01}, b{c.x + r, c.y + 0.01};
    ASSERT_EQ(with.truth_grid().at(with.truth_grid().cell_of(a)), Cell::kFree);
    const double extra = without.mean_dbm(a, b) - with.mean_dbm(a, b);
    EXPECT_NEAR(extra, with.component_loss_db(with.component_of(cell)), 1e-9);
    EXPECT_GT(extra, 0.5);
    EXPECT_EQ(grid_wall_count(office, a, b), 0);  // the map sees nothing there
  }
}

TEST(RealisticSignal, MeanIsPathLossMinusWallsPlusShadowingPlusOffset) {
  const OccupancyGrid office = generate_office();
  RealisticParams p;
  p.base.tx_offset_db[2] = -3.0;
  const RealisticSignal s(office, p);
  const Vec2 a{3, 4}, b{20, 9};
  const double expect = mean_signal_dbm(p.base, distance(a, b), 0) - s.wall_loss_db(a, b) + s.shadowing_db(a, b);
  EXPECT_NEAR(s.mean_dbm(a, b), expect, 1e-12);
  EXPECT_NEAR(s.mean_dbm(a, b, 2), expect - 3.0, 1e-12);
  // The reading noise is the documented 2 dB.
  NormalSource n(11);
  std::vector<double> r;
  const Vec2 c{5, 5}, d{8, 5};
  for (int i = 0; i < 20000; ++i) r.push_back(*s.reading(c, d, -1, n) - s.mean_dbm(c, d));
  EXPECT_NEAR(moments(r).sd, 2.0, 0.05);
}

TEST(RealisticSignal, EvaluationDoesNotAllocate) {
  const OccupancyGrid office = generate_office();
  RealisticParams p;
  p.missing_obstacles = 5;
  const RealisticSignal s(office, p);
  const TrueSignal& t = s;
  NormalSource n(1);
  double sum = 0;
  {
    test::HeapTripwire trip(test::HeapTripwire::Mode::kFail);
    for (int i = 0; i < 1000; ++i) {
      const Vec2 a{1.0 + 0.03 * i, 2.0}, b{30.0, 1.0 + 0.02 * i};
      sum += t.mean_dbm(a, b, 0) + (t.link(a, b) ? 1.0 : 0.0) + t.reading(a, b, 0, n).value_or(0.0);
    }
    EXPECT_EQ(trip.violations(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(SeedSignal, SameNumbersAsSignalWorld) {
  const OccupancyGrid office = generate_office();
  const SignalWorld w(office, paper_signal_params());
  const SeedSignal s(office, paper_signal_params());
  const TrueSignal& t = s;
  for (int i = 0; i < 50; ++i) {
    const Vec2 a{1.0 + 0.5 * i, 2.0}, b{30.0, 1.0 + 0.4 * i};
    EXPECT_EQ(t.mean_dbm(a, b, 1), w.mean_dbm(a, b, 1));
    EXPECT_EQ(t.link(a, b), w.link(a, b));
  }
}

TEST(TrueSignalPresets, ByName) {
  const OccupancyGrid office = generate_office();
  EXPECT_TRUE(is_true_signal_preset("realistic"));
  EXPECT_TRUE(is_true_signal_preset("paper"));
  EXPECT_TRUE(is_true_signal_preset("20m"));
  EXPECT_FALSE(is_true_signal_preset("Realistic"));
  EXPECT_EQ(make_true_signal("nope", office), nullptr);
  const auto seed = make_true_signal("20m", office);
  ASSERT_NE(seed, nullptr);
  EXPECT_EQ(seed->mean_dbm({3, 4}, {12, 6}), SignalWorld(office, *signal_params_preset("20m")).mean_dbm({3, 4}, {12, 6}));
  const auto r1 = make_true_signal("realistic", office, 1), r2 = make_true_signal("realistic", office, 2);
  ASSERT_NE(r1, nullptr);
  EXPECT_EQ(r1->params().noise_sigma_db, 2.0);
  EXPECT_EQ(r1->mean_dbm({3, 4}, {12, 6}), RealisticSignal(office, RealisticParams{}).mean_dbm({3, 4}, {12, 6}));
  EXPECT_NE(r1->mean_dbm({3, 4}, {12, 6}), r2->mean_dbm({3, 4}, {12, 6}));
}

TEST(RealisticSettings, KeysValuesAndErrors) {
  RealisticParams p;
  bool known = false;
  ASSERT_TRUE(apply_realistic_setting("shadow_sd_db", "6", "--signal", p, &known).ok());
  EXPECT_TRUE(known);
  EXPECT_DOUBLE_EQ(p.shadow_sd_db, 6.0);
  ASSERT_TRUE(apply_realistic_setting("missing_obstacles", "20", "--signal", p, &known).ok());
  EXPECT_EQ(p.missing_obstacles, 20);
  ASSERT_TRUE(apply_realistic_setting("realistic_seed", "77", "--signal", p, &known).ok());
  EXPECT_EQ(p.seed, 77u);
  ASSERT_TRUE(apply_realistic_setting("path_loss", "3", "--signal", p, &known).ok());
  EXPECT_FALSE(known);
  auto e = apply_realistic_setting("shadow_length_m", "0", "--signal", p, &known);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("signal.shadow_length_m"), std::string::npos);
  EXPECT_NE(e.error().message.find("'0'"), std::string::npos);
  EXPECT_FALSE(apply_realistic_setting("missing_obstacles", "2.5", "--signal", p, &known).ok());
  EXPECT_FALSE(apply_realistic_setting("shadow_sd_db", "nan", "--signal", p, &known).ok());
  EXPECT_FALSE(apply_realistic_setting("shadow_sd_db", "", "--signal", p, &known).ok());
  EXPECT_FALSE(apply_realistic_setting("shadow_features", "0", "--signal", p, &known).ok());
}

}  // namespace
}  // namespace commap::hal::fake
