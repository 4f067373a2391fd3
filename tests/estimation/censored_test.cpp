// Censored readings (estimation/censored_site.hpp, CommMap's EP over store().censored()): the site
// update against numerical integration of the tilted distribution, the map's EP posterior
// against the same EP schedule on the dense model (every matrix explicit) to 1e-6, what the
// censored readings teach the map (P(link) where polls went unanswered), and the map file.
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "estimation/censored_site.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "tests/estimation/dense_model.hpp"
#include "tests/estimation/synthetic.hpp"
#include "tests/support/error_text.hpp"

namespace commap::estimation {
namespace {

// Mean and variance of N(f | m, v) Phi((c - f) / s), by the trapezoid rule on +-12 sd.
void tilted_moments(double m, double v, double c, double s, double& mean, double& var) {
  const int n = 200000;
  const double sd = std::sqrt(v), lo = m - 12.0 * sd, hi = m + 12.0 * sd, dx = (hi - lo) / n;
  double z0 = 0.0, z1 = 0.0, z2 = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double f = lo + i * dx, wgt = (i == 0 || i == n) ? 0.5 : 1.0;
    const double p = wgt * std::exp(-0.5 * (f - m) * (f - m) / v) * 0.5 * std::erfc(-(c - f) / (s * std::sqrt(2.0)));
    z0 += p;
    z1 += p * f;
    z2 += p * f * f;
  }
  mean = z1 / z0;
  var = z2 / z0 - mean * mean;
}

TEST(CensoredSite, UndampedSiteTimesCavityHasTheTiltedMoments) {
  struct Case { double m, v, c, s; };
  for (const Case k : {Case{-80.0, 25.0, -93.0, 2.0}, Case{-90.0, 4.0, -93.0, 2.0}, Case{-100.0, 30.0, -93.0, 1.0},
                       Case{-70.0, 100.0, -93.0, 3.0}, Case{-93.0, 1.0, -93.0, 0.5}}) {
    // From no site, the posterior marginal is the cavity.
    const CensoredSite site = update_censored_site({}, k.m, k.v, k.c, k.s * k.s, 1.0);
    double tm = 0.0, tv = 0.0;
    tilted_moments(k.m, k.v, k.c, k.s, tm, tv);
    ASSERT_GT(site.tau, 0.0);
    const double post_tau = 1.0 / k.v + site.tau, post_mean = (k.m / k.v + site.nu) / post_tau;
    EXPECT_NEAR(post_mean, tm, 1e-6 * std::max(1.0, std::abs(tm))) << k.m << " " << k.v;
    EXPECT_NEAR(1.0 / post_tau, tv, 1e-6 * std::max(1.0, tv)) << k.m << " " << k.v;
    EXPECT_LT(post_mean, k.m);  // a poll without a reply says the signal is lower
  }
  // Far below the cutoff a censored reading says almost nothing, and the update stays finite.
  const CensoredSite deep = update_censored_site({}, -200.0, 4.0, -93.0, 4.0, 1.0);
  EXPECT_TRUE(std::isfinite(deep.tau) && std::isfinite(deep.nu));
  EXPECT_LT(deep.tau, 1e-6);
  // Far above it (the map is sure of a link that did not answer) it is finite and capped.
  const CensoredSite high = update_censored_site({}, 0.0, 1.0, -93.0, 0.01, 1.0);
  EXPECT_TRUE(std::isfinite(high.tau) && std::isfinite(high.nu));
  EXPECT_LE(high.tau, kMaxSiteTau);
}

std::vector<Reading> censored_of(const test::SyntheticWorld& w, std::size_t n, std::uint64_t seed, double cutoff) {
  std::mt19937_64 rng(seed);
  std::vector<Reading> out;
  for (std::size_t i = 0; i < n; ++i) {
    Reading r;
    r.pair = w.random_pair(rng);
    r.rssi_dbm = cutoff;
    r.censored = true;
    r.robot = 9;
    r.seq = static_cast<std::uint32_t>(i);
    out.push_back(r);
  }
  return out;
}

// The map's EP (parallel updates, damping, sweeps from CommMap's constants) against the same
// schedule run on the dense model: the sparse posterior with the sites as pseudo-readings is
// the dense one, so every site and every prediction agree.
TEST(CensoredEp, SitesAndPredictionsMatchTheDenseModelRunningTheSameSchedule) {
  test::SyntheticWorld w;
  const auto data = w.readings(50, 61);
  const double cutoff = -70.0;  // high enough that many of the box's pairs are near it
  const auto cens = censored_of(w, 25, 62, cutoff);
  for (KernelKind kernel : {KernelKind::kIsotropic, KernelKind::kReciprocal}) {
    ModelConfig cfg;
    cfg.kernel = kernel;
    cfg.mean = MeanKind::kMapAware;
    cfg.inducing = 12;
    cfg.local_correction = false;
    auto map = CommMap::create(cfg);
    for (const auto& r : data) ASSERT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
    for (const auto& r : cens) ASSERT_EQ(map->add(r), ReadingStore::AddResult::kAdded);
    ASSERT_EQ(map->store().size(), 50u);
    ASSERT_EQ(map->store().censored_size(), 25u);
    std::vector<LocationPair> z;
    for (std::size_t j = 0; j < 12; ++j) z.push_back(data[j * 4].pair);
    Hyperparameters h = test::test_hyper();
    ASSERT_TRUE(map->set_model(z, h));
    EXPECT_EQ(map->ep_sweeps(), static_cast<std::uint32_t>(CommMap::kEpColdSweeps));
    // The dense schedule: from no sites, kEpColdSweeps sweeps of parallel damped updates.
    std::vector<CensoredSite> sites(cens.size());
    auto dense_with = [&](const std::vector<CensoredSite>& s) {
      std::vector<test::DenseModel::Pseudo> ps;
      for (std::size_t i = 0; i < cens.size(); ++i)
        if (s[i].tau > 0.0) ps.push_back({cens[i].pair, s[i].nu / s[i].tau, 1.0 / s[i].tau});
      return test::DenseModel(map->config(), h, z, data, ps);
    };
    for (int sweep = 0; sweep < CommMap::kEpColdSweeps; ++sweep) {
      const test::DenseModel d = dense_with(sites);
      std::vector<CensoredSite> next(sites.size());
      for (std::size_t i = 0; i < cens.size(); ++i) {
        double m = 0.0, v = 0.0;
        d.predict(cens[i].pair, m, v);
        next[i] = update_censored_site(sites[i], m, v, cutoff, h.noise_var, CommMap::kEpDamping);
      }
      sites = next;
    }
    for (std::size_t i = 0; i < cens.size(); ++i) {
      EXPECT_NEAR(map->censored_site(i).tau, sites[i].tau, 1e-6 * std::max(1.0, sites[i].tau)) << i;
      EXPECT_NEAR(map->censored_site(i).nu, sites[i].nu, 1e-6 * std::max(1.0, std::abs(sites[i].nu))) << i;
    }
    const test::DenseModel d = dense_with(sites);
    std::mt19937_64 rng(63);
    for (int t = 0; t < 30; ++t) {
      const LocationPair q = w.random_pair(rng);
      double dm = 0.0, dv = 0.0;
      d.predict(q, dm, dv);
      const Prediction p = map->predict(q);
      EXPECT_NEAR(p.mean_dbm, dm, 1e-6) << to_string(kernel) << " " << t;
      EXPECT_NEAR(p.latent_var, dv, 1e-6) << to_string(kernel) << " " << t;
    }
    // The objective stays the readings' (what the fit maximises): the dense model without sites.
    const test::DenseModel plain(map->config(), h, z, data);
    EXPECT_NEAR(map->bound(), plain.objective(), 1e-6 * std::abs(plain.objective()));
  }
}

// EP runs after the fit, inside its budget: a DeadlineBudget spent by the fit leaves EP its one
// mandatory sweep (the silent polls still enter the posterior); an evaluation count, whose work
// EP's fixed schedule bounds anyway, leaves it the whole schedule.
TEST(CensoredEp, SweepsKeepTheFitsDeadline) {
  test::SyntheticWorld w;
  const auto data = w.readings(200, 64);
  const auto cens = censored_of(w, 60, 65, -70.0);
  ModelConfig cfg;
  cfg.inducing = 16;
  cfg.local_correction = false;
  auto timed = CommMap::create(cfg), counted = CommMap::create(cfg);
  for (const auto& r : data) { (void)timed->add(r); (void)counted->add(r); }
  for (const auto& r : cens) { (void)timed->add(r); (void)counted->add(r); }
  struct FakeClock { double t = 0.0; } clock;  // each look at the clock costs 0.25 s
  const DeadlineBudget budget([](const void* c) { auto* k = const_cast<FakeClock*>(static_cast<const FakeClock*>(c)); k->t += 0.25; return k->t; },
                              &clock, 2.0);
  ASSERT_TRUE(timed->fit(budget).fitted);
  EXPECT_EQ(timed->ep_sweeps(), 1u);
  // Past the limit by at most the first sweep's look at the clock and the one that stopped it.
  EXPECT_LE(clock.t, 2.5);
  ASSERT_TRUE(counted->fit(EvaluationBudget(8)).fitted);
  EXPECT_EQ(counted->ep_sweeps(), static_cast<std::uint32_t>(CommMap::kEpColdSweeps));
  // One sweep already moves the censored pairs' links down from the readings-only posterior.
  auto plain = CommMap::create(cfg);
  for (const auto& r : data) (void)plain->add(r);
  ASSERT_TRUE(plain->fit(EvaluationBudget(8)).fitted);
  double p_timed = 0.0, p_plain = 0.0, p_counted = 0.0;
  for (const auto& r : cens) {
    p_timed += timed->link_probability(r.pair, -70.0);
    p_plain += plain->link_probability(r.pair, -70.0);
    p_counted += counted->link_probability(r.pair, -70.0);
  }
  // Damped by half, one sweep goes part of the way the whole schedule goes.
  EXPECT_LT(p_timed, p_plain);
  EXPECT_LT(p_counted, p_timed);
  std::printf("mean P(link) at the %zu censored pairs: readings only %.3f, one EP sweep %.3f, %d sweeps %.3f\n", cens.size(),
              p_plain / cens.size(), p_timed / cens.size(), CommMap::kEpColdSweeps, p_counted / cens.size());
}

// Readings only between nearby robots, censored readings where polls across the building went
// unanswered: the map learns that those links are absent (P(link) falls) and its Brier score on
// the truth improves, while its predictions where readings are stay as they were.
TEST(CensoredEp, UnansweredPollsLowerTheLinkProbabilityWhereTheyWereTaken) {
  test::SyntheticWorld w;
  w.slope = 3.5;  // links die across the 40 m box
  const double cutoff = -93.0;
  std::mt19937_64 rng(71);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Reading> readings, silent;
  std::uint32_t seq = 0;
  while (readings.size() < 400) {
    Reading r;
    r.pair = w.random_pair(rng);
    r.rssi_dbm = w.truth(r.pair) + noise(rng);
    r.robot = 1;
    r.seq = seq++;
    if (r.rssi_dbm >= cutoff) {
      readings.push_back(r);
    } else if (silent.size() < 400) {
      r.rssi_dbm = cutoff;
      r.censored = true;
      silent.push_back(r);
    }
  }
  ASSERT_GT(silent.size(), 50u);
  ModelConfig cfg;
  cfg.inducing = 64;
  auto plain = CommMap::create(cfg);
  auto with = CommMap::create(cfg);
  for (const auto& r : readings) { plain->add(r); with->add(r); }
  for (const auto& r : silent) with->add(r);
  ASSERT_TRUE(plain->fit(EvaluationBudget(40)).fitted);
  ASSERT_TRUE(with->fit(EvaluationBudget(40)).fitted);
  EXPECT_GT(with->ep_sweeps(), 0u);
  double brier_plain = 0.0, brier_with = 0.0, p_silent_plain = 0.0, p_silent_with = 0.0;
  std::mt19937_64 trng(72);
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    const LocationPair q = w.random_pair(trng);
    const double y = w.truth(q) >= cutoff ? 1.0 : 0.0;
    const double a = plain->link_probability(q, cutoff), b = with->link_probability(q, cutoff);
    brier_plain += (a - y) * (a - y);
    brier_with += (b - y) * (b - y);
  }
  for (const auto& r : silent) {
    p_silent_plain += plain->link_probability(r.pair, cutoff);
    p_silent_with += with->link_probability(r.pair, cutoff);
  }
  brier_plain /= n;
  brier_with /= n;
  // Measured: Brier 0.0263 -> 0.0214, P(link) at the silent pairs 0.142 -> 0.089.
  EXPECT_LT(brier_with, 0.9 * brier_plain) << brier_with << " vs " << brier_plain;
  EXPECT_LT(p_silent_with, 0.75 * p_silent_plain) << p_silent_with << " vs " << p_silent_plain;
  std::printf("censored: Brier %.4f without, %.4f with %zu censored readings; mean P(link) at them %.3f -> %.3f\n",
              brier_plain, brier_with, silent.size(), p_silent_plain / static_cast<double>(silent.size()),
              p_silent_with / static_cast<double>(silent.size()));
}

