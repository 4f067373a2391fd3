// The request side of `commap-map serve`'s framed protocol (tools/README.md, "commap-map
// serve"): frame headers and payloads decoded and checked without I/O, for serve and its fuzz target.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "common/result.hpp"
#include "common/vec2.hpp"
#include "estimation/types.hpp"

namespace commap::tools::serve {

// op (1 byte) | u32 payload length, little-endian.
inline constexpr std::size_t kHeaderBytes = 5;
// A request is at most a million pairs (32 MB): a bigger length is a broken stream, not a query.
inline constexpr std::uint32_t kMaxPayload = 8 + 1 + 4 + 32u * 1000000u;

// A predict or grid threshold is a signal level: commap-map score's range.
inline constexpr double kMinThresholdDbm = -200.0;
inline constexpr double kMaxThresholdDbm = 50.0;
// A reload path is at most PATH_MAX bytes.
inline constexpr std::size_t kMaxReloadPath = 4096;

struct Header {
  std::uint8_t op = 0;
  std::uint32_t length = 0;  // at most kMaxPayload
};

// The first kHeaderBytes of `bytes`. Refuses fewer bytes, and a length over kMaxPayload: the
// stream is then broken (no later frame boundary can be trusted), not just the request.
Result<Header> decode_header(std::span<const std::uint8_t> bytes);

// What the served map lets a request ask. The bounds are those queries must lie in (the
// environment's, else the map's recorded ones); without them any finite position is asked.
struct Scope {
  std::optional<std::array<double, 4>> bounds;  // xmin, ymin, xmax, ymax
  bool has_env = false;                         // a grid needs an environment to draw on
};

// 'P': u8 with_noise (0 or 1), f64 threshold (dBm, kMinThresholdDbm..kMaxThresholdDbm), u32 n,
// n x (x_src, y_src, x_dst, y_dst).
struct PredictRequest {
  bool with_noise = false;
  double threshold = 0.0;
  std::vector<estimation::LocationPair> pairs;  // walls 0: the server counts them in its map
};
// 'G': f64 x, f64 y (the source), u8 with_noise (0 or 1), f64 threshold (dBm, as 'P').
struct GridRequest {
  Vec2 source;
  bool with_noise = false;
  double threshold = 0.0;
};
// 'I': no payload.
struct InfoRequest {};
// 'L': a .cmap path (at most kMaxReloadPath bytes, no NUL or line break); empty asks for the
// file served now again.
struct ReloadRequest {
  std::string path;
};
using Request = std::variant<PredictRequest, GridRequest, InfoRequest, ReloadRequest>;

// The request `op` with `payload`, or an Error naming what is wrong (the pair's index for a
// non-finite or out-of-bounds pair), the message serve replies with under 'E'. Checks run in a
// fixed order, so a request with several faults always names the same one. Allocates at most
// in proportion to the payload, which must be at most kMaxPayload bytes: a pair count the bytes
// do not hold is refused before anything is allocated for it.
Result<Request> decode_request(std::uint8_t op, std::span<const std::uint8_t> payload, const Scope& scope);

}  // namespace commap::tools::serve
