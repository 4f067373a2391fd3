// CommMap's data and model state: readings into the sums, the factorisation and the posterior
// at fixed hyperparameters (the mathematics is in vfe.cpp, the kernel in pair_kernel.cpp).
#include "estimation/comm_map.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "estimation/mean_function.hpp"
#include "estimation/simd_kernels.hpp"

namespace commap::estimation {

const char* to_string(MeanKind k) {
  switch (k) {
    case MeanKind::kConstant: return "constant";
    case MeanKind::kPathLoss: return "pathloss";
    case MeanKind::kMapAware: return "map";
  }
  return "?";
}
const char* to_string(KernelKind k) {
  switch (k) {
    case KernelKind::kIsotropic: return "isotropic";
    case KernelKind::kArd: return "ard";
    case KernelKind::kReciprocal: return "reciprocal";
  }
  return "?";
}

CommMap::CommMap(const ModelConfig& config) : config_(config) {
  config_.inducing = std::clamp(config_.inducing, 1, kMaxInducing);
  share_lengthscale(hyper_);
  apply_beta_prior();
  for (int u = 0; u < kMaxMeanFeatures; ++u) hyper_.beta[u] = u < features() ? beta_prior(config_.mean).mean[u] : 0.0;
  // Touch every page of this object now, at initialisation: most of its 19 MB are work matrices
  // that nothing writes before the first fit, and the kernel would otherwise map them page by
  // page (about 1500 page faults) inside that fit, in the loop. Each byte is rewritten with its
  // own value (unsigned char may hold an indeterminate value), so no state changes.
  volatile unsigned char* bytes = reinterpret_cast<volatile unsigned char*>(this);
  for (std::size_t i = 0; i < sizeof(CommMap); i += 4096) bytes[i] = bytes[i];
}

// The prior is the map before any reading: beta at its prior mean (set by the caller), with
// its variance.
void CommMap::apply_beta_prior() {
  const BetaPrior bp = beta_prior(config_.mean);
  vfe_.set_beta_prior(bp);
  for (int u = 0; u < kMaxMeanFeatures; ++u) beta_prior_var_[u] = bp.sd[u] * bp.sd[u];
}

double CommMap::prior_mean(const LocationPair& x) const { return mean_value(config_, hyper_, x); }

double CommMap::prior_latent_var(const LocationPair& x) const {
  double h[kMaxMeanFeatures];
  mean_features(config_, x, h);
  double hb = 0.0;
  for (int u = 0; u < features(); ++u) hb += h[u] * h[u] * beta_prior_var_[u];
  return prior_field_var(x) + hb;
}

double CommMap::prior_field_var(const LocationPair& x) const {
  const PairKernel kern = kernel();
  double xs[kInputDim];
  kern.scale(x, xs);
  return hyper_.signal_var * kern.diag(xs);
}

LocationPair CommMap::inducing_pair(int j) const {
  return {{z_(0, j), z_(1, j)}, {z_(2, j), z_(3, j)}, 0};
}

ReadingStore::AddResult CommMap::add(const Reading& r) {
  const auto res = store_.add(r);
  // A censored reading enters the posterior through its EP site, not the sums (run_ep).
  if (res == ReadingStore::AddResult::kAdded && m_ > 0 && !r.censored) vfe_.add(r, config_, kernel(), zs_, ks_, ts_);
  return res;
}

std::size_t CommMap::merge(std::span<const Reading> readings) {
  std::size_t added = 0;
  for (const Reading& r : readings) added += add(r) == ReadingStore::AddResult::kAdded ? 1 : 0;
  return added;
}
std::size_t CommMap::merge(const CommMap& other) {
  return merge(other.store_.readings()) + merge(other.store_.censored());
}

bool CommMap::factorize() {
  vfe_.set_lengthscale_log_prior(log_prior_lengthscales(config_.kernel, hyper_.lengthscale));
  if (vfe_.factorize(kernel(), zs_, config_.jitter, ks_, features())) return true;
  ++numeric_failures_;
  return false;
}

bool CommMap::build_posterior(WallOffsets::Tau2 offsets_prior, const Budget* budget) {
  posterior_ready_ = false;
  if (!vfe_.posterior(hyper_, ks_, ts_, bound_, alpha_, s_, perm_, mean_post_)) { ++numeric_failures_; return false; }
  adopt_posterior();
  posterior_ready_ = true;
  ep_sweeps_ = 0;
  if (!store_.censored().empty()) (void)run_ep(budget);
  posterior_readings_ = store_.size();
  build_local(offsets_prior);
  return true;
}

void CommMap::adopt_posterior() {
  for (int u = 0; u < features(); ++u) hyper_.beta[u] = mean_post_.beta(u);
  zs_p_.resize(m_, kInputDim);
  const int nd = 1 + features();
  for (int i = 0; i < m_; ++i) {
    zs_p_.row(i) = zs_.row(perm_[i]);
    dots_p_[i * nd] = alpha_(perm_[i]);
    for (int u = 0; u < features(); ++u) dots_p_[i * nd + 1 + u] = mean_post_.g(u, i);
  }
}

// Parallel EP (Rasmussen & Williams section 3.6, all sites updated from one posterior, then the
// posterior rebuilt): a sweep predicts f at every censored pair (the model's posterior, as
// predict_tile gives it: no wall offsets, no local correction), updates each site, and rebuilds
// the posterior from the observed sums plus the sites as pseudo-readings. The bound stays the
// observed readings' (what the fit maximises); the hyperparameters are the fit's.
bool CommMap::run_ep(const Budget* budget) {
  const auto cs = store_.censored();
  const std::size_t nc = cs.size();
  const std::size_t fresh = nc - std::min(site_count_, nc);
  for (std::size_t i = site_count_; i < nc; ++i) sites_[i] = {};
  const int sweeps = 2 * fresh > nc ? kEpColdSweeps : kEpWarmSweeps;
  site_count_ = nc;
  constexpr int T = simd::kTile;
  LocationPair tile[T];
  double mean[T], var[T];
  const double sn2 = hyper_.noise_var;
  bool ok = true;
  for (int sweep = 0; sweep < sweeps && ok; ++sweep) {
    if (budget != nullptr && !budget->may_sweep(sweep)) break;
    for (std::size_t i = 0; i < nc; i += T) {
      const int cnt = static_cast<int>(std::min<std::size_t>(T, nc - i));
      for (int t = 0; t < cnt; ++t) tile[t] = cs[i + static_cast<std::size_t>(t)].pair;
      predict_tile(tile, cnt, false, mean, var);
      for (int t = 0; t < cnt; ++t) {
        const std::size_t j = i + static_cast<std::size_t>(t);
        sites_[j] = update_censored_site(sites_[j], mean[t], var[t], cs[j].rssi_dbm, sn2, kEpDamping);
      }
    }
    // A site below kMinSiteTau carries no information worth its rounding (its mean nu / tau
    // runs off as tau -> 0, far below the cutoff): left out.
    for (std::size_t j = 0; j < nc; ++j) {
      const bool used = sites_[j].tau >= kMinSiteTau;
      site_w_[j] = used ? sn2 * sites_[j].tau : 0.0;
      site_y_[j] = used ? sites_[j].nu / sites_[j].tau : 0.0;
    }
    ep_ks_ = ks_;
    ep_ts_ = ts_;
    vfe_.accumulate(cs, site_w_, site_y_, config_, kernel(), zs_, ep_ks_, ep_ts_);
    double ignored = 0.0;
    ok = vfe_.factorize(kernel(), zs_, config_.jitter, ep_ks_, features()) &&
         vfe_.posterior(hyper_, ep_ks_, ep_ts_, ignored, alpha_, s_, perm_, mean_post_);
    if (ok) {
      adopt_posterior();
      ++ep_sweeps_;
    }
  }
  // Back to the observed readings' factorisation, which fits and the gradient continue from;
  // after a failure, to their posterior too.
  double bound = 0.0;
  if (!factorize()) return false;
  if (!ok) {
    ++numeric_failures_;
    ep_sweeps_ = 0;
    if (vfe_.posterior(hyper_, ks_, ts_, bound, alpha_, s_, perm_, mean_post_)) adopt_posterior();
  }
  return ok;
}

void CommMap::build_local(WallOffsets::Tau2 offsets_prior) {
  local_.clear();
  offsets_.clear();
  local_base_var_ = 0.0;
  const bool offsets = config_.wall_offsets && pieces_ != nullptr;
  if ((!config_.local_correction && !offsets) || !posterior_ready_) return;
  const auto rs = store_.readings();
  constexpr int T = simd::kTile;
  LocationPair tile[T];
  double mean[T], var[T], var_sum = 0.0;
  for (std::size_t i = 0; i < rs.size(); i += T) {
    const int cnt = static_cast<int>(std::min<std::size_t>(T, rs.size() - i));
    for (int t = 0; t < cnt; ++t) tile[t] = rs[i + static_cast<std::size_t>(t)].pair;
    predict_tile(tile, cnt, false, mean, var);
    for (int t = 0; t < cnt; ++t) {
      residual_[i + static_cast<std::size_t>(t)] = rs[i + static_cast<std::size_t>(t)].rssi_dbm - mean[t];
      var_sum += var[t];
    }
  }
  // The wall pieces first: their offsets are what the sparse mean's common wall loss leaves;
  // the local correction then models what is left of the residuals, after the offsets as they
  // predict readings they did not see (WallOffsets::out_of_fold).
  if (offsets) {
    offsets_.build(rs, residual_, *pieces_, hyper_.noise_var, config_.wall_cap, offsets_prior);
    if (offsets_.ready())
      for (std::size_t i = 0; i < rs.size(); ++i) residual_[i] -= offsets_.out_of_fold(i);
  }
  if (!config_.local_correction) return;
  local_.build(rs, residual_, reciprocal());
  if (!rs.empty()) local_base_var_ = var_sum / static_cast<double>(rs.size());
}

void CommMap::set_wall_pieces(const WallPieceLookup* lookup) {
  pieces_ = lookup;
  if (posterior_ready_) build_local();
}

bool CommMap::refresh() {
  if (m_ == 0) return false;
  if (!factorize()) return false;
  return build_posterior();
}

Status CommMap::set_model(std::span<const LocationPair> inducing, const Hyperparameters& h) {
  if (inducing.empty() || inducing.size() > static_cast<std::size_t>(kMaxInducing))
    return Error{"set_model: " + std::to_string(inducing.size()) + " inducing pairs, must be 1 to " +
                 std::to_string(kMaxInducing)};
  warm_state_ = false;  // a state no fit chose: the next fit is full
  m_ = static_cast<int>(inducing.size());
  z_.resize(kInputDim, m_);
  for (int j = 0; j < m_; ++j) {
    const auto& q = inducing[static_cast<std::size_t>(j)];
    z_(0, j) = q.src.x; z_(1, j) = q.src.y; z_(2, j) = q.dst.x; z_(3, j) = q.dst.y;
  }
  hyper_ = h;
  share_lengthscale(hyper_);
  scale_inducing();
  rebuild_sums();
  if (!refresh()) return Error{"set_model: the posterior's factorisation failed at these hyperparameters"};
  return Done{};
}

double CommMap::bound_at(const Hyperparameters& h) {
  warm_state_ = false;
  hyper_ = h;
  share_lengthscale(hyper_);
  scale_inducing();
  rebuild_sums();
  if (!refresh()) return -INFINITY;
  return bound_;
}

void CommMap::inducing_gradient(const Hyperparameters& h, MatM4& grad, double dlog_len[2]) {
  Hyperparameters hs = h;
  share_lengthscale(hs);
  if (!vfe_.gradient(hs, store_.readings(), config_, PairKernel(config_.kernel, hs.lengthscale), zs_, ks_, ts_, grad,
                     dlog_len))
    ++numeric_failures_;
  // The lengthscale prior's share (one lengthscale: counted once, the caller sums the two).
  dlog_len[0] += kLengthscalePrior.d_log(hs.lengthscale[0]);
  if (!shared_lengthscale(config_.kernel)) dlog_len[1] += kLengthscalePrior.d_log(hs.lengthscale[1]);
}

}  // namespace commap::estimation