TEST(CensoredEp, TheMapFileKeepsTheCensoredReadingsAndRebuildsTheSites) {
  test::SyntheticWorld w;
  const auto data = w.readings(200, 81);
  const auto cens = censored_of(w, 60, 82, -75.0);
  ModelConfig cfg;
  cfg.inducing = 32;
  auto map = CommMap::create(cfg);
  for (const auto& r : data) map->add(r);
  for (const auto& r : cens) map->add(r);
  ASSERT_TRUE(map->fit(EvaluationBudget(20)).fitted);
  const std::string path = ::testing::TempDir() + "censored.cmap";
  ASSERT_EQ(commap::test::error_text(save_map_file(path, *map, MapMeta{}, true)), "");
  auto back = CommMap::create(cfg);
  MapMeta meta;
  ASSERT_EQ(commap::test::error_text(load_map_file(path, *back, meta)), "");
  ASSERT_EQ(back->store().censored_size(), cens.size());
  EXPECT_TRUE(back->store().censored()[5].censored);
  EXPECT_EQ(back->store().censored()[5].seq, cens[5].seq);
  // Rebuilt from no sites with the cold schedule, where the fitted map's last posterior also
  // started from none: the same sites and predictions.
  std::mt19937_64 rng(83);
  for (int t = 0; t < 10; ++t) {
    const LocationPair q = w.random_pair(rng);
    EXPECT_NEAR(back->predict(q).mean_dbm, map->predict(q).mean_dbm, 1e-9);
    EXPECT_NEAR(back->predict(q).latent_var, map->predict(q).latent_var, 1e-9);
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace commap::estimation
