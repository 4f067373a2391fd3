// The communication map: a sparse variational GP (Titsias VFE) over location pairs with M
// inducing pairs, fixed memory, bounded anytime fitting and batched prediction. It composes the
// kernel (pair_kernel.hpp), the VFE model (vfe.hpp), k-means (pair_kmeans.hpp) and the
// optimisers (line_search.hpp, adam.hpp). See README.md for the model.
//
// A CommMap is large (23.9 MB: the reading store, M x M matrices for M up to 256, the wall
// offsets' 2.1 MB and the local correction's index, all inline). Create it once, at initialisation, with CommMap::create();
// afterwards add, fit, refresh, predict and pm_utility never allocate. Its Eigen products keep
// their blocking buffers on the stack: give the calling thread at least 4 MiB of stack (tested).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "estimation/eigen_config.hpp"
#include "common/result.hpp"
#include "estimation/adam.hpp"
#include "estimation/budget.hpp"
#include "estimation/censored_site.hpp"
#include "estimation/local_correction.hpp"
#include "estimation/model_prior.hpp"
#include "estimation/pair_kernel.hpp"
#include "estimation/pair_kmeans.hpp"
#include "estimation/reading_store.hpp"
#include "estimation/types.hpp"
#include "estimation/vfe.hpp"
#include "estimation/wall_offsets.hpp"

namespace commap::estimation {

struct Prediction {
  double mean_dbm = 0.0;
  double latent_var = 0.0;  // variance of f(x); add noise_var for a new noisy reading
};

// Which path a fit takes (README.md, "Warm refits").
//  - kFull: k-means over all readings (warm-started from the previous pairs), the lengthscale
//    search from the previous optimum, then ModelConfig::inducing_steps Adam steps on the pairs
//    and lengthscales: the fit as it always was.
//  - kWarm: keeps the inducing pairs and starts from the previous optimum, whose sums add() has
//    kept current: the first evaluation is the closed-form inner optimum on those sums (no data
//    pass), then FitOptions::warm_steps Adam steps continuing the previous fit's Adam state (a
//    gradient pass and a bound pass each). Falls back to kFull when there is no previous fitted
//    state to continue (never fitted, M changed, set_model/bound_at since, a failed factorisation).
//  - kAuto (what fit(budget) does): kWarm when it can, some readings arrived since the last fit,
//    and the readings since the last full fit are at most warm_growth times the readings that fit
//    saw; otherwise kFull. A refit without new readings is full: there is nothing new to follow,
//    so the caller asks for more optimisation. kAuto's full fit also keeps the previous state
//    (re-solved on the current sums, no data pass) if the full fit ends below it, as one cut
//    short by a tight budget can (FitReport::kept_previous).
enum class FitMode : std::uint8_t { kAuto = 0, kFull = 1, kWarm = 2 };
struct FitOptions {
  FitMode mode = FitMode::kAuto;
  // kAuto: a full fit once the store has grown by more than this fraction since the last full
  // fit, so k-means and the lengthscale search follow the data as it grows (with 100 readings a
  // replanning, every 13 refits at 5400 readings).
  double warm_growth = 0.25;
  // Adam steps of a warm fit (each a gradient pass and a bound pass); at most
  // ModelConfig::inducing_steps (0 there: a warm fit only re-solves s2, sn2 and beta).
  int warm_steps = 1;
};

struct FitReport {
  bool fitted = false;             // false only when there are no readings
  bool warm = false;               // the fit took the warm path (FitMode)
  bool kept_previous = false;      // kAuto's full fit ended below the previous state, which it kept
  bool moved_pairs = false;        // the warm fit re-placed the inducing pairs first (new readings out of their reach)
  std::uint32_t evaluations = 0;   // bound evaluations (data passes; a warm fit's first needs none) done
  double bound = 0.0;              // the VFE bound at the returned parameters
  int inducing = 0;                // M used
  std::size_t readings = 0;        // n
};

class CommMap {
 public:
  explicit CommMap(const ModelConfig& config);
  static std::unique_ptr<CommMap> create(const ModelConfig& config) { return std::make_unique<CommMap>(config); }
  CommMap(const CommMap&) = delete;
  CommMap& operator=(const CommMap&) = delete;

  // ---- data ----
  // Stores the reading and, once inducing pairs exist (after the first fit), adds it to the
  // sufficient statistics in O(M^2). The posterior used by predict() changes only at refresh()
  // or fit().
  ReadingStore::AddResult add(const Reading& r);
  // Adds every reading of `other` (or of the span) not already here; returns how many were new.
  std::size_t merge(const CommMap& other);
  std::size_t merge(std::span<const Reading> readings);

