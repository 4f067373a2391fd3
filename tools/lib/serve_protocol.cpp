// Decoding `commap-map serve` requests (serve_protocol.hpp). The messages are those serve has
// always replied with under 'E'; the ROS client (ros/commap_ros, map_query.py) raises them.
#include "tools/lib/serve_protocol.hpp"

#include <cmath>
#include <cstdio>

#include "common/le_bytes.hpp"

namespace commap::tools::serve {
namespace {

// 'P' before its pairs: u8 with_noise, f64 threshold, u32 n.
constexpr std::size_t kPredictHead = 13;
constexpr std::size_t kPairBytes = 32;
constexpr std::size_t kGridBytes = 25;

Error error_of(const char* message) { return Error{message}; }

bool inside(const std::array<double, 4>& b, Vec2 v) { return v.x >= b[0] && v.x <= b[2] && v.y >= b[1] && v.y <= b[3]; }

Result<Request> decode_predict(std::span<const std::uint8_t> p, const Scope& scope) {
  if (p.size() < kPredictHead) return error_of("predict: request shorter than its header");
  const bool with_noise = p[0] != 0;
  const double threshold = le::get_f64(p.data() + 1);
  const std::uint32_t n = le::get_u32(p.data() + 9);
  // 64-bit arithmetic: 32 x a u32 count does not wrap, so a count the bytes do not hold is
  // refused here, before the pairs are allocated.
  if (p.size() != kPredictHead + std::uint64_t{kPairBytes} * n)
    return error_of("predict: request length does not match its pair count");
  if (!std::isfinite(threshold)) return error_of("predict: threshold is not finite");
  PredictRequest req{with_noise, threshold, std::vector<estimation::LocationPair>(n)};
  char msg[240];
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
    case 'I': return Request{InfoRequest{}};
    case 'L': return Request{ReloadRequest{std::string(payload.begin(), payload.end())}};
    default:
      std::snprintf(msg, sizeof msg, "unknown request 0x%02x", op);
      return error_of(msg);
  }
}

}  // namespace commap::tools::serve
