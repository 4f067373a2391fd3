// commap-sim's metrics (tools/commap-sim/metrics.hpp) and cost model: the scores on known
// numbers, the merged map of synthetic team readings (union by (robot, seq), refit, scores that
// improve with data) without allocating after construction, and the modelled costs.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "planning/environments.hpp"
#include "tests/support/heap_tripwire.hpp"
#include "tools/commap-sim/cost_model.hpp"
#include "tools/commap-sim/metrics.hpp"

namespace {

using namespace commap;
using namespace commap::sim;

TEST(SimMetrics, ScoreIsTheRmseAndTheMeanLatentStd) {
  std::vector<TestPair> t(4);
  for (int i = 0; i < 4; ++i) t[static_cast<std::size_t>(i)].truth_dbm = -60.0;
  const std::vector<double> mean = {-60.0, -62.0, -58.0, -60.0}, var = {1.0, 4.0, 9.0, 16.0};
  const Evaluation e = score(mean, var, t);
  EXPECT_DOUBLE_EQ(e.rmse_db, std::sqrt(8.0 / 4.0));
  EXPECT_DOUBLE_EQ(e.mean_std_db, (1.0 + 2.0 + 3.0 + 4.0) / 4.0);
  // Errors 0, 2, 2, 0 against 1.96 std of 1.96, 3.92, 5.88, 7.84: all four inside; an error of 2
  // with std 1 is outside.
  EXPECT_DOUBLE_EQ(e.cover95, 1.0);
  const std::vector<double> tight = {1.0, 1.0, 1.0, 1.0};
  EXPECT_DOUBLE_EQ(score(mean, tight, t).cover95, 0.5);
  EXPECT_EQ(score(mean, var, {}).rmse_db, 0.0);
}

TEST(SimMetrics, LinkBrierScoresTheLinkProbabilityBothWaysAgainstTheTruthsLink) {
  std::vector<TestPair> t(2);
  t[0].truth_dbm = -80.0;   // a link (cutoff -93)
  t[1].truth_dbm = -100.0;  // none
  // Certain and right: 0. A mean on the threshold with some variance: P = 1/2 one way.
  const std::vector<double> sure = {-80.0, -100.0}, zero = {0.0, 0.0};
  EXPECT_DOUBLE_EQ(link_brier(sure, zero, sure, zero, t, -93.0), 0.0);
  const std::vector<double> edge = {-93.0, -93.0}, unit = {1.0, 1.0};
  // The same prediction both ways is one event: P = 0.5, Brier (0.25 + 0.25) / 2.
  EXPECT_NEAR(link_brier(edge, unit, edge, unit, t, -93.0), 0.25, 1e-12);
  // Different predictions both ways multiply: 0.5 x ~1 for the first pair.
  const std::vector<double> far_above = {-50.0, -50.0};
  EXPECT_NEAR(link_brier(edge, unit, far_above, unit, t, -93.0), 0.25, 1e-9);
  EXPECT_TRUE(std::isnan(link_brier(edge, unit, edge, unit, {}, -93.0)));
}

// Readings of the world's signal between random free pairs, as `robots` robots would hold them.
std::vector<estimation::Reading> synthetic(const SimWorld& w, int n, int robots, std::uint64_t seed) {
  std::vector<estimation::Reading> out;
  std::mt19937_64 rng(seed);
  hal::fake::NormalSource noise(seed);
  std::uint32_t seq[8] = {};
  while (static_cast<int>(out.size()) < n) {
    const auto a = w.free_space().sample(rng, 0), b = w.free_space().sample(rng, 0);
    if (distance(*a, *b) > w.range_m()) continue;
    const int robot = static_cast<int>(out.size()) % robots;
    const auto r = w.signal().reading(*a, *b, robot, noise);
    if (!r) continue;
    estimation::Reading rd;
    rd.pair = {*a, *b, w.walls(*a, *b)};
    rd.rssi_dbm = *r;
    rd.robot = static_cast<std::uint16_t>(robot);
    rd.seq = seq[robot]++;
    out.push_back(rd);
  }
  return out;
}

std::unique_ptr<SimWorld> office(int pairs) {
  WorldSettings s;
  s.test_pairs = pairs;
  auto w = SimWorld::create(planning::load_environment("office").value(), hal::fake::paper_signal_params(), s);
  EXPECT_TRUE(w) << w.error().message;
  return w ? std::move(w.value()) : nullptr;
}

TEST(SimMetrics, TeamMapMergesByRobotAndSeqAndImprovesWithReadings) {
  const auto w = office(2000);
  ASSERT_TRUE(w);
  estimation::ModelConfig mc;
  mc.inducing = 64;
  TeamMap team(mc, w->test_pairs(), 30, 10);
  const Evaluation prior = team.evaluate();
  const auto all = synthetic(*w, 1500, 4, 3);
  // Robot 0 holds the first 600, robot 1 the last 1200: they share 300.
  const std::span<const estimation::Reading> a(all.data(), 600), b(all.data() + 300, 1200);
  EXPECT_EQ(team.merge(a), 600u);
  RefitOutcome f = team.refit();
  ASSERT_TRUE(f.report.fitted);
  EXPECT_LE(f.report.evaluations, 30u);  // the cold first fit: more than a warm refit may take
  EXPECT_GT(f.report.evaluations, 10u);
  const Evaluation few = team.evaluate();
  EXPECT_EQ(team.merge(b), 900u);        // the 300 shared ones are not counted twice
  EXPECT_EQ(team.readings(), 1500u);
  f = team.refit();
  EXPECT_LE(f.report.evaluations, 10u);  // warm refits, bounded
  EXPECT_EQ(f.report.readings, 1500u);
  EXPECT_DOUBLE_EQ(f.modelled_s, fit_cost_s(CostModel{}, f.report.evaluations, 1500, 64));
  EXPECT_GT(f.wall_s, 0.0);
  const Evaluation more = team.evaluate();
  EXPECT_LT(few.rmse_db, prior.rmse_db);
  EXPECT_LT(more.rmse_db, few.rmse_db * 1.02);
  // On this smooth signal the std is the local correction's floor, its noise estimate over 40
  // (the leave-one-out's noisiest ratio): 0.87 dB^2 from 600 readings, 0.96 from 1500 (the
  // truth 1.0). A better noise estimate may raise it by that much, as rounding may the RMSE.
  EXPECT_LT(more.mean_std_db, few.mean_std_db * 1.02);
  EXPECT_LT(more.rmse_db, 4.0);  // the office signal (1 dB noise), learnt from 1500 readings
  EXPECT_EQ(team.fits(), 2u);
}

TEST(SimMetrics, MergeRefitAndEvaluateNeverAllocate) {
  const auto w = office(1000);
  ASSERT_TRUE(w);
  estimation::ModelConfig mc;
  mc.inducing = 32;
  TeamMap team(mc, w->test_pairs(), 10, 4);
  const auto all = synthetic(*w, 900, 2, 5);
  commap::test::HeapTripwire trip;
  for (int k = 0; k < 3; ++k) {
    (void)team.merge(std::span<const estimation::Reading>(all.data(), static_cast<std::size_t>(300 * (k + 1))));
    (void)team.refit();
    (void)team.evaluate();
  }
  EXPECT_EQ(trip.violations(), 0u);
  EXPECT_EQ(team.readings(), 900u);
}

// The test pairs' crossings are walked once and looked up after: every lookup must give what the
// walk gives, for a test pair, its reverse, a pair that is not a test pair and a short buffer,
// and a lookup must not allocate.
TEST(SimMetrics, TestPairPiecesGiveTheWalksCrossingsWithoutAllocating) {
  const auto w = office(500);
  ASSERT_TRUE(w);
  const planning::OccupancyGrid& grid = w->grid();
  std::vector<estimation::LocationPair> pairs;
  for (const auto& t : w->test_pairs()) pairs.push_back(t.pair);
  const TestPairPieces cached(grid, pairs);
  const firmware::GridWallPieces walk(grid);
  EXPECT_EQ(cached.cached(), pairs.size());
  std::size_t crossing = 0;
  commap::test::HeapTripwire trip;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& p = pairs[i];
    const estimation::LocationPair rev{p.dst, p.src, p.walls};
    const estimation::LocationPair other{p.src, {p.dst.x + 0.37, p.dst.y - 0.21}, p.walls};
    for (const auto& q : {p, rev, other})
      for (const std::size_t cap : {std::size_t{8}, std::size_t{2}}) {
        std::uint16_t a[8] = {}, b[8] = {};
        const int na = cached.crossed(q, std::span<std::uint16_t>(a, cap));
        const int nb = walk.crossed(q, std::span<std::uint16_t>(b, cap));
        ASSERT_EQ(na, nb) << "pair " << i << " cap " << cap;
        for (int k = 0; k < na; ++k) ASSERT_EQ(a[k], b[k]) << "pair " << i;
        crossing += na > 0 ? 1 : 0;
      }
  }
  EXPECT_EQ(trip.violations(), 0u);
  EXPECT_GT(crossing, pairs.size());  // the office's pairs cross walls: the lists are not all empty
}