  // ---- fitting ----
  // Full path: chooses inducing pairs (k-means over the readings, warm-started from the previous
  // ones), then maximises the bound over the hyperparameters, warm-started from the previous fit:
  // a line search on the log-lengthscale(s), each step one pass over the readings, with signal
  // variance, noise variance and mean parameters solved on the fixed sums at every step, then
  // Adam steps on the pairs. Warm path (FitMode): keeps the pairs and continues from the
  // previous optimum. Asks `budget` before each pass and returns the best parameters found.
  // Then builds the posterior.
  // fit(budget) is fit(budget, FitOptions{}): the path chosen by FitMode::kAuto.
  FitReport fit(const Budget& budget);
  FitReport fit(const Budget& budget, const FitOptions& options);
  FitReport fit(const Budget& budget, FitMode mode) {
    FitOptions options;
    options.mode = mode;
    return fit(budget, options);
  }
  // Whether fit(budget, options) would now take the warm path.
  bool fits_warm(const FitOptions& options = FitOptions{}) const;
  // Rebuilds the posterior from the current sums with the current hyperparameters (O(M^3)), so
  // readings added since the last fit or refresh enter predictions. False if never fitted.
  bool refresh();
  bool ready() const { return posterior_ready_; }
  // Readings added since the posterior was built.
  std::size_t pending_readings() const { return store_.size() - posterior_readings_; }

  // ---- prediction (without a posterior, i.e. !ready(), they return the prior) ----
  Prediction predict(const LocationPair& x) const;
  // mean.size() and latent_var.size() must equal pairs.size().
  void predict(std::span<const LocationPair> pairs, std::span<double> mean, std::span<double> latent_var) const;
  // The PM utility of each candidate pair (a, b): latent variance of (a, b) plus that of (b, a),
  // of the sparse map (beta's share included) and the wall offsets (with wall pieces): the local
  // correction is left out to keep 10000 pairs within the planner's 20 ms (README.md, "Local
  // correction"). predict() includes it.
  void pm_utility(std::span<const LocationPair> pairs, std::span<double> utility) const;
  // P(signal above threshold_dbm) under the predictive distribution; with_noise adds the
  // reading noise (the chance that a reading there would exceed the threshold).
  double link_probability(const LocationPair& x, double threshold_dbm, bool with_noise = false) const;
  double prior_mean(const LocationPair& x) const;
  // The prior variance of f(x) (dB^2). Not the same everywhere under the reciprocal kernel:
  // f(a, a) is its own reverse, so its prior variance is twice that of a pair far apart.
  double prior_latent_var(const LocationPair& x) const;
  // The prior variance of the field g(x) alone, s2 k0(x, x): prior_latent_var without beta's
  // share. The planners' yardstick for a pair's variance (firmware/node_jobs.cpp): it evens out
  // the reciprocal kernel's larger prior at short pairs without beta's prior, whose path-loss
  // term (10 log10 d)^2 would favour short pairs for their shortness alone.
  double prior_field_var(const LocationPair& x) const;

  // ---- inspection ----
  const ModelConfig& config() const { return config_; }
  const Hyperparameters& hyper() const { return hyper_; }
  int inducing_count() const { return m_; }
  LocationPair inducing_pair(int j) const;
  const ReadingStore& store() const { return store_; }
  double bound() const { return bound_; }
  std::uint32_t total_evaluations() const { return total_evaluations_; }
  std::uint32_t fits() const { return fits_; }
  // Factorisation failures (K_uu or B not positive definite even with jitter) seen by fits.
  std::uint32_t numeric_failures() const { return numeric_failures_; }
  // The local exact correction (local_correction.hpp): built with the posterior when
  // ModelConfig::local_correction is on; predict() and link_probability() include it,
  // pm_utility() does not (README.md, "Local correction").
  const LocalCorrection& local_correction() const { return local_; }
  // EP over the censored readings: the sites (store().censored() order) and the sweeps the
  // last posterior took (0 without censored readings).
  const CensoredSite& censored_site(std::size_t i) const { return sites_[i]; }
  std::uint32_t ep_sweeps() const { return ep_sweeps_; }
  // EP's schedule: damping of every site update; sweeps when most sites are new (cold) and
  // when the sites continue the previous posterior's (warm).
  static constexpr double kEpDamping = 0.5;
  static constexpr int kEpColdSweeps = 8, kEpWarmSweeps = 3;

  // ---- wall pieces (README.md, "Wall pieces") ----
  // The wall pieces of the known map (not owned; must outlive its use here, or be reset to
  // null). With a lookup and ModelConfig::wall_offsets on, every posterior learns one offset per
  // piece from the residuals about the sparse mean (wall_offsets.hpp), the local correction is
  // built on the residuals after them, and predict() adds the offsets of the pieces a pair
  // crosses and their variance, and so does pm_utility() (not the local correction).
  // Null (the default): nothing changes. Setting it on a fitted map rebuilds the offsets and
  // the local correction from the stored readings (a map file's load does the same). A warm
  // fit rebuilds the offsets at the prior chosen by the last full fit, warm-started.
  void set_wall_pieces(const WallPieceLookup* lookup);
  const WallPieceLookup* wall_pieces() const { return pieces_; }
  const WallOffsets& wall_offsets() const { return offsets_; }

