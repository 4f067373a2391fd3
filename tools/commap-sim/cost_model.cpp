// commap-sim's virtual-time cost model.
#include "tools/commap-sim/cost_model.hpp"

#include <algorithm>
#include <cmath>

namespace commap::sim {

double fit_cost_s(const CostModel& m, std::uint32_t evaluations, std::size_t readings, int inducing) {
  const double mm = static_cast<double>(inducing) * static_cast<double>(inducing);
  return m.fit_s * static_cast<double>(evaluations) * static_cast<double>(readings) * mm;
}

double job_cost_s(const CostModel& m, const firmware::JobReport& r) {
  double s = m.job_s;
  if (r.fitted) s += fit_cost_s(m, r.evaluations, r.readings, r.inducing);
  s += m.score_s * static_cast<double>(std::max(r.candidates_scored, 0)) * static_cast<double>(std::max(r.inducing, 1));
  s += m.path_s * static_cast<double>(std::max(r.paths, 0));
  return s;
}

hal::Nanos job_cost(const CostModel& m, const firmware::JobReport& r) {
  const double ns = std::ceil(job_cost_s(m, r) * 1e9);
  return std::max<hal::Nanos>(1, static_cast<hal::Nanos>(std::min(ns, 1e15)));
}

}  // namespace commap::sim
