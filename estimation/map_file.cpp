// .cmap encoding and decoding (see map_file.hpp and README.md for the layout). Every length
// read from a file is checked against the bytes that remain before it is used, and every value
// against the range a fitted map can physically have (a CRC-correct file is not a sane one).
#include "estimation/map_file.hpp"
#include "estimation/model_prior.hpp"
#include "common/crc32.hpp"
#include "common/le_bytes.hpp"
#include "common/file_io.hpp"
#include "common/physical_limits.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace commap::estimation {
namespace {

constexpr std::uint8_t kMagic[8] = {'C', 'M', 'A', 'P', 0x1a, '\n', 0x00, 0x01};
constexpr std::uint32_t kFlagReadings = 1;
constexpr std::size_t kMaxEnvBytes = 4096;
// The largest file a valid map can be: 256 inducing pairs' statistics and posterior (~2 MB)
// plus a full store of 32768 readings (1.5 MB), with room to spare.
constexpr std::size_t kMaxMapFileBytes = std::size_t{16} << 20;

// The ranges a loaded map's values must lie in (see validate_fields and decode). Wide enough
// for any fit to readings within the physical limits, narrow enough that predictions stay
// finite: a lengthscale of 5e-324 or a beta of 1e308 is a damaged file, not a map.
constexpr double kMinLengthscale = 1e-3, kMaxLengthscale = 1e5;  // metres
constexpr double kMinVariance = 1e-12, kMaxVariance = kMaxModelVariance;  // dB^2 (sd up to 316 dB)
constexpr double kMaxBeta[3] = {300.0, 100.0, 300.0};            // |dBm at d0|, |exponent|, |dB per wall|
constexpr double kMaxFitTimeMs = 1e10;                           // about 116 days
constexpr double kMaxPosterior = 1e15;                           // alpha and the posterior factor

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
std::string outside(const char* what, double v, double lo, double hi) {
  return std::string(what) + " " + num(v) + " is outside [" + num(lo) + ", " + num(hi) + "]";
}

// The settings and parameters a map file stores, checked the same way on save and on load, so
// save_map_file never writes a file load_map_file refuses.
Status validate_fields(const ModelConfig& c, const Hyperparameters& h, const MapMeta& meta) {
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };  // false for NaN
  if (!in(c.d0, 1e-3, 100.0)) return Error{outside("d0 (m)", c.d0, 1e-3, 100.0)};
  if (c.wall_cap < 0 || c.wall_cap > 1000) return Error{"wall cap " + std::to_string(c.wall_cap) + " is outside [0, 1000]"};
  if (!in(c.jitter, 0.0, 1.0)) return Error{outside("jitter", c.jitter, 0.0, 1.0)};
  if (!in(c.lengthscale_min, kMinLengthscale, kMaxLengthscale)) return Error{outside("lengthscale_min (m)", c.lengthscale_min, kMinLengthscale, kMaxLengthscale)};
  if (!in(c.lengthscale_max, c.lengthscale_min, kMaxLengthscale)) return Error{outside("lengthscale_max (m)", c.lengthscale_max, c.lengthscale_min, kMaxLengthscale)};
  if (!in(c.noise_var_min, kMinVariance, kMaxVariance)) return Error{outside("noise_var_min (dB^2)", c.noise_var_min, kMinVariance, kMaxVariance)};
  for (double l : h.lengthscale)
    if (!in(l, kMinLengthscale, kMaxLengthscale)) return Error{outside("lengthscale (m)", l, kMinLengthscale, kMaxLengthscale)};
  if (!in(h.signal_var, kMinVariance, kMaxVariance)) return Error{outside("signal variance (dB^2)", h.signal_var, kMinVariance, kMaxVariance)};
  if (!in(h.noise_var, kMinVariance, kMaxVariance)) return Error{outside("noise variance (dB^2)", h.noise_var, kMinVariance, kMaxVariance)};
  for (int k = 0; k < 3; ++k)
    if (!in(h.beta[k], -kMaxBeta[k], kMaxBeta[k])) return Error{outside("mean parameter beta", h.beta[k], -kMaxBeta[k], kMaxBeta[k])};
  if (!in(meta.fit_time_ms, 0.0, kMaxFitTimeMs)) return Error{outside("fit time (ms)", meta.fit_time_ms, 0.0, kMaxFitTimeMs)};
  for (double b : meta.bounds)
    if (!coord_in_range(b)) return Error{outside("bounds (m)", b, -kMaxCoordM, kMaxCoordM)};
  if (meta.has_bounds && !(meta.bounds[0] < meta.bounds[2] && meta.bounds[1] < meta.bounds[3]))
    return Error{"bounds [" + num(meta.bounds[0]) + ", " + num(meta.bounds[2]) + "] x [" + num(meta.bounds[1]) + ", " +
                 num(meta.bounds[3]) + "] are empty"};
  for (char ch : meta.env)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) return Error{"environment name holds a control character"};
  return Done{};
}