  // ---- fixed choices, for tests and the map file ----
  // Uses exactly these inducing pairs and these hyperparameters (no search), rebuilds the sums
  // from the store and the posterior. An Error for no, or more than kMaxInducing, inducing
  // pairs, or a failed factorisation at h.
  Status set_model(std::span<const LocationPair> inducing, const Hyperparameters& h);
  // The bound at h with the current inducing pairs (rebuilds the sums for h's lengthscales).
  double bound_at(const Hyperparameters& h);

 private:
  friend class MapFileCodec;  // estimation/map_file.cpp reads and writes the state below
  int features() const { return mean_feature_count(config_.mean); }
  void apply_beta_prior();  // beta's prior for config_.mean, into the model
  bool reciprocal() const { return config_.kernel == KernelKind::kReciprocal; }
  PairKernel kernel() const { return PairKernel(config_.kernel, hyper_.lengthscale); }
  // Kernels with one lengthscale keep the destination's equal to the source's.
  void share_lengthscale(Hyperparameters& h) const {
    if (shared_lengthscale(config_.kernel)) h.lengthscale[1] = h.lengthscale[0];
  }
  // Also the map file's entry after decoding: a file's kernel with one lengthscale gets one
  // (only a damaged file could hold two; PairKernel would refuse them).
  void scale_inducing() {
    share_lengthscale(hyper_);
    kernel().scale(z_, zs_);
  }
  void rebuild_sums() { vfe_.rebuild(store_.readings(), config_, kernel(), zs_, ks_, ts_); }
  // The factorisation at the current pairs and lengthscales; false (counted) on failure.
  bool factorize();
  // offsets: how the wall offsets choose their prior (kKeep on a warm fit, as the
  // hyperparameters keep theirs); budget: a fit's, which EP's sweeps ask (null: EP's schedule).
  bool build_posterior(WallOffsets::Tau2 offsets = WallOffsets::Tau2::kChoose, const Budget* budget = nullptr);
  // The wall offsets and the local correction on the residuals of the stored readings about
  // the sparse mean.
  void build_local(WallOffsets::Tau2 offsets = WallOffsets::Tau2::kChoose);
  // One step of the outer search at these log-lengthscales: one data pass, the factorisation
  // and the closed-form inner optimum, into `out`. The bound, or -inf on failure.
  double evaluate(const double log_len[2], Hyperparameters& out);
  void search_lengthscales(const Budget& budget, std::uint32_t& evals, Hyperparameters& best_h, double& best_f,
                           bool& stopped);
 public:
  using MatM4 = estimation::MatM4;
  // dF/d(inducing pairs in scaled coordinates, M x 4) at h (s2, sn2, beta at their inner optimum
  // for the current sums) and dF/dlog lengthscale (source, destination; pairs fixed in metres);
  // needs a current factorisation. Public for the gradient test.
  void inducing_gradient(const Hyperparameters& h, MatM4& grad, double dlog_len[2]);
  // The scaled inducing pairs (M x 4: each pair divided by its lengthscale).
  const MatM4& scaled_inducing() const { return zs_; }
 private:
  // `steps` Adam steps; `resume`: continue the Adam state of the previous fit (warm path).
  void optimise_inducing(const Budget& budget, std::uint32_t& evals, Hyperparameters& best_h, double& best_f,
                         int steps, bool resume);
  bool warm_possible() const;
  FitReport full_fit(const Budget& budget, FitReport rep);
  FitReport warm_fit(const Budget& budget, const FitOptions& options, FitReport rep);
  FitReport finish_fit(const Budget& budget, const Hyperparameters& best_h, std::uint32_t evals, FitReport rep,
                       WallOffsets::Tau2 offsets = WallOffsets::Tau2::kChoose);
  void predict_tile(const LocationPair* pairs, int count, bool reversed_second_half, double* mean, double* var) const;

