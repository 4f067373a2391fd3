// k-means over the readings' location pairs in the kernel's scaled coordinates: where the fit
// puts the inducing pairs before it moves them up the bound. Fixed buffers, no allocation.
#pragma once

#include <span>

#include "estimation/eigen_config.hpp"
#include "estimation/pair_kernel.hpp"
#include "estimation/reading_store.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

class PairKMeans {
 public:
  // Lloyd iterations per fit: the fit refreshes the pairs at every call, warm-started, and the
  // inducing-pair steps refine them against the bound afterwards, so a few suffice.
  static constexpr int kIterations = 8;

  // Places min(target, n) centres over the n readings, in metres, into z. Warm start: the
  // `current` pairs already in z when their number equals the target, else k-means++ seeding
  // (deterministic, from n). Empty clusters are re-seeded at the reading farthest from its
  // centre. O(n M) per iteration. For the reciprocal kernel (a, b) and (b, a) are one point:
  // distances are the smaller of the two orientations', and a reading joins its centre in the
  // nearer orientation, so no two centres end up as one pair and its reverse.
  void run(std::span<const Reading> data, const PairKernel& kernel, int target, int current, MatZ& z);

 private:
  template <bool kSwap>
  double squared_distance(int i, const double* centre) const;
  double pts_[kInputDim][ReadingStore::kCapacity] = {};  // the scaled readings
  double nearest_[ReadingStore::kCapacity] = {};         // k-means++: distance to the nearest centre
  MatZ centres_;                                         // scaled, one column each
  Eigen::Matrix<double, kInputDim + 1, Eigen::Dynamic, Eigen::ColMajor, kInputDim + 1, kMaxInducing> sums_;  // coordinates, count
};

}  // namespace commap::estimation