class Writer {
 public:
  std::vector<std::uint8_t> out;
  template <typename T>
  void put(T v) {
    std::uint8_t b[sizeof(T)];
    le::put(b, v);
    out.insert(out.end(), b, b + sizeof(T));
  }
  void f64(double v) { put(v); }
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b, std::size_t base) : b_(b), base_(base) {}
  template <typename T>
  bool get(T& v, const char* what) {
    if (b_.size() - pos_ < sizeof(T)) return fail(std::string("truncated while reading ") + what);
    v = le::get<T>(b_.data() + pos_);
    pos_ += sizeof(T);
    return true;
  }
  bool finite(double& v, const char* what) {
    if (!get(v, what)) return false;
    if (!std::isfinite(v)) {
      pos_ -= sizeof(double);  // name the value's own offset
      return fail(std::string(what) + " is not finite");
    }
    return true;
  }
  // A finite value within [lo, hi].
  bool ranged(double& v, const char* what, double lo, double hi) {
    if (!finite(v, what)) return false;
    if (!(v >= lo && v <= hi)) {
      pos_ -= sizeof(double);
      return fail(outside(what, v, lo, hi));
    }
    return true;
  }
  bool need(std::size_t bytes, const char* what) {
    if (b_.size() - pos_ < bytes) return fail(std::string("truncated: ") + what + " needs " + std::to_string(bytes) + " bytes");
    return true;
  }
  bool fail(const std::string& m) {
    if (error.empty()) error = m + " at byte " + std::to_string(base_ + pos_);
    return false;
  }
  std::size_t remaining() const { return b_.size() - pos_; }
  std::string error;

 private:
  std::span<const std::uint8_t> b_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<std::uint8_t> MapFileCodec::encode(const CommMap& map, const MapMeta& meta, bool with_readings) {
  Writer w;
  const ModelConfig& c = map.config_;
  w.put<std::uint8_t>(static_cast<std::uint8_t>(c.mean));
  w.put<std::uint8_t>(static_cast<std::uint8_t>(c.kernel));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(c.inducing));
  w.put<std::int32_t>(c.wall_cap);
  w.f64(c.d0); w.f64(c.jitter); w.f64(c.lengthscale_min); w.f64(c.lengthscale_max); w.f64(c.noise_var_min);
  const Hyperparameters& h = map.hyper_;
  w.f64(h.lengthscale[0]); w.f64(h.lengthscale[1]); w.f64(h.signal_var); w.f64(h.noise_var);
  for (double b : h.beta) w.f64(b);
  w.f64(meta.fit_time_ms);
  w.put<std::uint32_t>(map.fits_);
  w.put<std::uint32_t>(map.total_evaluations_);
  w.put<std::uint32_t>(map.numeric_failures_);
  w.f64(map.bound_);
  const std::size_t env_len = std::min(meta.env.size(), kMaxEnvBytes);
  w.put<std::uint16_t>(static_cast<std::uint16_t>(env_len));
  w.out.insert(w.out.end(), meta.env.begin(), meta.env.begin() + static_cast<std::ptrdiff_t>(env_len));
  w.put<std::uint8_t>(meta.has_bounds ? 1 : 0);
  for (double b : meta.bounds) w.f64(b);
  const int m = map.m_, p = map.features();
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m));
  for (int j = 0; j < m; ++j) for (int k = 0; k < 4; ++k) w.f64(map.z_(k, j));
  w.put<std::uint64_t>(map.ts_.n);
  w.f64(map.ts_.yty);
  for (int i = 0; i < m; ++i) for (int j = 0; j <= i; ++j) w.f64(map.ks_.psi2(i, j));
  for (int i = 0; i < m; ++i) w.f64(map.ks_.kuf_y(i));
  for (int i = 0; i < m; ++i) for (int a = 0; a < p; ++a) w.f64(map.ks_.kuf_h(i, a));
  // A map that never saw a reading has no target sums yet (sized on the first): zeros.
  const auto& hth = map.ts_.hth;
  const auto& hty = map.ts_.hty;
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b) w.f64(a < hth.rows() && b < hth.cols() ? hth(a, b) : 0.0);
  for (int a = 0; a < p; ++a) w.f64(a < hty.size() ? hty(a) : 0.0);
  // Only the reciprocal kernel (kind 2, newer than the format) has a prior variance that is
  // not 1; its files carry the sum, files of kinds 0 and 1 are unchanged.
  if (map.reciprocal()) w.f64(map.ks_.kdiag);
  const bool ready = map.posterior_ready_;
  w.put<std::uint8_t>(ready ? 1 : 0);
  if (ready) {
    for (int i = 0; i < m; ++i) w.f64(map.alpha_(i));
    for (int i = 0; i < m; ++i) for (int j = i; j < m; ++j) w.f64(map.s_(i, j));
    for (int i = 0; i < m; ++i) w.put<std::uint16_t>(static_cast<std::uint16_t>(map.perm_[i]));
  }
  // The readings, then (version 2) the censored readings in the same layout, rssi = the cutoff.
  for (const auto rs : {map.store_.readings(), map.store_.censored()}) {
    w.put<std::uint32_t>(with_readings ? static_cast<std::uint32_t>(rs.size()) : 0U);
    if (!with_readings) continue;
    for (const Reading& r : rs) {
      w.f64(r.pair.src.x); w.f64(r.pair.src.y); w.f64(r.pair.dst.x); w.f64(r.pair.dst.y); w.f64(r.rssi_dbm);
      w.put<std::uint16_t>(r.pair.walls); w.put<std::uint16_t>(r.robot); w.put<std::uint32_t>(r.seq);
    }
  }
  Writer head;
  for (std::uint8_t b : kMagic) head.put(b);
  head.put<std::uint32_t>(kMapFileVersion);
  head.put<std::uint32_t>(with_readings ? kFlagReadings : 0U);
  head.put<std::uint64_t>(w.out.size());
  head.put<std::uint32_t>(crc32(w.out));
  head.put<std::uint32_t>(0);  // reserved
  head.out.insert(head.out.end(), w.out.begin(), w.out.end());
  return head.out;
}

