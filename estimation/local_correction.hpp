// The local exact correction on top of the sparse map (README.md, "Local correction"): the
// residuals of the stored readings about the sparse map's mean, modelled as a second,
// short-lengthscale GP, predicted exactly from the k nearest readings of each query. The sparse
// model has too few inducing pairs for metre-scale structure in 4-D and calls it noise; this
// part learns it where readings are dense and, where they are not, adds its prior variance, so
// the map's uncertainty says what the map does not know. What the leave-one-out calls noise
// beyond the receiver's reading noise is structure the neighbours cannot resolve: latent
// variance at every query (README.md, "Unresolved structure").
//
// Fixed memory (all arrays inline, sized for ReadingStore::kCapacity), no allocation, bounded
// work: a query looks at the readings of a bounded set of grid cells and solves at most
// kNeighbours x kNeighbours.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "estimation/reading_store.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

struct LocalHyper {
  double lengthscale = 3.0;  // metres, in the pair space (both ends)
  double signal_var = 0.0;   // dB^2, the residual field's prior variance
  double noise_var = 1.0;    // dB^2, the readings' noise as the residuals see it
  // dB^2, the receiver's own reading noise: from repeated readings of the same pair when the
  // store holds enough of them, else the prior kReadingNoisePriorVar.
  double reading_noise_var = 0.0;
  // dB^2, noise_var beyond reading_noise_var: structure too short for the neighbours to resolve
  // (README.md, "Unresolved structure"), counted as latent variance at every query.
  double unresolved_var = 0.0;
  int duplicates = 0;  // readings with a repeat within kDuplicateRadius (the noise estimate's sample)
};

class LocalCorrection {
 public:
  // Neighbours per prediction (the exact solve is kNeighbours^2 kernel values and a Cholesky).
  static constexpr int kNeighbours = 24;
  // Readings whose leave-one-out predictions choose the hyperparameters: those whose (robot,
  // seq) ids hash lowest, so more readings leave most of them held out.
  static constexpr int kSubsample = 512;
  // Grid over the pairs' midpoints; at most this many cells.
  static constexpr int kMaxCells = 16384;
  // A query's neighbours lie within this many lengthscales (the kernel is below e^-8 beyond).
  static constexpr double kSearchLengthscales = 4.0;
  // Two readings of pairs this close (metres, pair space) are repeated polls of one place: half
  // their squared difference estimates the reading noise. At the shortest lengthscale of the
  // grid (1 m) the field decorrelates by 2 % over this distance.
  static constexpr double kDuplicateRadius = 0.2;
  // Repeats needed before the estimate replaces the prior (its relative sd is about 1/sqrt(n/2)).
  static constexpr int kMinDuplicates = 32;
  // The reading-noise prior without repeats: kInitialNoiseVar, the typical RSSI noise the sparse
  // map starts from (2 dB: 1 dB quantisation plus fast fading at rest).
  static constexpr double kReadingNoisePriorVar = kInitialNoiseVar;

  // Builds the index over `readings` with their residuals (reading minus the sparse mean) and
  // chooses the hyperparameters by leave-one-out on a subsample. `symmetric`: the field is
  // f(a, b) = f(b, a) (the reciprocal kernel's assumption). O(n + kSubsample * grid * k^3).
  void build(std::span<const Reading> readings, const double* residual, bool symmetric);
  void clear() { ready_ = false; n_ = 0; held_count_ = 0; }
  bool ready() const { return ready_; }
  const LocalHyper& hyper() const { return hyper_; }
  // The ids (reading_key) of the readings the last build held out, ascending by their hash.
  std::span<const std::uint64_t> held_out() const { return {held_keys_, held_count_}; }
  // The correction's mean and latent variance at q (0 and 0 when not ready): the resolved
  // field's posterior plus the unresolved variance.
  void predict(const LocationPair& q, double& mean, double& var) const;

 private:
  // Up to kNeighbours readings nearest to (m, h) within `radius` (skipping index `exclude`),
  // sorted by distance; returns how many.
  int neighbours(const double q[4], double radius, std::size_t exclude, std::uint32_t* idx, double* d2) const;
  // Kernel between stored readings / a query and a stored reading (unit variance).
  double kern(const double a[4], const double b[4], double inv2l2) const;
  // The unit-variance kernel among the k neighbours (lower triangle of a, leading dimension
  // kNeighbours) and between them and the query (ks).
  void fill(const double q[4], const std::uint32_t* idx, int k, double inv2l2, double* a, double* ks) const;
  int cell_of(double mx, double my) const;
  // Half the mean squared residual difference of readings with a repeat within
  // kDuplicateRadius; sets hyper_.duplicates. O(n) bounded ring searches.
  double duplicate_noise_var();

  bool ready_ = false;
  bool symmetric_ = true;
  std::size_t n_ = 0;
  LocalHyper hyper_;
  // Readings in cell order: (midpoint x, y, half-difference x, y) and residual.
  double pts_[ReadingStore::kCapacity][4] = {};
  double res_[ReadingStore::kCapacity] = {};
  std::uint32_t cell_start_[kMaxCells + 1] = {};
  std::uint32_t order_tmp_[ReadingStore::kCapacity] = {};
  // Build's work space: (id hash, index) of the lowest hashes, then the held-out readings' slots.
  std::uint64_t held_[kSubsample] = {};
  std::uint64_t held_keys_[kSubsample] = {};
  std::size_t held_count_ = 0;
  double x0_ = 0.0, y0_ = 0.0, cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
};

}  // namespace commap::estimation
