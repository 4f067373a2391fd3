// libFuzzer target: the `commap-map serve` request decoder (tools/lib/serve_protocol.hpp) over a
// stream of frames in three scopes; what it accepts is what the protocol allows, refusals say why.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>
#include <variant>

#include "common/le_bytes.hpp"
#include "tools/lib/serve_protocol.hpp"

using namespace commap::tools::serve;
namespace le = commap::le;

namespace {

// The scopes a request meets: serve with an environment, a map with only its recorded bounds,
// and one with neither.
const Scope kScopes[] = {
    {std::array<double, 4>{0.0, 0.0, 80.0, 30.0}, true},    // serve --env office
    {std::array<double, 4>{-5.0, -5.0, 5.0, 5.0}, false},  // a map's recorded bounds only
    {std::nullopt, false},                                  // neither
};

bool inside(const Scope& s, commap::Vec2 v) {
  if (!s.bounds) return true;
  const auto& b = *s.bounds;
  return v.x >= b[0] && v.x <= b[2] && v.y >= b[1] && v.y <= b[3];
}

bool finite(commap::Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

void check(std::uint8_t op, std::span<const std::uint8_t> payload, const Scope& scope) {
  const auto r = decode_request(op, payload, scope);
  if (!r.ok()) {
    // Info is refused only with a payload; reload only for a NUL, a line break or a path over
    // its limit; predict and grid say which check refused, any other op that it is unknown.
    if (op == 'I' && payload.empty()) std::abort();
    if (op == 'L' && payload.size() <= kMaxReloadPath &&
        std::none_of(payload.begin(), payload.end(), [](std::uint8_t b) { return b == 0 || b == '\n' || b == '\r'; }))
      std::abort();
    const char* want = op == 'P' ? "predict: " : op == 'G' ? "grid: " : op == 'I' ? "info: " : op == 'L' ? "reload: " : "unknown request 0x";
    const std::string& m = r.error().message;
    if (m.rfind(want, 0) != 0 || m.size() == std::char_traits<char>::length(want)) std::abort();
    return;
  }
  if (const auto* p = std::get_if<PredictRequest>(&r.value())) {
    if (op != 'P' || payload.size() != 13 + 32 * p->pairs.size() || !std::isfinite(p->threshold) ||
        p->threshold < kMinThresholdDbm || p->threshold > kMaxThresholdDbm || payload[0] > 1 ||
        p->threshold != le::get_f64(payload.data() + 1) || p->with_noise != (payload[0] != 0))
      std::abort();
    for (std::size_t i = 0; i < p->pairs.size(); ++i) {
      const auto& q = p->pairs[i];
      const std::uint8_t* at = payload.data() + 13 + 32 * i;
      if (!finite(q.src) || !finite(q.dst) || !inside(scope, q.src) || !inside(scope, q.dst) || q.walls != 0 ||
          q.src.x != le::get_f64(at) || q.src.y != le::get_f64(at + 8) || q.dst.x != le::get_f64(at + 16) ||
          q.dst.y != le::get_f64(at + 24))
        std::abort();
    }
  } else if (const auto* g = std::get_if<GridRequest>(&r.value())) {
    if (op != 'G' || payload.size() != 25 || !scope.has_env || !finite(g->source) || !inside(scope, g->source) ||
        !std::isfinite(g->threshold) || g->threshold < kMinThresholdDbm || g->threshold > kMaxThresholdDbm ||
        payload[16] > 1 || g->with_noise != (payload[16] == 1))
      std::abort();
  } else if (const auto* l = std::get_if<ReloadRequest>(&r.value())) {
    if (op != 'L' || l->path.size() != payload.size() || l->path.size() > kMaxReloadPath ||
        l->path.find_first_of(std::string("\0\n\r", 3)) != std::string::npos)
      std::abort();
  } else if (op != 'I' || !payload.empty()) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::span<const std::uint8_t> in(data, size);
  while (true) {
    const auto h = decode_header(in);
    if (!h.ok()) {
      // Refused only when short or over the bound.
      if (in.size() >= kHeaderBytes && le::get_u32(in.data() + 1) <= kMaxPayload) std::abort();
      return 0;
    }
    if (in.size() < kHeaderBytes || h.value().length > kMaxPayload) std::abort();
    in = in.subspan(kHeaderBytes);
    // A frame cut short by the end of the input is still decoded: its length disagreeing with
    // its content is what the decoder must catch.
    const std::size_t n = std::min<std::size_t>(h.value().length, in.size());
    for (const Scope& s : kScopes) check(h.value().op, in.first(n), s);
    in = in.subspan(n);
  }
}