Status MapFileCodec::decode(std::span<const std::uint8_t> bytes, CommMap& map, MapMeta& meta) {
  auto reset = [&](const std::string& why) -> Status {
    map.store_.clear();
    map.m_ = 0;
    map.ts_.n = 0;
    map.ks_.kdiag = 0.0;
    map.posterior_ready_ = false;
    map.posterior_readings_ = 0;
    return Error{why};
  };
  if (bytes.size() < kMapFileHeaderSize) return reset("not a .cmap file: " + std::to_string(bytes.size()) + " bytes, shorter than the 32-byte header");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return reset("not a .cmap file: bad magic at byte 0");
  Reader hr(bytes.subspan(8, kMapFileHeaderSize - 8), 8);
  std::uint32_t version = 0, flags = 0, crc = 0, reserved = 0;
  std::uint64_t payload = 0;
  (void)hr.get(version, "version"); (void)hr.get(flags, "flags"); (void)hr.get(payload, "payload size");
  (void)hr.get(crc, "checksum"); (void)hr.get(reserved, "reserved");
  if (version != 1 && version != kMapFileVersion)
    return reset("unsupported .cmap version " + std::to_string(version) + " (this build reads versions 1 and 2)");
  if (payload != bytes.size() - kMapFileHeaderSize)
    return reset("truncated or padded file: header says " + std::to_string(payload) + " payload bytes, file has " +
                 std::to_string(bytes.size() - kMapFileHeaderSize));
  const auto body = bytes.subspan(kMapFileHeaderSize);
  if (crc32(body) != crc) return reset("checksum mismatch: the file is corrupted");
  Reader r(body, kMapFileHeaderSize);
  ModelConfig c;
  std::uint8_t mean = 0, kernel = 0;
  std::uint16_t inducing = 0;
  std::int32_t wall_cap = 0;
  if (!r.get(mean, "mean kind") || !r.get(kernel, "kernel kind") || !r.get(inducing, "inducing count") ||
      !r.get(wall_cap, "wall cap") || !r.finite(c.d0, "d0") || !r.finite(c.jitter, "jitter") ||
      !r.finite(c.lengthscale_min, "lengthscale_min") || !r.finite(c.lengthscale_max, "lengthscale_max") ||
      !r.finite(c.noise_var_min, "noise_var_min"))
    return reset(r.error);
  if (mean > 2) return reset("mean kind " + std::to_string(mean) + " is not 0..2");
  if (kernel > 2) return reset("kernel kind " + std::to_string(kernel) + " is not 0..2");
  if (inducing < 1 || inducing > kMaxInducing) return reset("configured inducing count " + std::to_string(inducing) + " is not 1..256");
  c.mean = static_cast<MeanKind>(mean);
  c.kernel = static_cast<KernelKind>(kernel);
  c.inducing = inducing;
  c.wall_cap = wall_cap;
  Hyperparameters h;
  if (!r.finite(h.lengthscale[0], "lengthscale") || !r.finite(h.lengthscale[1], "lengthscale") ||
      !r.finite(h.signal_var, "signal variance") || !r.finite(h.noise_var, "noise variance") ||
      !r.finite(h.beta[0], "beta") || !r.finite(h.beta[1], "beta") || !r.finite(h.beta[2], "beta"))
    return reset(r.error);
  if (h.lengthscale[0] <= 0 || h.lengthscale[1] <= 0 || h.signal_var <= 0 || h.noise_var <= 0)
    return reset("lengthscales and variances must be positive");
  MapMeta mt;
  std::uint32_t fits = 0, evals = 0, failures = 0;
  double bound = 0;
  std::uint16_t env_len = 0;
  if (!r.finite(mt.fit_time_ms, "fit time") || !r.get(fits, "fit count") || !r.get(evals, "evaluation count") ||
      !r.get(failures, "failure count") || !r.finite(bound, "bound") || !r.get(env_len, "environment length"))
    return reset(r.error);
  if (env_len > kMaxEnvBytes) return reset("environment name of " + std::to_string(env_len) + " bytes is too long");
  if (!r.need(env_len, "environment name")) return reset(r.error);
  mt.env.resize(env_len);
  for (std::uint16_t i = 0; i < env_len; ++i) { std::uint8_t ch = 0; (void)r.get(ch, "environment name"); mt.env[i] = static_cast<char>(ch); }
  std::uint8_t has_bounds = 0;
  if (!r.get(has_bounds, "bounds flag")) return reset(r.error);
  if (has_bounds > 1) return reset("bounds flag " + std::to_string(has_bounds) + " is not 0 or 1");
  mt.has_bounds = has_bounds != 0;
  for (double& b : mt.bounds) if (!r.finite(b, "bounds")) return reset(r.error);
  if (Status bad = validate_fields(c, h, mt); !bad) return reset(bad.error().message);
  std::uint32_t m = 0;
  if (!r.get(m, "inducing pair count")) return reset(r.error);
  if (m > kMaxInducing) return reset("inducing pair count " + std::to_string(m) + " exceeds 256");
  if (m > inducing) return reset("inducing pair count " + std::to_string(m) + " exceeds the configured " + std::to_string(inducing));
  const int mi = static_cast<int>(m), p = mean_feature_count(c.mean);
  map.config_ = c;
  map.apply_beta_prior();
  map.hyper_ = h;
  map.store_.clear();
  map.m_ = 0;
  map.z_.resize(4, mi);
  for (int j = 0; j < mi; ++j)
    for (int k = 0; k < 4; ++k)
      if (!r.ranged(map.z_(k, j), "inducing pair coordinate (m)", -kMaxCoordM, kMaxCoordM)) return reset(r.error);
  std::uint64_t n = 0;
  if (!r.get(n, "reading count")) return reset(r.error);
  if (n > ReadingStore::kCapacity) return reset("reading count " + std::to_string(n) + " exceeds the store capacity 32768");
  // The sums' sizes follow from n: unit-variance kernel values are in [0, 1], readings within
  // the physical range, and a mean feature is at most a wall cap or 10 |log10| of a distance.
  const double nd = static_cast<double>(n), slack = 1.0 + 1e-9;
  const double max_y = std::max(-kMinRssiDbm, kMaxRssiDbm);
  const double max_h = std::max({1.0, static_cast<double>(c.wall_cap), 10.0 * std::log10(4.0 * kMaxCoordM),
                                 10.0 * std::abs(std::log10(c.d0))});
  if (!r.ranged(map.ts_.yty, "y'y", 0.0, nd * max_y * max_y * slack)) return reset(r.error);
  map.ks_.psi2.setZero(mi, mi);
  for (int i = 0; i < mi; ++i)
    for (int j = 0; j <= i; ++j)
      if (!r.ranged(map.ks_.psi2(i, j), "Psi2", -nd * slack - 1e-9, nd * slack + 1e-9)) return reset(r.error);
  map.ks_.kuf_y.resize(mi);
  for (int i = 0; i < mi; ++i)
    if (!r.ranged(map.ks_.kuf_y(i), "Kuf y", -nd * max_y * slack - 1e-9, nd * max_y * slack + 1e-9)) return reset(r.error);
  map.ks_.kuf_h.resize(mi, p);
  for (int i = 0; i < mi; ++i)
    for (int a = 0; a < p; ++a)
      if (!r.ranged(map.ks_.kuf_h(i, a), "Kuf H", -nd * max_h * slack - 1e-9, nd * max_h * slack + 1e-9)) return reset(r.error);
  map.ts_.hth.resize(p, p);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b)
      if (!r.ranged(map.ts_.hth(a, b), "H'H", -nd * max_h * max_h * slack - 1e-9, nd * max_h * max_h * slack + 1e-9)) return reset(r.error);
  map.ts_.hty.resize(p);
  for (int a = 0; a < p; ++a)
    if (!r.ranged(map.ts_.hty(a), "H'y", -nd * max_h * max_y * slack - 1e-9, nd * max_h * max_y * slack + 1e-9)) return reset(r.error);
  double kdiag = static_cast<double>(n);
  if (c.kernel == KernelKind::kReciprocal) {
    if (!r.finite(kdiag, "prior variance sum")) return reset(r.error);
    if (kdiag < 0.5 * static_cast<double>(n) - 1e-6 || kdiag > static_cast<double>(n) + 1e-6)
      return reset("prior variance sum " + std::to_string(kdiag) + " is outside [n/2, n] for " + std::to_string(n) + " readings");
  }
  std::uint8_t ready = 0;
  if (!r.get(ready, "posterior flag")) return reset(r.error);
  if (ready > 1) return reset("posterior flag " + std::to_string(ready) + " is not 0 or 1");
  if (ready == 1) {
    if (mi == 0) return reset("a posterior needs inducing pairs");
    map.alpha_.resize(mi);
    for (int i = 0; i < mi; ++i)
      if (!r.ranged(map.alpha_(i), "posterior alpha", -kMaxPosterior, kMaxPosterior)) return reset(r.error);
    map.s_.setZero(mi, mi);
    for (int i = 0; i < mi; ++i)
      for (int j = i; j < mi; ++j)
        if (!r.ranged(map.s_(i, j), "posterior factor", -kMaxPosterior, kMaxPosterior)) return reset(r.error);
    bool seen[kMaxInducing] = {};
    for (int i = 0; i < mi; ++i) {
      std::uint16_t v = 0;
      if (!r.get(v, "pivot order")) return reset(r.error);
      if (v >= m || seen[v]) return reset(r.fail("pivot order is not a permutation") ? "" : r.error);
      seen[v] = true;
      map.perm_[i] = v;
    }
  }
  for (int section = 0; section < (version >= 2 ? 2 : 1); ++section) {
    const bool censored = section == 1;
    const char* what = censored ? "stored censored reading" : "stored reading";
    const std::size_t capacity = censored ? ReadingStore::kCensoredCapacity : ReadingStore::kCapacity;
    std::uint32_t count = 0;
    if (!r.get(count, censored ? "stored censored reading count" : "stored reading count")) return reset(r.error);
    if (count > capacity)
      return reset(std::string(what) + " count " + std::to_string(count) + " exceeds the store capacity " + std::to_string(capacity));
    if ((flags & kFlagReadings) == 0 && count != 0) return reset("readings present but the header's flag says none");
    if (!r.need(static_cast<std::size_t>(count) * 48U, censored ? "stored censored readings" : "stored readings")) return reset(r.error);
    for (std::uint32_t i = 0; i < count; ++i) {
      Reading rd;
      rd.censored = censored;
      (void)r.get(rd.pair.src.x, "reading"); (void)r.get(rd.pair.src.y, "reading");
      (void)r.get(rd.pair.dst.x, "reading"); (void)r.get(rd.pair.dst.y, "reading");
      (void)r.get(rd.rssi_dbm, "reading"); (void)r.get(rd.pair.walls, "reading");
      (void)r.get(rd.robot, "reading"); (void)r.get(rd.seq, "reading");
      const double xy[4] = {rd.pair.src.x, rd.pair.src.y, rd.pair.dst.x, rd.pair.dst.y};
      for (double v : xy)
        if (!coord_in_range(v)) return reset(std::string(what) + " " + std::to_string(i) + ": " + outside("coordinate (m)", v, -kMaxCoordM, kMaxCoordM));
      if (!rssi_in_range(rd.rssi_dbm))
        return reset(std::string(what) + " " + std::to_string(i) + ": " + outside("signal (dBm)", rd.rssi_dbm, kMinRssiDbm, kMaxRssiDbm));
      const auto res = map.store_.add(rd);
      if (res != ReadingStore::AddResult::kAdded)
        return reset(std::string(what) + " " + std::to_string(i) + (res == ReadingStore::AddResult::kDuplicate ? " repeats an id" : " is not finite"));
    }
  }
  if (r.remaining() != 0) return reset(std::to_string(r.remaining()) + " unexpected bytes after the readings");
  map.ts_.n = static_cast<std::size_t>(n);
  map.ks_.kdiag = kdiag;
  map.m_ = mi;
  map.fits_ = fits;
  map.total_evaluations_ = evals;
  map.numeric_failures_ = failures;
  map.bound_ = bound;
  map.scale_inducing();
  map.posterior_ready_ = false;
  // The posterior is rebuilt from the stored sums (O(M^3)) rather than taken from the file: it
  // holds beta's posterior too, which the file does not store, and a file's factor could
  // disagree with its own sums.
  if (ready == 1 && !map.refresh()) return reset("the stored sums do not give a posterior (not positive definite)");
  meta = mt;
  meta.version = version;
  return Done{};
}

Status save_map_file(const std::string& path, const CommMap& map, const MapMeta& meta, bool with_readings) {
  // A fit gone wrong (a beta of -inf) is refused here rather than written as a file no reader
  // accepts.
  if (Status bad = validate_fields(map.config(), map.hyper(), meta); !bad)
    return Error{path + ": not written: the map's " + bad.error().message};
  const auto bytes = MapFileCodec::encode(map, meta, with_readings);
  AtomicFile f;
  if (Status s = f.open(path); !s) return Error{path + ": cannot open for writing (" + s.error().message + ")"};
  if (!f.write(bytes)) return f.write_error();
  return f.commit();
}

Status load_map_file(const std::string& path, CommMap& map, MapMeta& meta) {
  auto bytes = read_file(path, kMaxMapFileBytes);
  if (!bytes) {
    // The map is left empty, as after a failed decode.
    (void)MapFileCodec::decode({}, map, meta);
    return bytes.error();
  }
  if (Status s = MapFileCodec::decode(bytes.value(), map, meta); !s) return Error{path + ": " + s.error().message};
  return Done{};
}

}  // namespace commap::estimation
