// Fixed-memory task timing statistics (see task_stats.hpp).
#include "firmware/loop/task_stats.hpp"

#include <algorithm>
#include <cmath>

namespace commap::firmware {

int TaskStats::bin_of(std::int64_t ns) {
  if (ns <= kFirstBinNs) return 0;
  const int b = static_cast<int>(std::ceil(8.0 * std::log2(static_cast<double>(ns) / kFirstBinNs)));
  return std::clamp(b, 0, kBins - 1);
}

std::int64_t TaskStats::upper_edge_ns(int bin) {
  return static_cast<std::int64_t>(std::llround(kFirstBinNs * std::exp2(bin / 8.0)));
}

void TaskStats::record(std::int64_t elapsed_ns, bool over_budget) {
  if (elapsed_ns < 0) elapsed_ns = 0;
  if (runs_ == 0 || elapsed_ns < min_ns_) min_ns_ = elapsed_ns;
  max_ns_ = std::max(max_ns_, elapsed_ns);
  sum_ns_ += elapsed_ns;
  ++runs_;
  ++hist_[static_cast<std::size_t>(bin_of(elapsed_ns))];
  if (over_budget) ++overruns_;
}

std::int64_t TaskStats::quantile_ns(double q) const {
  if (runs_ == 0) return 0;
  const double target = q * static_cast<double>(runs_);
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += hist_[static_cast<std::size_t>(b)];
    if (static_cast<double>(seen) >= target && seen > 0)
      return std::clamp(upper_edge_ns(b), min_ns_, max_ns_);
  }
  return max_ns_;
}

}  // namespace commap::firmware
