// Per-wall-piece attenuation offsets on top of the sparse map (README.md, "Wall pieces"): the
// map-aware mean charges every wall the same loss, but real walls range from drywall (2 dB) to
// concrete (10 dB). After the sparse fit, a ridge regression of the readings' residuals about
// the sparse mean on how often each reading's segment crosses each wall piece learns one offset
// per piece, shrunk to 0 (the common wall loss) where few readings cross it.
//
// estimation/ never looks at a map: the caller gives a WallPieceLookup (the tools implement it
// with planning/wall_pieces.hpp). Fixed memory (all arrays inline), no allocation, bounded work:
// each reading touches at most kMaxCrossed pieces, and the conjugate-gradient solves stop after
// kMaxIterations.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "estimation/reading_store.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

// Which wall pieces of the known map the segment of a pair crosses: one entry per crossing,
// a piece crossed twice listed twice, the same for (a, b) and (b, a). Returns how many entries
// it wrote (at most out.size()). Must not allocate (it runs in predictions).
struct WallPieceLookup {
  virtual ~WallPieceLookup() = default;
  virtual int crossed(const LocationPair& x, std::span<std::uint16_t> out) const = 0;
};

class WallOffsets {
 public:
  // Pieces with a label at or above this are ignored (no offset, no variance).
  static constexpr int kMaxPieces = 8192;
  // Crossings per reading kept (the first along the segment).
  static constexpr int kMaxCrossed = 8;
  // Conjugate-gradient iterations per solve at most (a ridge on <= kMaxPieces unknowns whose
  // normal matrix is diagonally dominant converges in tens).
  static constexpr int kMaxIterations = 200;
  // The prior variances of an offset (dB^2) the held-out choice tries; 0 = no offsets.
  static constexpr double kTau2[] = {0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0};
  static constexpr int kNumTau2 = sizeof(kTau2) / sizeof(kTau2[0]);
  // Folds of the cross-validation that chooses tau^2 (reading i is in fold i % kFolds).
  static constexpr int kFolds = 5;

  // How build chooses tau^2. kChoose: by the cross-validated squared error over kTau2 (kFolds
  // folds, 7 x 5 solves), then the fit on all. kKeep: the previous choice (no offsets stays no
  // offsets), its 5 out-of-fold solves and the fit on all started from the previous fit on all:
  // a warm refit of the map (a few percent more readings on the same hyperparameters) keeps its
  // choice, as its hyperparameters keep theirs, at 6 warm-started solves instead of 36
  // (README.md, "Wall pieces"). kKeep before any kChoose build chooses.
  enum class Tau2 : std::uint8_t { kChoose, kKeep };

  // Learns the offsets from `residual` (reading minus the sparse mean) of `readings`, with the
  // readings' noise variance `noise_var` (the sparse fit's) and at most `max_crossed` crossings
  // per reading (the mean's wall cap): tau^2 as `tau2` says, then the fit on all. Not ready
  // when no reading crosses a piece, or when no tau^2 > 0 beats no offsets out of fold. A kKeep
  // build reuses the crossings of a reading the previous build saw at the same index (same
  // pair, lookup and cap) instead of walking its segment again.
  void build(std::span<const Reading> readings, const double* residual, const WallPieceLookup& lookup,
             double noise_var, int max_crossed, Tau2 tau2 = Tau2::kChoose);
  void clear() { ready_ = false; n_ = 0; pieces_ = 0; var_tau2_ = 0.0; }
  // The offsets' means (a tau^2 > 0 chosen): the mean of predict() is 0 otherwise.
  bool ready() const { return ready_; }
  // predict() gives a variance: after any build (no offsets chosen included: the pieces still
  // vary about the common loss, by var_tau2()).
  bool has_variance() const { return var_tau2_ > 0.0; }
  // The prior variance of an offset as predict()'s variance uses it: kWallPiecePriorVar shrunk
  // towards the chosen tau^2 (0 for no offsets) by the pieces crossed,
  // (w0 kWallPiecePriorVar + P tau^2) / (w0 + P), w0 = kWallPiecePriorWeight (model_prior.hpp).
  double var_tau2() const { return var_tau2_; }

