// Decoding `commap-map serve` requests (serve_protocol.hpp). The messages are those serve has
// always replied with under 'E'; the ROS client (ros/commap_ros, map_query.py) raises them.
#include "tools/lib/serve_protocol.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include "common/le_bytes.hpp"

namespace commap::tools::serve {
namespace {

// 'P' before its pairs: u8 with_noise, f64 threshold, u32 n.
constexpr std::size_t kPredictHead = 13;
constexpr std::size_t kPairBytes = 32;
constexpr std::size_t kGridBytes = 25;

Error error_of(const char* message) { return Error{message}; }

bool inside(const std::array<double, 4>& b, Vec2 v) { return v.x >= b[0] && v.x <= b[2] && v.y >= b[1] && v.y <= b[3]; }

// A flag byte is 0 or 1 and a threshold a signal level in dBm (commap-map score's range): any
// other byte is a client that packs the frame wrong, which reading it as "true" or as a
// threshold of 1e300 dBm would hide.
Status check_flag_and_threshold(const char* op, std::uint8_t flag, double threshold) {
  char msg[160];
  if (flag > 1) {
    std::snprintf(msg, sizeof msg, "%s: the with_noise byte is %u, must be 0 or 1", op, static_cast<unsigned>(flag));
    return Error{msg};
  }
  if (!std::isfinite(threshold)) {
    std::snprintf(msg, sizeof msg, "%s: threshold is not finite", op);
    return Error{msg};
  }
  if (!(threshold >= kMinThresholdDbm && threshold <= kMaxThresholdDbm)) {
    std::snprintf(msg, sizeof msg, "%s: threshold %g dBm is outside %g..%g", op, threshold, kMinThresholdDbm,
                  kMaxThresholdDbm);
    return Error{msg};
  }
  return Done{};
}

Result<Request> decode_predict(std::span<const std::uint8_t> p, const Scope& scope) {
  if (p.size() < kPredictHead) return error_of("predict: request shorter than its header");
  const bool with_noise = p[0] != 0;
  const double threshold = le::get_f64(p.data() + 1);
  const std::uint32_t n = le::get_u32(p.data() + 9);
  // 64-bit arithmetic: 32 x a u32 count does not wrap, so a count the bytes do not hold is
  // refused here, before the pairs are allocated.
  if (p.size() != kPredictHead + std::uint64_t{kPairBytes} * n)
    return error_of("predict: request length does not match its pair count");
  char msg[240];
  // A variable, not an if-initialiser: with the latter gcc 12 under the sanitizers (make asan)
  // warns that the returned Request "may be used uninitialized", wrongly.
  const Status flags = check_flag_and_threshold("predict", p[0], threshold);
  if (!flags) return flags.error();
  PredictRequest req{with_noise, threshold, std::vector<estimation::LocationPair>(n)};
  // Finite, then inside, pair by pair: the first bad pair is the one named, whichever way it is bad.
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint8_t* at = p.data() + kPredictHead + kPairBytes * i;
    const Vec2 a{le::get_f64(at), le::get_f64(at + 8)}, c{le::get_f64(at + 16), le::get_f64(at + 24)};
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(c.x) || !std::isfinite(c.y)) {
      std::snprintf(msg, sizeof msg, "predict: pair %u: a coordinate is NaN or infinite", i);
      return error_of(msg);
    }
    if (scope.bounds && (!inside(*scope.bounds, a) || !inside(*scope.bounds, c))) {
      const auto& b = *scope.bounds;
      const Vec2 bad = inside(b, a) ? c : a;
      std::snprintf(msg, sizeof msg, "predict: pair %u: %s (%g, %g) is outside the map [%g, %g] x [%g, %g]", i,
                    inside(b, a) ? "destination" : "source", bad.x, bad.y, b[0], b[2], b[1], b[3]);
      return error_of(msg);
    }
    req.pairs[i] = {a, c, 0};
  }
  return Request{std::move(req)};
}

Result<Request> decode_grid(std::span<const std::uint8_t> p, const Scope& scope) {
  if (p.size() != kGridBytes) return error_of("grid: request is not 25 bytes");
  if (!scope.has_env) return error_of("grid: no environment (give --env)");
  const GridRequest req{{le::get_f64(p.data()), le::get_f64(p.data() + 8)}, p[16] != 0, le::get_f64(p.data() + 17)};
  if (!std::isfinite(req.source.x) || !std::isfinite(req.source.y) || !std::isfinite(req.threshold))
    return error_of("grid: the source or threshold is NaN or infinite");
  const Status flags = check_flag_and_threshold("grid", p[16], req.threshold);
  if (!flags) return flags.error();
  if (scope.bounds && !inside(*scope.bounds, req.source)) {
    const auto& b = *scope.bounds;
    char msg[240];
    std::snprintf(msg, sizeof msg, "grid: source (%g, %g) is outside the map [%g, %g] x [%g, %g]", req.source.x,
                  req.source.y, b[0], b[2], b[1], b[3]);
    return error_of(msg);
  }
  return Request{req};
}

}  // namespace

Result<Header> decode_header(std::span<const std::uint8_t> bytes) {
  char msg[120];
  if (bytes.size() < kHeaderBytes) {
    std::snprintf(msg, sizeof msg, "request header is %zu bytes, shorter than its %zu", bytes.size(), kHeaderBytes);
    return error_of(msg);
  }
  const Header h{bytes[0], le::get_u32(bytes.data() + 1)};
  if (h.length > kMaxPayload) {
    std::snprintf(msg, sizeof msg, "request of %u bytes is over the %u-byte limit; the stream is broken", h.length,
                  kMaxPayload);
    return error_of(msg);
  }
  return h;
}

Result<Request> decode_request(std::uint8_t op, std::span<const std::uint8_t> payload, const Scope& scope) {
  char msg[120];
  if (payload.size() > kMaxPayload) {
    std::snprintf(msg, sizeof msg, "request of %zu bytes is over the %u-byte limit", payload.size(), kMaxPayload);
    return error_of(msg);
  }
  switch (op) {
    case 'P': return decode_predict(payload, scope);
    case 'G': return decode_grid(payload, scope);
    case 'I':
      if (!payload.empty()) {
        std::snprintf(msg, sizeof msg, "info: takes no payload, got %zu bytes", payload.size());
        return error_of(msg);
      }
      return Request{InfoRequest{}};
    case 'L': {
      // A NUL would cut the path the file system sees short of the one asked for; a path is at
      // most PATH_MAX bytes.
      if (payload.size() > kMaxReloadPath) {
        std::snprintf(msg, sizeof msg, "reload: path of %zu bytes is over the %zu-byte limit", payload.size(), kMaxReloadPath);
        return error_of(msg);
      }
      for (std::size_t i = 0; i < payload.size(); ++i)
        if (payload[i] == 0 || payload[i] == '\n' || payload[i] == '\r') {
          std::snprintf(msg, sizeof msg, "reload: path has a %s at byte %zu", payload[i] == 0 ? "NUL" : "line break", i);
          return error_of(msg);
        }
      return Request{ReloadRequest{std::string(payload.begin(), payload.end())}};
    }
    default:
      std::snprintf(msg, sizeof msg, "unknown request 0x%02x", op);
      return error_of(msg);
  }
}

}  // namespace commap::tools::serve
