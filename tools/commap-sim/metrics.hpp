// commap-sim's metrics: the team's merged map (an estimation::CommMap owned by the simulator,
// the union of every robot's readings by (robot, seq)), refitted with a fixed evaluation budget
// and scored on the world's test pairs against the noiseless model, and the rows of
// metrics.csv. Sized at construction; merge, refit and evaluate never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "estimation/comm_map.hpp"
#include "planning/occupancy_grid.hpp"
#include "tools/commap-sim/cost_model.hpp"
#include "tools/commap-sim/sim_world.hpp"
#include "tools/commap-sim/test_pair_pieces.hpp"

namespace commap::sim {

struct Evaluation {
  double rmse_db = 0.0;      // sqrt(mean (predicted mean - truth)^2) over all test pairs (the seed's metric)
  double mean_std_db = 0.0;  // mean over the test pairs of the latent predictive std sqrt(var f)
  double cover95 = 0.0;      // share of the test pairs whose truth is within mean +- 1.96 latent std
  // Brier score of P(link both ways) against the truth's link (truth >= the cutoff), when asked
  // for (a second prediction of every pair, reversed, but for the reciprocal kernel); NaN otherwise.
  double brier = std::numeric_limits<double>::quiet_NaN();
  // The RMSE over the test pairs with a link (truth >= the cutoff), when a cutoff is given;
  // NaN otherwise or when no test pair has a link.
  double rmse_link_db = std::numeric_limits<double>::quiet_NaN();
};

struct RefitOutcome {
  estimation::FitReport report;
  double modelled_s = 0.0;  // the cost model's seconds for it (metrics.csv's fit_s)
  double wall_s = 0.0;      // measured (summary.json only)
};

struct MetricsRow {
  double t_s = 0.0;
  double rmse_db = 0.0;
  double mean_std_db = 0.0;
  double cover95 = 0.0;
  std::size_t readings = 0;
  double rmse_link_db = std::numeric_limits<double>::quiet_NaN();  // over the test pairs with a link
  double brier = std::numeric_limits<double>::quiet_NaN();         // P(link both ways) against the truth's link
  double distance_m = 0.0;  // the team's mean per robot
  double fit_s = 0.0;       // modelled cost of the last refit
};

class TeamMap {
 public:
  // `tests` must outlive the map. The first fit gets first_evaluations (a cold start), every
  // later one evaluations (warm-started from the previous).
  TeamMap(const estimation::ModelConfig& config, std::span<const TestPair> tests, std::uint32_t first_evaluations,
          std::uint32_t evaluations, const CostModel& cost = {});

  // Gives a map-aware team map the wall pieces of `grid` (the map the robots are given), which
  // it learns per-piece offsets for (estimation/README.md, "Wall pieces"); another mean: no-op.
  // Call before the first refit (it allocates the labels).
  void use_wall_pieces(const planning::OccupancyGrid& grid);

  // Adds the readings not already held; returns how many were new.
  std::size_t merge(std::span<const estimation::Reading> readings) { return map_->merge(readings); }
  RefitOutcome refit();
  // Scores the current posterior (the prior before the first fit); with link_threshold_dbm
  // finite, also the RMSE over the pairs with a link and the Brier score of the link
  // probability at that threshold.
  Evaluation evaluate(double link_threshold_dbm = std::numeric_limits<double>::quiet_NaN());

  const estimation::CommMap& map() const { return *map_; }
  std::size_t readings() const { return map_->store().size(); }
  std::uint32_t fits() const { return fits_; }
  double total_wall_s() const { return total_wall_s_; }

 private:
  // Declared before the map, so destroyed after it (the map keeps a pointer).
  std::unique_ptr<TestPairPieces> pieces_;
  std::unique_ptr<estimation::CommMap> map_;
  std::span<const TestPair> tests_;
  std::vector<estimation::LocationPair> pairs_, reversed_;
  std::vector<double> mean_, var_, mean_rev_, var_rev_;
  std::uint32_t first_evaluations_, evaluations_;
  CostModel cost_;
  std::uint32_t fits_ = 0;
  double total_wall_s_ = 0.0;
};

// Scores predictions against truth (equal lengths, not empty); rmse_link_db over the tests whose
// truth is at or above link_threshold_dbm when it is finite.
Evaluation score(std::span<const double> mean, std::span<const double> latent_var, std::span<const TestPair> tests,
                 double link_threshold_dbm = std::numeric_limits<double>::quiet_NaN());
// The Brier score of P(link both ways) (tools/lib/link_score.hpp, as commap-map score has it)
// against the truth's link (truth >= threshold); NaN for no tests or unequal lengths.
double link_brier(std::span<const double> mean, std::span<const double> var, std::span<const double> mean_rev,
                  std::span<const double> var_rev, std::span<const TestPair> tests, double threshold_dbm);

}  // namespace commap::sim