  // The summed offsets of stored reading i (its crossings as build saw them).
  double fitted(std::size_t i) const;
  // The same from the offsets fitted without reading i's fold, at the chosen tau^2: what the
  // offsets predict of a reading they have not seen. The local correction is built on the
  // residuals after these: after the in-sample sums, pieces crossed by a few readings would
  // have absorbed those readings' shadowing and noise, and the correction would find the
  // residual field, and its own variance, too small (README.md, "Wall pieces").
  double out_of_fold(std::size_t i) const { return i < n_ && ready_ ? oof_best_[i] : 0.0; }
  // The summed offsets of the pieces q crosses (0 when not ready) and their variance (diagonal
  // approximation of the offsets' posterior at var_tau2(); a piece no reading crossed adds
  // var_tau2() itself). 0 and 0 before a build.
  void predict(const LocationPair& q, const WallPieceLookup& lookup, int max_crossed, double& mean,
               double& var) const;

  // ---- inspection ----
  double tau2() const { return tau2_; }
  double offset(int piece) const { return piece >= 0 && piece < kMaxPieces ? w_[piece] : 0.0; }
  // The posterior variance of one offset (dB^2), diagonal approximation at var_tau2().
  double offset_var(int piece) const;
  // Crossings of a piece by the readings (the diagonal of X'X).
  double crossings(int piece) const { return piece >= 0 && piece < kMaxPieces ? diag_[piece] : 0.0; }
  // One more than the highest piece label a reading crosses (the span the solves cover).
  int pieces_seen() const { return pieces_; }
  // Pieces at least one reading crosses.
  int pieces_crossed() const {
    int c = 0;
    for (int p = 0; p < pieces_; ++p) c += diag_[p] > 0.0 ? 1 : 0;
    return c;
  }
  int iterations() const { return iterations_; }
  // CG iterations of every solve of the last build, and the readings whose segments it walked
  // (the others' crossings were cached).
  int total_iterations() const { return total_iterations_; }
  std::size_t walked() const { return walked_; }
  // The out-of-fold sum of squared residuals at each kTau2 (for tests and the README).
  double cv_sse(int k) const { return sse_[k]; }

 private:
  // Solves (X'X + lambda I) w = X'r over the readings with use(i) by Jacobi-preconditioned CG;
  // returns the iterations taken.
  // Starts from x0 (kMaxPieces entries; those of new pieces are 0) or from 0 when x0 is null.
  template <class Use>
  int solve(double lambda, Use use, const double* x0);
  // The solves at one tau^2 > 0 without each fold, started from x0 (or 0): each reading's
  // out-of-fold sum into oof_.
  void out_of_fold_sums(double tau2, const double* x0);

  bool ready_ = false;
  std::size_t n_ = 0;
  double noise_var_ = 1.0, tau2_ = 0.0;
  double var_tau2_ = 0.0;  // var_tau2(): set by every build
  int pieces_ = 0;      // highest piece label seen + 1
  int iterations_ = 0;  // of the final solve
  int total_iterations_ = 0;
  std::size_t walked_ = 0;
  bool chosen_ = false;       // a kChoose build chose chosen_tau2_ (0: no offsets)
  double chosen_tau2_ = 0.0;
  // The crossings cache: who computed cross_ (lookup, cap) and of which pair (a hash of its
  // coordinates per reading).
  const WallPieceLookup* cached_lookup_ = nullptr;
  int cached_cap_ = -1;
  std::size_t cached_n_ = 0;
  std::uint64_t key_[ReadingStore::kCapacity] = {};
  double sse_[kNumTau2] = {};
  // Each reading's crossings (labels below kMaxPieces) and its residual.
  std::uint16_t cross_[ReadingStore::kCapacity][kMaxCrossed] = {};
  std::uint8_t ncross_[ReadingStore::kCapacity] = {};
  double res_[ReadingStore::kCapacity] = {};
  double xv_[ReadingStore::kCapacity] = {};  // X v, work space
  double oof_[ReadingStore::kCapacity] = {}, oof_best_[ReadingStore::kCapacity] = {};  // out-of-fold sums
  // Per piece: the offsets, diag of X'X over all readings, and the CG work space.
  double w_[kMaxPieces] = {}, diag_[kMaxPieces] = {}, d_use_[kMaxPieces] = {};
  double w_all_[kMaxPieces] = {};  // the last fit on all readings: the warm start of the next
  double b_[kMaxPieces] = {}, r_[kMaxPieces] = {}, z_[kMaxPieces] = {}, p_[kMaxPieces] = {}, ap_[kMaxPieces] = {};
};

}  // namespace commap::estimation
