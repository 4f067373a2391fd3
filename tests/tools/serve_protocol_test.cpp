// The `commap-map serve` request decoder (tools/lib/serve_protocol.hpp): what it accepts, and
// that every refusal's message names what is wrong (the serve process replies with it).
#include "tools/lib/serve_protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "common/le_bytes.hpp"

namespace {

using namespace commap::tools::serve;
using Bytes = std::vector<std::uint8_t>;

void put_f64(Bytes& b, double v) {
  b.resize(b.size() + 8);
  commap::le::put_f64(b.data() + b.size() - 8, v);
}

void put_u32(Bytes& b, std::uint32_t v) {
  b.resize(b.size() + 4);
  commap::le::put_u32(b.data() + b.size() - 4, v);
}

// A 'P' payload whose count field says `count` (normally the number of pairs).
Bytes predict_payload(const std::vector<std::array<double, 4>>& pairs, double threshold, std::uint32_t count) {
  Bytes b{1};
  put_f64(b, threshold);
  put_u32(b, count);
  for (const auto& p : pairs)
    for (double v : p) put_f64(b, v);
  return b;
}

Bytes predict_payload(const std::vector<std::array<double, 4>>& pairs, double threshold = -93.0) {
  return predict_payload(pairs, threshold, static_cast<std::uint32_t>(pairs.size()));
}

Bytes grid_payload(double x, double y, double threshold = -93.0) {
  Bytes b;
  put_f64(b, x);
  put_f64(b, y);
  b.push_back(0);
  put_f64(b, threshold);
  return b;
}

// The office environment's bounds, with an environment (as `serve --env office`).
const Scope kOffice{std::array<double, 4>{0.0, 0.0, 80.0, 30.0}, true};

// The message of a refusal; a failure (and "") when the request was accepted.
std::string refusal(const commap::Result<Request>& r) {
  EXPECT_FALSE(r.ok()) << "the request was accepted";
  return r.ok() ? "" : r.error().message;
}

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

TEST(ServeProtocol, HeaderDecodesOpAndLength) {
  const Bytes head{'P', 0x10, 0x02, 0x00, 0x00};
  const auto h = decode_header(head);
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(h.value().op, 'P');
  EXPECT_EQ(h.value().length, 0x210u);
}

TEST(ServeProtocol, TruncatedHeaderIsRefused) {
  for (std::size_t n = 0; n < kHeaderBytes; ++n) {
    const Bytes head(n, 'P');
    const auto h = decode_header(head);
    ASSERT_FALSE(h.ok()) << n << " bytes";
    EXPECT_EQ(h.error().message, "request header is " + std::to_string(n) + " bytes, shorter than its 5");
  }
}

TEST(ServeProtocol, LengthOverTheBoundIsABrokenStream) {
  Bytes head{'P'};
  put_u32(head, kMaxPayload);
  EXPECT_TRUE(decode_header(head).ok()) << "the bound itself is a request";
  head.resize(1);
  put_u32(head, kMaxPayload + 1);
  const auto h = decode_header(head);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().message, "request of 32000014 bytes is over the 32000013-byte limit; the stream is broken");
  head.resize(1);
  put_u32(head, 0xffffffffu);
  ASSERT_FALSE(decode_header(head).ok());
}

TEST(ServeProtocol, PayloadOverTheBoundIsRefused) {
  const Bytes big(std::size_t{kMaxPayload} + 1, 0);
  EXPECT_EQ(refusal(decode_request('L', big, kOffice)), "request of 32000014 bytes is over the 32000013-byte limit");
}

TEST(ServeProtocol, UnknownOpIsRefusedByItsCode) {
  EXPECT_EQ(refusal(decode_request('Z', {}, kOffice)), "unknown request 0x5a");
  EXPECT_EQ(refusal(decode_request(0x00, {}, kOffice)), "unknown request 0x00");
  EXPECT_EQ(refusal(decode_request('p', predict_payload({{1, 2, 3, 4}}), kOffice)), "unknown request 0x70")
      << "ops are case-sensitive";
}

TEST(ServeProtocol, PredictDecodesEveryPairInOrder) {
  const auto r = decode_request('P', predict_payload({{1, 2, 3, 4}, {80, 30, 0, 0}}, -90.5), kOffice);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& p = std::get<PredictRequest>(r.value());
  EXPECT_TRUE(p.with_noise);
  EXPECT_EQ(p.threshold, -90.5);
  ASSERT_EQ(p.pairs.size(), 2u);
  EXPECT_EQ(p.pairs[0].src.x, 1);
  EXPECT_EQ(p.pairs[0].src.y, 2);
  EXPECT_EQ(p.pairs[0].dst.x, 3);
  EXPECT_EQ(p.pairs[0].dst.y, 4);
  EXPECT_EQ(p.pairs[1].src.x, 80);  // the bounds are closed
  EXPECT_EQ(p.pairs[1].dst.y, 0);
  EXPECT_EQ(p.pairs[0].walls, 0);
}