  // ---- the map: what a map file holds ----
  ModelConfig config_;
  Hyperparameters hyper_;
  ReadingStore store_;
  int m_ = 0;                 // inducing pairs in use
  MatZ z_;                    // 4 x M, metres
  MatM4 zs_;                  // M x 4, scaled by the lengthscales
  KernelSums ks_;             // the sums (vfe.hpp)
  TargetSums ts_;             // n, y'y, H'H, H'y (vfe.hpp)
  // The posterior, as predictions read it.
  bool posterior_ready_ = false;
  std::size_t posterior_readings_ = 0;
  double bound_ = 0.0;
  VecM alpha_;                // mean(x) = m(x) + k0(x)' alpha
  MatUpper s_;                // R: var(x) = s2 k0(x, x) - |R P k0(x)|^2 (vfe.hpp)
  int perm_[kMaxInducing] = {};  // P, the pivot order
  MatM4 zs_p_;                // zs_ in pivot order
  MeanPosterior mean_post_;   // beta's posterior (vfe.hpp), g's columns in pivot order
  // Per inducing pair in pivot order, the rows the prediction tile dots with k0(x): alpha, then
  // g's column (dots_p_[i * (1 + P) + r]), so one pass over the tile gives both.
  double dots_p_[kMaxInducing * (1 + kMaxMeanFeatures)] = {};
  double beta_prior_var_[kMaxMeanFeatures] = {};  // the prior's variances, for predictions before a fit
  LocalCorrection local_;     // built with the posterior from the stored readings
  // ---- censored readings (README.md, "Censored readings") ----
  // EP sites of store_.censored() (the first sites_ of them), kept between posteriors so a
  // refit starts from the last ones; the posterior with them on the sums ep_ks_, ep_ts_.
  CensoredSite sites_[ReadingStore::kCensoredCapacity] = {};
  std::size_t site_count_ = 0;
  double site_w_[ReadingStore::kCensoredCapacity] = {}, site_y_[ReadingStore::kCensoredCapacity] = {};
  KernelSums ep_ks_;
  TargetSums ep_ts_;
  std::uint32_t ep_sweeps_ = 0;  // of the last posterior
  // EP over the censored readings from the observed-only posterior: sweeps of site updates,
  // each followed by the posterior on the observed sums plus the sites. False (the
  // observed-only posterior restored) on a factorisation failure. Sweeps after the first only
  // while `budget` (if any) allows them (Budget::may_sweep).
  bool run_ep(const Budget* budget);
  // Pivot-ordered copies of the posterior and beta's mean, after vfe_.posterior.
  void adopt_posterior();
  const WallPieceLookup* pieces_ = nullptr;  // the caller's (set_wall_pieces)
  WallOffsets offsets_;       // built with the posterior, before the local correction
  // The offsets' mean and variance at x (0 and 0 without them).
  void offsets_at(const LocationPair& x, double& mean, double& var) const {
    mean = 0.0;
    var = 0.0;
    if (posterior_ready_ && pieces_ != nullptr && offsets_.has_variance()) offsets_.predict(x, *pieces_, config_.wall_cap, mean, var);
  }
  double residual_[ReadingStore::kCapacity] = {};  // build_local's work space
  // The sparse latent variance averaged over the readings: the local correction's prior already
  // holds that much of the sparse map's error (it is fitted to the residuals), so a prediction
  // adds only the sparse variance beyond it (README.md, "Local correction").
  double local_base_var_ = 0.0;
  // The latent variance of a prediction: the sparse map's and the correction's, combined.
  double combined_var(double sparse_var, double local_var) const {
    return local_var + std::max(sparse_var - local_base_var_, 0.0);
  }
  // ---- the parts that compute it ----
  Vfe vfe_;                   // the factorisation at the current lengthscales, and its work space
  PairKMeans kmeans_;
  // ---- the fit's state ----
  KernelSums best_ks_;        // the sums of the best state a fit has seen
  MatM4 best_zs_, grad_;
  Adam<MatM4> adam_pairs_;
  Adam<Eigen::Vector2d> adam_log_len_;
  // What the warm path continues: a fitted state whose sums add() keeps current (cleared by
  // set_model and bound_at, which leave a state no fit chose), and the store's size at the last
  // fit and at the last full fit (FitMode::kAuto's rule).
  bool warm_state_ = false;
  std::size_t readings_at_fit_ = 0, readings_at_full_fit_ = 0;
  // The inducing pairs' reach at the last fit: tr Phi and sum k0_ii of the readings then
  // (README.md, "Warm refits": the new readings' share tells whether the pairs still reach them).
  double trace_at_fit_ = 0.0, kdiag_at_fit_ = 0.0;
  // kAuto's full fit: the previous state, re-solved, as a candidate (its pairs, sums, optimum
  // and Adam state).
  bool keep_previous_ = false;
  double prev_f_ = 0.0;
  Hyperparameters prev_h_;
  MatZ prev_z_;
  KernelSums prev_ks_;
  Adam<MatM4> prev_adam_pairs_;
  Adam<Eigen::Vector2d> prev_adam_log_len_;
  // Counters.
  std::uint32_t total_evaluations_ = 0;
  std::uint32_t fits_ = 0;
  std::uint32_t numeric_failures_ = 0;
};

}  // namespace commap::estimation
