// The communication map: a sparse variational GP (Titsias VFE) over location pairs with M
// inducing pairs, fixed memory, bounded anytime fitting and batched prediction. See README.md
// for the model and ../shared/reference/sparse-gp.md for the formulas.
//
// A CommMap is large (11.1 MB: the reading store and M x M matrices for M up to 256, all
// inline). Create it once, at initialisation, with CommMap::create(); afterwards add, fit,
// refresh, predict and pm_utility never allocate. Its Eigen products keep their blocking
// buffers on the stack: give the calling thread at least 4 MiB of stack (tested).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "estimation/eigen_config.hpp"
#include "estimation/budget.hpp"
#include "estimation/reading_store.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

struct Prediction {
  double mean_dbm = 0.0;
  double latent_var = 0.0;  // variance of f(x); add noise_var for a new noisy reading
};

struct FitReport {
  bool fitted = false;             // false only when there are no readings
  std::uint32_t evaluations = 0;   // bound evaluations (data passes) done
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
  // Chooses inducing pairs (k-means over the readings, warm-started from the previous ones),
  // then maximises the bound over the hyperparameters, warm-started from the previous fit: a
  // line search on the log-lengthscale(s), each step one pass over the readings, with signal
  // variance, noise variance and mean parameters solved on the fixed sums at every step. Asks
  // `budget` before each pass and returns the best parameters found. Then builds the posterior.
  FitReport fit(const Budget& budget);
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
  // The PM utility of each candidate pair (a, b): latent variance of (a, b) plus that of (b, a).
  void pm_utility(std::span<const LocationPair> pairs, std::span<double> utility) const;
  // P(signal above threshold_dbm) under the predictive distribution; with_noise adds the
  // reading noise (the chance that a reading there would exceed the threshold).
  double link_probability(const LocationPair& x, double threshold_dbm, bool with_noise = false) const;
  double prior_mean(const LocationPair& x) const;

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

  // ---- fixed choices, for tests and the map file ----
  // Uses exactly these inducing pairs and these hyperparameters (no search), rebuilds the sums
  // from the store and the posterior. Returns false on a factorisation failure or if there are
  // no, or more than kMaxInducing, inducing pairs.
  bool set_model(std::span<const LocationPair> inducing, const Hyperparameters& h);
  // The bound at h with the current inducing pairs (rebuilds the sums for h's lengthscales).
  double bound_at(const Hyperparameters& h);

 private:
  friend class MapFileCodec;
  int features() const { return mean_feature_count(config_.mean); }
  void mean_features(const LocationPair& x, double* h) const;
  void scale_inducing();
  bool reciprocal() const { return config_.kernel == KernelKind::kReciprocal; }
  // kb_ (M x nb) = the configured kernel between the scaled inducing pairs and nb scaled inputs
  // x (4 coordinate arrays). The reciprocal kernel also leaves k(z, swap(x)) in kb2_.
  void kernel_uf(const double* const x[4], int nb);
  // k0(x, x) at scaled coordinates (1 unless reciprocal).
  double kernel_diag(double x0, double x1, double x2, double x3) const {
    if (!reciprocal()) return 1.0;
    const double d0 = x0 - x2, d1 = x1 - x3;
    return 0.5 * (1.0 + std::exp(-(d0 * d0 + d1 * d1)));  // |x - swap x|^2 / 2 = d0^2 + d1^2
  }
  void rebuild_sums();
  void add_to_sums(const Reading& r);
  bool factorize();
  double inner_optimum(Hyperparameters& h) const;
  double inner_bound(double log_gamma, double& sn2, VecP& beta) const;
  // B = I + gamma P = L_B L_B' into llt_b_ (work_b_ is scratch); false, counted, if B is not
  // positive definite.
  bool factor_b(double gamma);
  // out = K0^-1 - S^-1 = T1'T1 - T2'T2 with T1 = L0^-1 and T2 = L_B^-1 T1 (left in t1, t2): the
  // posterior's variance factor and part of the bound's gradient. Needs factor_b.
  void k0_inverse_minus_s_inverse(MatMM& t1, MatMM& t2, MatMM& out) const;
  bool build_posterior();
  void choose_inducing();
  double evaluate(const double log_len[2], Hyperparameters& out);
 public:
  using MatM4 = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::ColMajor, kMaxInducing, 4>;
  // dF/d(inducing pairs in scaled coordinates, M x 4) at h (s2, sn2, beta at their inner optimum
  // for the current sums) and dF/dlog lengthscale (source, destination; pairs fixed in metres);
  // needs a current factorisation. Public for the gradient test.
  void inducing_gradient(const Hyperparameters& h, MatM4& grad, double dlog_len[2]);
  // The scaled inducing pairs (M x 4: each pair divided by its lengthscale).
  const MatM4& scaled_inducing() const { return zs_; }
 private:
  void optimise_inducing(const Budget& budget, std::uint32_t& evals, Hyperparameters& best_h, double& best_f);
  void predict_tile(const LocationPair* pairs, int count, bool reversed_second_half, double* mean, double* var) const;

