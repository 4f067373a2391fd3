// commap-sim's merged map and its scores.
#include "tools/commap-sim/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace commap::sim {

TeamMap::TeamMap(const estimation::ModelConfig& config, std::span<const TestPair> tests,
                 std::uint32_t first_evaluations, std::uint32_t evaluations, const CostModel& cost)
    : map_(estimation::CommMap::create(config)), tests_(tests), pairs_(tests.size()), mean_(tests.size()),
      var_(tests.size()), first_evaluations_(first_evaluations), evaluations_(evaluations), cost_(cost) {
  for (std::size_t i = 0; i < tests.size(); ++i) pairs_[i] = tests[i].pair;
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

Evaluation TeamMap::evaluate() {
  if (tests_.empty()) return {};
  map_->predict(pairs_, mean_, var_);
  return score(mean_, var_, tests_);
}

Evaluation score(std::span<const double> mean, std::span<const double> latent_var, std::span<const TestPair> tests) {
  Evaluation e;
  if (tests.empty() || mean.size() != tests.size() || latent_var.size() != tests.size()) return e;
  double se = 0.0, sd = 0.0;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    const double d = mean[i] - tests[i].truth_dbm;
    se += d * d;
    sd += std::sqrt(std::max(latent_var[i], 0.0));
  }
  e.rmse_db = std::sqrt(se / static_cast<double>(tests.size()));
  e.mean_std_db = sd / static_cast<double>(tests.size());
  return e;
}

}  // namespace commap::sim
