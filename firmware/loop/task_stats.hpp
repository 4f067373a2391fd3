// Timing statistics of one task in fixed memory: runs, min, mean and max, p50 and p99 from a
// log-spaced histogram (each bin 1/8 of an octave wide, so a percentile is within 9 % of the
// truth), overruns (a run over its budget) and slips (a run later than due by a loop period).
#pragma once

#include <array>
#include <cstdint>

namespace commap::firmware {

class TaskStats {
 public:
  // Bins cover 1/8-octave steps from 100 ns up to 100 ns * 2^(kBins/8) = 1.7 minutes.
  static constexpr int kBins = 8 * 30;
  static constexpr std::int64_t kFirstBinNs = 100;

  void record(std::int64_t elapsed_ns, bool over_budget);
  void slip() { ++slips_; }

  std::uint64_t runs() const { return runs_; }
  std::uint64_t overruns() const { return overruns_; }
  std::uint64_t slips() const { return slips_; }
  std::int64_t min_ns() const { return runs_ ? min_ns_ : 0; }
  std::int64_t max_ns() const { return max_ns_; }
  double mean_ns() const { return runs_ ? static_cast<double>(sum_ns_) / static_cast<double>(runs_) : 0.0; }
  // The q-quantile (0 < q < 1) of the recorded times: the upper edge of the bin that holds it,
  // clamped to [min, max]; 0 when nothing was recorded.
  std::int64_t quantile_ns(double q) const;

  static int bin_of(std::int64_t ns);
  static std::int64_t upper_edge_ns(int bin);

 private:
  std::array<std::uint32_t, kBins> hist_{};
  std::uint64_t runs_ = 0, overruns_ = 0, slips_ = 0;
  std::int64_t min_ns_ = 0, max_ns_ = 0;
  std::int64_t sum_ns_ = 0;
};

}  // namespace commap::firmware