  ModelConfig config_;
  Hyperparameters hyper_;
  ReadingStore store_;
  int m_ = 0;                 // inducing pairs in use
  MatZ z_;                    // 4 x M, metres
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::ColMajor, kMaxInducing, 4> zs_;  // M x 4, scaled
  // Sufficient statistics for the unit-variance kernel k0 (see sparse-gp.md). Those that depend
  // on the lengthscales and inducing pairs are kept together, so a fit saves and restores its
  // best state in one assignment.
  struct KernelSums {
    MatMM psi2;               // sum k_u k_u' (lower triangle)
    VecM kuf_y;               // sum k_u y
    MatMP kuf_h;              // sum k_u h'
    // sum k0(x_i, x_i): n, except for the reciprocal kernel, whose prior variance
    // (1 + k(x, swap x)) / 2 falls from 1 (source at the destination) to 1/2 (far apart).
    double kdiag = 0.0;
  };
  KernelSums ks_;
  MatPP hth_;                 // sum h h'
  VecP hty_;                  // sum h y
  double yty_ = 0.0;
  std::size_t n_ = 0;         // readings in the sums
  // Factorisation at the current lengthscales.
  Eigen::LLT<MatMM> llt_uu_;
  MatMM p_;                   // L0^-1 Psi2 L0^-T
  // P = Q T Q' (Householder tridiagonalisation): the bound at any gamma is then O(M) through
  // a tridiagonal factorisation of I + gamma T, with no eigen-decomposition (see inner_bound).
  Eigen::Tridiagonalization<MatMM> tri_;
  VecM t_diag_, t_sub_;       // T's diagonal and subdiagonal (t_sub_(i) = T(i + 1, i))
  VecM b_y_;                  // Q' L0^-1 kuf_y
  MatMP g_;                   // Q' L0^-1 kuf_h
  double trace_p_ = 0.0;
  // Posterior.
  bool posterior_ready_ = false;
  std::size_t posterior_readings_ = 0;
  double bound_ = 0.0;
  VecM alpha_;                // mean residual = k0' alpha
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxInducing, kMaxInducing> s_;  // upper; var = s2 - |S P k0|^2
  VecM alpha_p_;              // alpha in pivot order
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::ColMajor, kMaxInducing, 4> zs_p_;  // zs_ in pivot order
  int perm_[kMaxInducing] = {};
  // Work space (members, so nothing large lives on the stack).
  MatMB kb_, kb2_;
  MatPB hb_;
  VecB yb_;
  double xb_[4][kBlock] = {};
  MatMM work_a_, work_b_, work_c_, work_d_;
  Eigen::LLT<MatMM> llt_b_;
  Eigen::LDLT<MatMM> ldlt_w_;
  double kpts_[4][ReadingStore::kCapacity] = {};  // k-means: scaled readings
  double kdist_[ReadingStore::kCapacity] = {};    // k-means++: distance to nearest centre
  MatMB gk_, gk2_;            // inducing-pair gradient: dF/dK_uf of a block (two halves)
  double xbs_[4][kBlock] = {};  // a block's scaled inputs, reversed (reciprocal kernel)
  MatM4 grad_, grad4_, adam_m_, adam_v_, best_zs_, zsw_;
  KernelSums best_ks_;        // the sums of the best state a fit has seen
  // Counters.
  std::uint32_t total_evaluations_ = 0;
  std::uint32_t fits_ = 0;
  std::uint32_t numeric_failures_ = 0;
};

}  // namespace commap::estimation