TEST(SimCostModel, JobCostIsTheSumOfItsParts) {
  const CostModel m;
  firmware::JobReport r;
  EXPECT_DOUBLE_EQ(job_cost_s(m, r), m.job_s);
  r.paths = 2;
  EXPECT_DOUBLE_EQ(job_cost_s(m, r), m.job_s + 2 * m.path_s);
  r.fitted = true;
  r.readings = 1000;
  r.inducing = 128;
  r.evaluations = 20;
  r.candidates_scored = 10000;
  const double fit = m.fit_s * 20 * 1000 * 128.0 * 128.0;
  EXPECT_NEAR(job_cost_s(m, r), m.job_s + 2 * m.path_s + fit + m.score_s * 10000 * 128, 1e-12);
  // About what a 20-evaluation fit of 1000 readings took on the calibration machine (0.16 s).
  EXPECT_GT(fit, 0.08);
  EXPECT_LT(fit, 0.3);
  EXPECT_EQ(job_cost(m, r), static_cast<hal::Nanos>(std::ceil(job_cost_s(m, r) * 1e9)));
  // The wall time of a job never enters its cost.
  firmware::JobReport slow = r;
  slow.wall_s = 100.0;
  EXPECT_EQ(job_cost(m, slow), job_cost(m, r));
}

}  // namespace
