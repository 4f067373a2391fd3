// .cmap encoding and decoding (see map_file.hpp and README.md for the layout). Every length
// read from a file is checked against the bytes that remain before it is used.
#include "estimation/map_file.hpp"
#include "common/crc32.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

namespace commap::estimation {
namespace {

constexpr std::uint8_t kMagic[8] = {'C', 'M', 'A', 'P', 0x1a, '\n', 0x00, 0x01};
constexpr std::uint32_t kFlagReadings = 1;
constexpr std::size_t kMaxEnvBytes = 4096;

class Writer {
 public:
  std::vector<std::uint8_t> out;
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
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
    std::uint8_t tmp[sizeof(T)];
    std::memcpy(tmp, b_.data() + pos_, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(tmp, tmp + sizeof(T));
    std::memcpy(&v, tmp, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool finite(double& v, const char* what) {
    if (!get(v, what)) return false;
    if (!std::isfinite(v)) return fail(std::string(what) + " is not finite");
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

std::uint32_t crc32(std::span<const std::uint8_t> bytes) { return commap::crc32(bytes); }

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
  w.put<std::uint64_t>(map.n_);
  w.f64(map.yty_);
  for (int i = 0; i < m; ++i) for (int j = 0; j <= i; ++j) w.f64(map.ks_.psi2(i, j));
  for (int i = 0; i < m; ++i) w.f64(map.ks_.kuf_y(i));
  for (int i = 0; i < m; ++i) for (int a = 0; a < p; ++a) w.f64(map.ks_.kuf_h(i, a));
  for (int a = 0; a < p; ++a) for (int b = 0; b < p; ++b) w.f64(map.hth_(a, b));
  for (int a = 0; a < p; ++a) w.f64(map.hty_(a));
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
  const auto rs = map.store_.readings();
  w.put<std::uint32_t>(with_readings ? static_cast<std::uint32_t>(rs.size()) : 0U);
  if (with_readings) {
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

std::string MapFileCodec::decode(std::span<const std::uint8_t> bytes, CommMap& map, MapMeta& meta) {
  auto reset = [&](const std::string& why) {
    map.store_.clear();
    map.m_ = 0;
    map.n_ = 0;
    map.ks_.kdiag = 0.0;
    map.posterior_ready_ = false;
    map.posterior_readings_ = 0;
    return why;
  };
  if (bytes.size() < kMapFileHeaderSize) return reset("not a .cmap file: " + std::to_string(bytes.size()) + " bytes, shorter than the 32-byte header");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return reset("not a .cmap file: bad magic at byte 0");
  Reader hr(bytes.subspan(8, kMapFileHeaderSize - 8), 8);
  std::uint32_t version = 0, flags = 0, crc = 0, reserved = 0;
  std::uint64_t payload = 0;
  (void)hr.get(version, "version"); (void)hr.get(flags, "flags"); (void)hr.get(payload, "payload size");
  (void)hr.get(crc, "checksum"); (void)hr.get(reserved, "reserved");
  if (version != kMapFileVersion) return reset("unsupported .cmap version " + std::to_string(version) + " (this build reads version 1)");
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
  if (!r.get(mt.fit_time_ms, "fit time") || !r.get(fits, "fit count") || !r.get(evals, "evaluation count") ||
      !r.get(failures, "failure count") || !r.get(bound, "bound") || !r.get(env_len, "environment length"))
    return reset(r.error);
  if (env_len > kMaxEnvBytes) return reset("environment name of " + std::to_string(env_len) + " bytes is too long");
  if (!r.need(env_len, "environment name")) return reset(r.error);
  mt.env.resize(env_len);
  for (std::uint16_t i = 0; i < env_len; ++i) { std::uint8_t ch = 0; (void)r.get(ch, "environment name"); mt.env[i] = static_cast<char>(ch); }
  std::uint8_t has_bounds = 0;
  if (!r.get(has_bounds, "bounds flag")) return reset(r.error);
  mt.has_bounds = has_bounds != 0;
  for (double& b : mt.bounds) if (!r.finite(b, "bounds")) return reset(r.error);
  std::uint32_t m = 0;
  if (!r.get(m, "inducing pair count")) return reset(r.error);
  if (m > kMaxInducing) return reset("inducing pair count " + std::to_string(m) + " exceeds 256");
  const int mi = static_cast<int>(m), p = mean_feature_count(c.mean);
  map.config_ = c;
  map.hyper_ = h;
  map.store_.clear();
  map.m_ = 0;
  map.z_.resize(4, mi);
  for (int j = 0; j < mi; ++j) for (int k = 0; k < 4; ++k) if (!r.finite(map.z_(k, j), "inducing pair")) return reset(r.error);
  std::uint64_t n = 0;
  if (!r.get(n, "reading count") || !r.finite(map.yty_, "y'y")) return reset(r.error);
  map.ks_.psi2.setZero(mi, mi);
  for (int i = 0; i < mi; ++i) for (int j = 0; j <= i; ++j) if (!r.finite(map.ks_.psi2(i, j), "Psi2")) return reset(r.error);
  map.ks_.kuf_y.resize(mi);
  for (int i = 0; i < mi; ++i) if (!r.finite(map.ks_.kuf_y(i), "Kuf y")) return reset(r.error);
  map.ks_.kuf_h.resize(mi, p);
  for (int i = 0; i < mi; ++i) for (int a = 0; a < p; ++a) if (!r.finite(map.ks_.kuf_h(i, a), "Kuf H")) return reset(r.error);
  map.hth_.resize(p, p);
  for (int a = 0; a < p; ++a) for (int b = 0; b < p; ++b) if (!r.finite(map.hth_(a, b), "H'H")) return reset(r.error);
  map.hty_.resize(p);
  for (int a = 0; a < p; ++a) if (!r.finite(map.hty_(a), "H'y")) return reset(r.error);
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
    for (int i = 0; i < mi; ++i) if (!r.finite(map.alpha_(i), "posterior alpha")) return reset(r.error);
    map.s_.setZero(mi, mi);
    for (int i = 0; i < mi; ++i) for (int j = i; j < mi; ++j) if (!r.finite(map.s_(i, j), "posterior factor")) return reset(r.error);
    bool seen[kMaxInducing] = {};
    for (int i = 0; i < mi; ++i) {
      std::uint16_t v = 0;
      if (!r.get(v, "pivot order")) return reset(r.error);
      if (v >= m || seen[v]) return reset(r.fail("pivot order is not a permutation") ? "" : r.error);
      seen[v] = true;
      map.perm_[i] = v;
    }
  }
  std::uint32_t count = 0;
  if (!r.get(count, "stored reading count")) return reset(r.error);
  if (count > ReadingStore::kCapacity) return reset("stored reading count " + std::to_string(count) + " exceeds the store capacity 32768");
  if ((flags & kFlagReadings) == 0 && count != 0) return reset("readings present but the header's flag says none");
  if (!r.need(static_cast<std::size_t>(count) * 48U, "stored readings")) return reset(r.error);
  for (std::uint32_t i = 0; i < count; ++i) {
    Reading rd;
    (void)r.get(rd.pair.src.x, "reading"); (void)r.get(rd.pair.src.y, "reading");
    (void)r.get(rd.pair.dst.x, "reading"); (void)r.get(rd.pair.dst.y, "reading");
    (void)r.get(rd.rssi_dbm, "reading"); (void)r.get(rd.pair.walls, "reading");
    (void)r.get(rd.robot, "reading"); (void)r.get(rd.seq, "reading");
    const auto res = map.store_.add(rd);
    if (res != ReadingStore::AddResult::kAdded)
      return reset("stored reading " + std::to_string(i) + (res == ReadingStore::AddResult::kDuplicate ? " repeats an id" : " is not finite"));
  }
  if (r.remaining() != 0) return reset(std::to_string(r.remaining()) + " unexpected bytes after the readings");
  map.n_ = static_cast<std::size_t>(n);
  map.ks_.kdiag = kdiag;
  map.m_ = mi;
  map.fits_ = fits;
  map.total_evaluations_ = evals;
  map.numeric_failures_ = failures;
  map.bound_ = bound;
  map.scale_inducing();
  map.posterior_ready_ = false;
  if (ready == 1) {
    map.zs_p_.resize(mi, 4);
    map.alpha_p_.resize(mi);
    for (int i = 0; i < mi; ++i) {
      map.zs_p_.row(i) = map.zs_.row(map.perm_[i]);
      map.alpha_p_(i) = map.alpha_(map.perm_[i]);
    }
    map.posterior_ready_ = true;
    map.posterior_readings_ = map.store_.size();
  }
  meta = mt;
  return "";
}

std::string save_map_file(const std::string& path, const CommMap& map, const MapMeta& meta, bool with_readings) {
  const auto bytes = MapFileCodec::encode(map, meta, with_readings);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return path + ": cannot open for writing";
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) return path + ": write failed";
  return "";
}

std::string load_map_file(const std::string& path, CommMap& map, MapMeta& meta) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return path + ": cannot open";
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return path + ": read failed";
  const std::string err = MapFileCodec::decode(bytes, map, meta);
  return err.empty() ? "" : path + ": " + err;
}

}  // namespace commap::estimation