TEST(ServeProtocol, PredictShorterThanItsHeaderIsRefused) {
  Bytes b = predict_payload({});
  b.pop_back();
  EXPECT_EQ(refusal(decode_request('P', b, kOffice)), "predict: request shorter than its header");
  EXPECT_EQ(refusal(decode_request('P', {}, kOffice)), "predict: request shorter than its header");
}

TEST(ServeProtocol, PredictLengthThatDisagreesWithItsPairCountIsRefused) {
  const std::string want = "predict: request length does not match its pair count";
  Bytes b = predict_payload({{1, 2, 3, 4}});
  b.pop_back();  // one byte short of the pair
  EXPECT_EQ(refusal(decode_request('P', b, kOffice)), want);
  b = predict_payload({{1, 2, 3, 4}});
  b.push_back(0);  // one byte over
  EXPECT_EQ(refusal(decode_request('P', b, kOffice)), want);
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}}, -93.0, 2), kOffice)), want);
  // A count of four billion pairs in 45 bytes: refused before 128 GB of pairs are allocated.
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}}, -93.0, 0xffffffffu), kOffice)), want);
  // 32 x 0x08000000 is 2^32: in u32 arithmetic 13 + 32 n would wrap to 13 and match the bytes.
  EXPECT_EQ(refusal(decode_request('P', predict_payload({}, -93.0, 0x08000000u), kOffice)), want);
}

TEST(ServeProtocol, ZeroPairsIsAnEmptyQueryUnlessBytesFollow) {
  // An empty query is answered with an empty reply (map_query.py may send one), not refused.
  const auto r = decode_request('P', predict_payload({}), kOffice);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(std::get<PredictRequest>(r.value()).pairs.empty());
  // A count of zero with a pair's bytes after it is a request that disagrees with itself.
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}}, -93.0, 0), kOffice)),
            "predict: request length does not match its pair count");
}

TEST(ServeProtocol, PredictNonFiniteThresholdIsRefused) {
  for (double t : {kNan, kInf, -kInf})
    EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}}, t), kOffice)),
              "predict: threshold is not finite");
}

TEST(ServeProtocol, PredictNanOrInfiniteCoordinateNamesThePair) {
  for (int k = 0; k < 4; ++k)
    for (double v : {kNan, kInf, -kInf}) {
      std::array<double, 4> bad{1, 2, 3, 4};
      bad[static_cast<std::size_t>(k)] = v;
      EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}, {5, 6, 7, 8}, bad}), kOffice)),
                "predict: pair 2: a coordinate is NaN or infinite")
          << "coordinate " << k << " = " << v;
    }
  // Without bounds (a map fitted without an environment) a non-finite position is still refused.
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{kNan, 2, 3, 4}}), Scope{})),
            "predict: pair 0: a coordinate is NaN or infinite");
}

TEST(ServeProtocol, PredictPairOutsideTheBoundsNamesThePairAndItsEnd) {
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 300, 4}}), kOffice)),
            "predict: pair 0: destination (300, 4) is outside the map [0, 80] x [0, 30]");
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}, {-0.5, 2, 300, 4}}), kOffice)),
            "predict: pair 1: source (-0.5, 2) is outside the map [0, 80] x [0, 30]");
  // The first bad pair is named, whichever way it is bad.
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 300, 4}, {kNan, 2, 3, 4}}), kOffice)),
            "predict: pair 0: destination (300, 4) is outside the map [0, 80] x [0, 30]");
  // No bounds: any finite position is asked.
  EXPECT_TRUE(decode_request('P', predict_payload({{1, 2, 300, 4}}), Scope{}).ok());
}

TEST(ServeProtocol, GridDecodesItsSource) {
  const auto r = decode_request('G', grid_payload(40, 10.5, -80), kOffice);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& g = std::get<GridRequest>(r.value());
  EXPECT_EQ(g.source.x, 40);
  EXPECT_EQ(g.source.y, 10.5);
  EXPECT_FALSE(g.with_noise);
  EXPECT_EQ(g.threshold, -80);
}

