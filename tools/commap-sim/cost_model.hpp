// commap-sim's virtual-time cost of planning work. The simulator runs a node's job at once and
// hands its results back after the job's modelled cost, never its wall time, so a mission's
// course and its metrics do not depend on the machine or its load. The constants were
// calibrated once (tools/README.md, "commap-sim"), on one core of the 2-core development
// machine: CommMap::fit and pm_utility on simulated office readings, DistanceField::compute on
// the office map.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/node.hpp"
#include "hal/clock.hpp"

namespace commap::sim {

struct CostModel {
  // A GP data pass costs O(n M^2): seconds per (evaluation x reading x inducing^2).
  double fit_s = 4.0e-10;
  // PM utility of one candidate pair (two latent variances, vectorised over the M inducing
  // pairs): seconds per (candidate x inducing).
  double score_s = 1.1e-8;
  // One distance field (Dijkstra over the fine free space of the office map).
  double path_s = 0.010;
  // Fixed cost of any job (posting, bookkeeping, the hand-over).
  double job_s = 0.001;
};

// Seconds of one GP fit.
double fit_cost_s(const CostModel& m, std::uint32_t evaluations, std::size_t readings, int inducing);
// Seconds of a job, from its report.
double job_cost_s(const CostModel& m, const firmware::JobReport& r);
// As virtual-clock nanoseconds (rounded up, at least 1 ns).
hal::Nanos job_cost(const CostModel& m, const firmware::JobReport& r);

}  // namespace commap::sim
