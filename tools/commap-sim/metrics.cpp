// commap-sim's merged map and its scores.
#include "tools/commap-sim/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "tools/lib/link_score.hpp"

namespace commap::sim {

TeamMap::TeamMap(const estimation::ModelConfig& config, std::span<const TestPair> tests,
                 std::uint32_t first_evaluations, std::uint32_t evaluations, const CostModel& cost)
    : map_(estimation::CommMap::create(config)), tests_(tests), pairs_(tests.size()), mean_(tests.size()),
      var_(tests.size()), mean_rev_(tests.size()), var_rev_(tests.size()), first_evaluations_(first_evaluations), evaluations_(evaluations), cost_(cost) {
  reversed_.resize(tests.size());
  for (std::size_t i = 0; i < tests.size(); ++i) {
    pairs_[i] = tests[i].pair;
    reversed_[i] = {tests[i].pair.dst, tests[i].pair.src, tests[i].pair.walls};
  }
}

void TeamMap::use_wall_pieces(const planning::OccupancyGrid& grid) {
  if (map_->config().mean != estimation::MeanKind::kMapAware) return;
  pieces_ = std::make_unique<TestPairPieces>(grid, pairs_);
  map_->set_wall_pieces(pieces_.get());
}

RefitOutcome TeamMap::refit() {
  RefitOutcome o;
  // A fixed number of evaluations, never a deadline: the same readings give the same map.
  const estimation::EvaluationBudget budget(fits_ == 0 ? first_evaluations_ : evaluations_);
  const auto t0 = std::chrono::steady_clock::now();
  o.report = map_->fit(budget);
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.report.fitted) {
    ++fits_;
    o.modelled_s = fit_cost_s(cost_, o.report.evaluations, o.report.readings, o.report.inducing);
  }
  total_wall_s_ += o.wall_s;
  return o;
}

Evaluation TeamMap::evaluate(double link_threshold_dbm) {
  if (tests_.empty()) return {};
  map_->predict(pairs_, mean_, var_);
  Evaluation e = score(mean_, var_, tests_, link_threshold_dbm);
  if (std::isfinite(link_threshold_dbm)) {
    // Under the reciprocal kernel (b, a) has the prediction of (a, b): the kernel, the mean's
    // features, the wall pieces and the local correction are all symmetric.
    if (map_->config().kernel == estimation::KernelKind::kReciprocal) {
      e.brier = link_brier(mean_, var_, mean_, var_, tests_, link_threshold_dbm);
    } else {
      map_->predict(reversed_, mean_rev_, var_rev_);
      e.brier = link_brier(mean_, var_, mean_rev_, var_rev_, tests_, link_threshold_dbm);
    }
  }
  return e;
}

Evaluation score(std::span<const double> mean, std::span<const double> latent_var, std::span<const TestPair> tests,
                 double link_threshold_dbm) {
  Evaluation e;
  if (tests.empty() || mean.size() != tests.size() || latent_var.size() != tests.size()) return e;
  double se = 0.0, sd = 0.0, se_link = 0.0;
  std::size_t in95 = 0, links = 0;
  const bool by_link = std::isfinite(link_threshold_dbm);
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const double d = mean[i] - tests[i].truth_dbm, s = std::sqrt(std::max(latent_var[i], 0.0));
    se += d * d;
    if (by_link && tests[i].truth_dbm >= link_threshold_dbm) {
      se_link += d * d;
      ++links;
    }
    sd += s;
    in95 += std::fabs(d) <= 1.96 * s ? 1 : 0;
  }
  const double n = static_cast<double>(tests.size());
  e.rmse_db = std::sqrt(se / n);
  e.mean_std_db = sd / n;
  e.cover95 = static_cast<double>(in95) / n;
  if (links > 0) e.rmse_link_db = std::sqrt(se_link / static_cast<double>(links));
  return e;
}

double link_brier(std::span<const double> mean, std::span<const double> var, std::span<const double> mean_rev,
                  std::span<const double> var_rev, std::span<const TestPair> tests, double threshold_dbm) {
  const std::size_t n = tests.size();
  if (n == 0 || mean.size() != n || var.size() != n || mean_rev.size() != n || var_rev.size() != n)
    return std::numeric_limits<double>::quiet_NaN();
  double b = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double p = tools::link_probability_both_ways(mean[i], var[i], mean_rev[i], var_rev[i], threshold_dbm);
    const double y = tests[i].truth_dbm >= threshold_dbm ? 1.0 : 0.0;
    b += (p - y) * (p - y);
  }
  return b / static_cast<double>(n);
}

}  // namespace commap::sim