TEST(ServeProtocol, GridOfAnotherLengthIsRefused) {
  Bytes b = grid_payload(40, 10.5);
  b.push_back(0);
  EXPECT_EQ(refusal(decode_request('G', b, kOffice)), "grid: request is not 25 bytes");
  b.resize(24);
  EXPECT_EQ(refusal(decode_request('G', b, kOffice)), "grid: request is not 25 bytes");
}

TEST(ServeProtocol, GridWithoutAnEnvironmentIsRefused) {
  const Scope map_bounds_only{std::array<double, 4>{0.0, 0.0, 80.0, 30.0}, false};
  EXPECT_EQ(refusal(decode_request('G', grid_payload(40, 10.5), map_bounds_only)), "grid: no environment (give --env)");
}

TEST(ServeProtocol, GridNanOrInfiniteSourceOrThresholdIsRefused) {
  const std::string want = "grid: the source or threshold is NaN or infinite";
  EXPECT_EQ(refusal(decode_request('G', grid_payload(kNan, 10.5), kOffice)), want);
  EXPECT_EQ(refusal(decode_request('G', grid_payload(40, -kInf), kOffice)), want);
  EXPECT_EQ(refusal(decode_request('G', grid_payload(40, 10.5, kNan), kOffice)), want);
}

TEST(ServeProtocol, GridSourceOutsideTheMapIsRefused) {
  EXPECT_EQ(refusal(decode_request('G', grid_payload(81, 10.5), kOffice)),
            "grid: source (81, 10.5) is outside the map [0, 80] x [0, 30]");
}

TEST(ServeProtocol, ReloadCarriesItsPathAndInfoHasNoPayload) {
  const std::string path = "maps/m.cmap";
  auto r = decode_request('L', Bytes(path.begin(), path.end()), kOffice);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(std::get<ReloadRequest>(r.value()).path, path);
  r = decode_request('L', {}, kOffice);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(std::get<ReloadRequest>(r.value()).path.empty()) << "empty: the file served now";
  r = decode_request('I', {}, Scope{});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(std::holds_alternative<InfoRequest>(r.value()));
  // Bytes after an info request were ignored: a client that packs frames wrong.
  EXPECT_EQ(refusal(decode_request('I', Bytes{1, 2, 3}, Scope{})), "info: takes no payload, got 3 bytes");
}

// The decoder is strict: what the protocol does not define is refused, naming the field, not
// read leniently (a flag byte of 7 as true, a NUL cutting a reload path short).
TEST(ServeProtocol, FlagBytesThresholdsAndReloadPathsAreCheckedStrictly) {
  Bytes p = predict_payload({{1, 2, 3, 4}});
  p[0] = 7;
  EXPECT_EQ(refusal(decode_request('P', p, kOffice)), "predict: the with_noise byte is 7, must be 0 or 1");
  p[0] = 0;
  EXPECT_TRUE(decode_request('P', p, kOffice).ok());
  Bytes g = grid_payload(40, 10.5);
  g[16] = 2;
  EXPECT_EQ(refusal(decode_request('G', g, kOffice)), "grid: the with_noise byte is 2, must be 0 or 1");
  g[16] = 1;
  ASSERT_TRUE(decode_request('G', g, kOffice).ok());
  EXPECT_TRUE(std::get<GridRequest>(decode_request('G', g, kOffice).value()).with_noise);
  EXPECT_EQ(refusal(decode_request('P', predict_payload({{1, 2, 3, 4}}, 1e300), kOffice)),
            "predict: threshold 1e+300 dBm is outside -200..50");
  EXPECT_EQ(refusal(decode_request('G', grid_payload(40, 10.5, -201), kOffice)), "grid: threshold -201 dBm is outside -200..50");
  EXPECT_TRUE(decode_request('G', grid_payload(40, 10.5, 50), kOffice).ok());
  const std::string nul("maps/m.cmap\0.txt", 16);
  EXPECT_EQ(refusal(decode_request('L', Bytes(nul.begin(), nul.end()), kOffice)), "reload: path has a NUL at byte 11");
  const std::string nl = "maps/m.cmap\n";
  EXPECT_EQ(refusal(decode_request('L', Bytes(nl.begin(), nl.end()), kOffice)), "reload: path has a line break at byte 11");
  const Bytes long_path(kMaxReloadPath + 1, 'a');
  EXPECT_EQ(refusal(decode_request('L', long_path, kOffice)), "reload: path of 4097 bytes is over the 4096-byte limit");
  EXPECT_TRUE(decode_request('L', Bytes(kMaxReloadPath, 'a'), kOffice).ok());
}

}  // namespace
