// Tests of the wire protocol (firmware/wire/): every message round-trips, a state's facts bit by
// bit; forged, replayed, too old, truncated, oversize, malformed and impossible datagrams are
// refused, counted, and change nothing; encode says why it refuses; the team key file; no
// allocation in encode and decode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <vector>

#include "common/le_bytes.hpp"
#include "firmware/wire/messages.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::firmware::wire {
namespace {

TeamKey test_key(std::uint8_t fill = 7) {
  std::array<std::uint8_t, kKeyBytes> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(fill + i);
  return TeamKey(std::span<const std::uint8_t, kKeyBytes>(k));
}

ReadingsMsg full_batch() {
  ReadingsMsg m;
  m.to = 3;
  m.final_merge = true;
  m.summary_count = kMaxSummaryPeers;
  for (int i = 0; i < kMaxSummaryPeers; ++i) m.summary[i] = {static_cast<std::uint16_t>(i), 1000u + i};
  m.count = kMaxBatchReadings;
  for (int i = 0; i < kMaxBatchReadings; ++i)
    m.readings[i] = {2, 40u + i, {1.5 + i, -2.25}, {30.125, 7.0 + i}, -40.5f - i, static_cast<std::uint8_t>(i % 6),
                     /*censored=*/i % 3 == 1};
  return m;
}

std::vector<Message> one_of_each() {
  std::vector<Message> v;
  StateMsg s;
  s.pose = {12.5, -3.25, 1.0};
  s.facts = StateFacts::kArrived | StateFacts::kWaitsHere;
  s.teammate = 1;
  s.step = 7;
  s.own.count = kMaxPathPoints;
  for (int i = 0; i < kMaxPathPoints; ++i) s.own.points[i] = {0.5 * i, 1.0};
  s.teammate_path.count = 2;
  s.teammate_path.points[0] = {5, 5};
  s.teammate_path.points[1] = {6, 7};
  v.push_back({0, 100, s});
  v.push_back({1, 101, PollMsg{77, kToAll}});
  v.push_back({2, 102, ReplyMsg{77, 1, {3.0, 4.0, -2.0}}});
  v.push_back({3, 103, full_batch()});
  v.push_back({4, 104, DirectiveMsg{9, 5, {10, 11}, {12, 13}, 600000}});
  v.push_back({5, 105, AckMsg{9, 4}});
  RmDirectiveMsg rm{10, 3, {20, 21}, {22, 23}, {24, 25}, 700000, {}};
  rm.waypoints.count = kMaxPathPoints;  // a full path: the largest RM directive fits too
  for (int i = 0; i < kMaxPathPoints; ++i) rm.waypoints.points[i] = {1.5 * i, -2.0};
  v.push_back({6, 106, rm});
  return v;
}

// A datagram of any header and body bytes, signed with `key` (to reach the body checks).
std::vector<std::uint8_t> signed_raw(const TeamKey& key, std::uint8_t version, std::uint8_t type, std::uint16_t sender,
                                     std::uint64_t seq, const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> d(kHeaderBytes + body.size() + kTagBytes);
  d[0] = version;
  d[1] = type;
  le::put_u16(&d[2], sender);
  le::put_u64(&d[4], seq);
  for (std::size_t i = 0; i < body.size(); ++i) d[kHeaderBytes + i] = body[i];
  const Tag t = key.sign(std::span(d).first(kHeaderBytes + body.size()));
  for (std::size_t i = 0; i < kTagBytes; ++i) d[kHeaderBytes + body.size() + i] = t[i];
  return d;
}

std::vector<std::uint8_t> encoded(const Message& m, const TeamKey& key) {
  std::vector<std::uint8_t> out(kMaxDatagram);
  const Encoded n = encode(m, key, out);
  EXPECT_TRUE(n.ok()) << to_string(n.error());
  out.resize(n.ok() ? n.value() : 0);
  return out;
}

// Why decode refused, or kAccepted (then the message is copied to *got).
constexpr std::optional<DecodeError> kAccepted;
std::optional<DecodeError> refusal(const Decoded& d, Message* got = nullptr) {
  if (!d.ok()) return d.error();
  if (got != nullptr) *got = d.value();
  return kAccepted;
}

TEST(Wire, EveryMessageRoundTripsAndFitsOneRadioPayload) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  for (const Message& m : one_of_each()) {
    const auto d = encoded(m, key);
    EXPECT_LE(d.size(), kMaxDatagram);
    Message got;
    ASSERT_EQ(refusal(decode(d, key, window, c, m.sender), &got), kAccepted) << static_cast<int>(m.type());
    EXPECT_EQ(got.sender, m.sender);
    EXPECT_EQ(got.seq, m.seq);
    ASSERT_EQ(got.body.index(), m.body.index());
    // Re-encoding what was decoded gives the same bytes: every field survived.
    EXPECT_EQ(encoded(got, key), d);
    if (const auto* s = std::get_if<StateMsg>(&got.body)) {
      EXPECT_EQ(s->teammate, 1);
      EXPECT_EQ(s->step, 7);
      EXPECT_EQ(s->facts, StateFacts::kArrived | StateFacts::kWaitsHere);
    }
  }
  EXPECT_EQ(c.accepted, 7u);
  EXPECT_EQ(c.rejected_total(), 0u);
}

TEST(Wire, FieldsSurviveExactly) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  const Message m{3, 5, full_batch()};
  Message got;
  ASSERT_EQ(refusal(decode(encoded(m, key), key, window, c), &got), kAccepted);
  const auto& b = std::get<ReadingsMsg>(got.body);
  const auto& a = std::get<ReadingsMsg>(m.body);
  EXPECT_TRUE(b.final_merge);
  EXPECT_EQ(b.count, a.count);
  for (int i = 0; i < a.count; ++i) {
    EXPECT_EQ(b.readings[i].seq, a.readings[i].seq);
    EXPECT_EQ(b.readings[i].src, a.readings[i].src);
    EXPECT_EQ(b.readings[i].dst, a.readings[i].dst);
    EXPECT_EQ(b.readings[i].rssi_dbm, a.readings[i].rssi_dbm);
    EXPECT_EQ(b.readings[i].walls, a.readings[i].walls);
    EXPECT_EQ(b.readings[i].censored, a.readings[i].censored) << i;
  }
  EXPECT_FALSE(b.readings[0].censored);
  EXPECT_TRUE(b.readings[1].censored);
  EXPECT_EQ(b.summary[15].held_below, 1015u);
}

// A state carries the facts its teammates act on, each a bit of the u8 after the pose (issue 19:
// not the sender's Mode); every combination survives, and each bit has its own name.
TEST(Wire, AStateCarriesItsFactsBitByBit) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  std::uint64_t seq = 1;
  for (unsigned facts = 0; facts <= 0xff; ++facts) {
    StateMsg s;
    s.pose = {1.0, 2.0, 0.5};
    s.facts = static_cast<std::uint8_t>(facts);
    const auto d = encoded({2, seq++, s}, key);
    ASSERT_EQ(d[kHeaderBytes + 3 * 8], facts);  // body: pose (3 f64), then the facts
    Message got;
    ASSERT_EQ(refusal(decode(d, key, window, c), &got), kAccepted) << facts;
    EXPECT_EQ(std::get<StateMsg>(got.body).facts, facts);
  }
  const std::uint8_t bits[] = {StateFacts::kArrived,   StateFacts::kPlanning,  StateFacts::kReplanning,
                               StateFacts::kAtSafePlace, StateFacts::kSurveying, StateFacts::kWaitsHere,
                               StateFacts::kStopped,   StateFacts::kFinished};
  std::uint8_t all = 0;
  for (const std::uint8_t b : bits) {
    EXPECT_EQ(b & (b - 1), 0) << "a fact is one bit";
    EXPECT_EQ(all & b, 0) << "and no two share it";
    all = static_cast<std::uint8_t>(all | b);
    EXPECT_STRNE(fact_name(b), "?");
    for (const std::uint8_t o : bits) {
      if (o == b) continue;
      EXPECT_STRNE(fact_name(b), fact_name(o));
    }
  }
  EXPECT_STREQ(fact_name(0), "?");
  EXPECT_STREQ(fact_name(StateFacts::kArrived | StateFacts::kWaitsHere), "?");
}

TEST(Wire, ForgedDatagramsAreRefusedAndChangeNothing) {
  const TeamKey key = test_key(), other = test_key(99);
  ReplayWindow window;
  WireCounters c;
  const Message m{2, 50, PollMsg{1, kToAll}};
  Message got;
  // Signed with another key.
  EXPECT_EQ(refusal(decode(encoded(m, other), key, window, c), &got), DecodeError::kForged);
  // Every single bit flipped, anywhere after the version byte.
  auto d = encoded(m, key);
  for (std::size_t i = 1; i < d.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto e = d;
      e[i] ^= static_cast<std::uint8_t>(1u << bit);
      const auto r = refusal(decode(e, key, window, c), &got);
      EXPECT_TRUE(r == DecodeError::kForged || r == DecodeError::kBadSender) << i << " " << bit;
    }
  }
  EXPECT_EQ(c.accepted, 0u);
  // The window was not moved by any of them: the genuine datagram still goes through.
  EXPECT_EQ(refusal(decode(d, key, window, c), &got), kAccepted);
  EXPECT_GT(c.rejected[static_cast<std::size_t>(DecodeError::kForged)], 8u * (d.size() - 5));
}

TEST(Wire, ReplaysAndTooOldAreRefused) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  Message got;
  const auto d100 = encoded({1, 100, PollMsg{}}, key);
  EXPECT_EQ(refusal(decode(d100, key, window, c), &got), kAccepted);
  EXPECT_EQ(refusal(decode(d100, key, window, c), &got), DecodeError::kReplayed);
  // Out of order within the window is fine, once.
  const auto d90 = encoded({1, 90, PollMsg{}}, key);
  EXPECT_EQ(refusal(decode(d90, key, window, c), &got), kAccepted);
  EXPECT_EQ(refusal(decode(d90, key, window, c), &got), DecodeError::kReplayed);
  EXPECT_EQ(refusal(decode(encoded({1, 100 + 64, PollMsg{}}, key), key, window, c), &got), kAccepted);
  EXPECT_EQ(refusal(decode(d90, key, window, c), &got), DecodeError::kTooOld);
  EXPECT_EQ(refusal(decode(d100, key, window, c), &got), DecodeError::kTooOld);
  // Another sender's sequence is its own.
  EXPECT_EQ(refusal(decode(encoded({2, 100, PollMsg{}}, key), key, window, c), &got), kAccepted);
  // A restarted robot starts above what it sent before (its start time in microseconds).
  EXPECT_EQ(refusal(decode(encoded({1, 5'000'000'000ULL, PollMsg{}}, key), key, window, c), &got), kAccepted);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(DecodeError::kReplayed)], 2u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(DecodeError::kTooOld)], 2u);
}

TEST(Wire, TruncatedOversizeVersionSenderAndTypeAreRefused) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  Message got;
  const auto d = encoded({1, 7, AckMsg{3, 0}}, key);
  for (std::size_t n = 0; n < kMinDatagram; ++n)
    EXPECT_EQ(refusal(decode(std::span(d).first(std::min(n, d.size())), key, window, c), &got), DecodeError::kTruncated) << n;
  std::vector<std::uint8_t> big(kMaxDatagram + 1, 0);
  EXPECT_EQ(refusal(decode(big, key, window, c), &got), DecodeError::kOversize);
  EXPECT_EQ(refusal(decode(signed_raw(key, kWireVersion + 1, 6, 1, 8, {3, 0, 0, 0, 0, 0}), key, window, c), &got),
            DecodeError::kBadVersion);
  // Versions 1 (readings without their flags byte), 2 (states without their step) and 3 (states
  // with the sender's mode where the facts are) are not read as this one.
  static_assert(kWireVersion == 4);
  EXPECT_EQ(refusal(decode(signed_raw(key, 1, 6, 1, 8, {3, 0, 0, 0, 0, 0}), key, window, c), &got), DecodeError::kBadVersion);
  EXPECT_EQ(refusal(decode(signed_raw(key, 2, 6, 1, 8, {3, 0, 0, 0, 0, 0}), key, window, c), &got), DecodeError::kBadVersion);
  EXPECT_EQ(refusal(decode(signed_raw(key, 3, 6, 1, 8, {3, 0, 0, 0, 0, 0}), key, window, c), &got), DecodeError::kBadVersion);
  EXPECT_EQ(refusal(decode(signed_raw(key, kWireVersion, 6, 64, 8, {3, 0, 0, 0, 0, 0}), key, window, c), &got), DecodeError::kBadSender);
  EXPECT_EQ(refusal(decode(d, key, window, c, /*expected_sender=*/2), &got), DecodeError::kBadSender);
  EXPECT_EQ(refusal(decode(signed_raw(key, kWireVersion, 0, 1, 8, {}), key, window, c), &got), DecodeError::kBadType);
  EXPECT_EQ(refusal(decode(signed_raw(key, kWireVersion, 8, 1, 9, {}), key, window, c), &got), DecodeError::kBadType);  // after kRmDirective
  EXPECT_EQ(c.accepted, 0u);
}

TEST(Wire, MalformedAndImpossibleBodiesAreRefused) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  Message got;
  std::uint64_t seq = 1;
  auto dec = [&](std::uint8_t type, const std::vector<std::uint8_t>& body) {
    return refusal(decode(signed_raw(key, kWireVersion, type, 1, seq++, body), key, window, c), &got);
  };
  // Ack: 6 bytes; 5 is short, 7 has a trailing byte.
  EXPECT_EQ(dec(6, {1, 0, 0, 0, 2}), DecodeError::kMalformed);
  EXPECT_EQ(dec(6, {1, 0, 0, 0, 2, 0, 9}), DecodeError::kMalformed);
  EXPECT_EQ(dec(6, {1, 0, 0, 0, 2, 0}), kAccepted);
  // Readings: a count over capacity.
  std::vector<std::uint8_t> batch = {0xff, 0xff, 0, 0, static_cast<std::uint8_t>(kMaxBatchReadings + 1)};
  EXPECT_EQ(dec(4, batch), DecodeError::kMalformed);
  // A reading with +20 dBm, one with NaN, one 1e308 m away.
  auto one_reading = [](float rssi, double x, std::uint8_t flags = 0) {
    std::vector<std::uint8_t> b = {0xff, 0xff, 0, 0, 1, 2, 0, 1, 0, 0, 0};
    std::uint8_t f[8];
    for (double v : {x, 0.0, 1.0, 1.0}) {
      le::put_f64(f, v);
      b.insert(b.end(), f, f + 8);
    }
    le::put_u32(f, std::bit_cast<std::uint32_t>(rssi));
    b.insert(b.end(), f, f + 4);
    b.push_back(0);      // walls
    b.push_back(flags);  // the reading's flags
    return b;
  };
  EXPECT_EQ(dec(4, one_reading(-50.0f, 2.0)), kAccepted);
  EXPECT_EQ(dec(4, one_reading(20.0f, 2.0)), DecodeError::kImpossibleValue);
  EXPECT_EQ(dec(4, one_reading(-1000.0f, 2.0)), DecodeError::kImpossibleValue);
  EXPECT_EQ(dec(4, one_reading(std::numeric_limits<float>::quiet_NaN(), 2.0)), DecodeError::kImpossibleValue);
  EXPECT_EQ(dec(4, one_reading(-50.0f, 1e308)), DecodeError::kImpossibleValue);
  EXPECT_EQ(dec(4, one_reading(-50.0f, std::numeric_limits<double>::infinity())), DecodeError::kImpossibleValue);
  // The reading's flags: bit 0 censored; any other bit is malformed, and so is a missing byte.
  ASSERT_EQ(dec(4, one_reading(-93.0f, 2.0, kReadingCensored)), kAccepted);
  EXPECT_TRUE(std::get<ReadingsMsg>(got.body).readings[0].censored);
  EXPECT_EQ(dec(4, one_reading(-93.0f, 2.0, 0x02)), DecodeError::kMalformed);
  EXPECT_EQ(dec(4, one_reading(-93.0f, 2.0, 0x80)), DecodeError::kMalformed);
  EXPECT_EQ(dec(4, one_reading(-93.0f, 2.0, 0xff)), DecodeError::kMalformed);
  auto no_flags = one_reading(-50.0f, 2.0);
  no_flags.pop_back();
  EXPECT_EQ(dec(4, no_flags), DecodeError::kMalformed);
  EXPECT_EQ(c.accepted, 3u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(DecodeError::kMalformed)], 7u);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(DecodeError::kImpossibleValue)], 5u);
}

TEST(Wire, EncodeRefusesWhatDoesNotFitOrIsNotFinite) {
  const TeamKey key = test_key();
  std::vector<std::uint8_t> out(kMaxDatagram);
  ReadingsMsg b = full_batch();
  b.count = kMaxBatchReadings + 1;
  auto error_of = [](const Encoded& e) { return e.ok() ? std::nullopt : std::optional<EncodeError>(e.error()); };
  EXPECT_EQ(error_of(encode({1, 1, b}, key, out)), EncodeError::kOutOfRange);
  StateMsg s;
  s.pose.x = std::nan("");
  EXPECT_EQ(error_of(encode({1, 1, s}, key, out)), EncodeError::kOutOfRange);
  EXPECT_EQ(error_of(encode({64, 1, PollMsg{}}, key, out)), EncodeError::kBadSender);  // beyond the team's range
  std::vector<std::uint8_t> small(20);
  EXPECT_EQ(error_of(encode({1, 1, full_batch()}, key, small)), EncodeError::kNoRoom);
  std::vector<std::uint8_t> tiny(kMinDatagram - 1);
  EXPECT_EQ(error_of(encode({1, 1, PollMsg{}}, key, tiny)), EncodeError::kNoRoom);
  EXPECT_EQ(error_of(encode({1, 1, PollMsg{}}, key, out)), std::nullopt);
}

TEST(Wire, EncodeAndDecodeDoNotAllocate) {
  const TeamKey key = test_key();
  ReplayWindow window;
  WireCounters c;
  std::array<std::uint8_t, kMaxDatagram> buf{};
  const Message m{3, 1, full_batch()};
  Message got;
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (std::uint64_t i = 1; i <= 100; ++i) {
    Message mi = m;
    mi.seq = i;
    const Encoded n = encode(mi, key, buf);
    ASSERT_TRUE(n.ok());
    const Decoded d = decode(std::span(buf).first(n.value()), key, window, c);
    ASSERT_TRUE(d.ok());
    got = d.value();
  }
  EXPECT_EQ(wire.violations(), 0u);
}

TEST(TeamKeyFile, HexRawAndBadFiles) {
  char dir[] = "/tmp/commap-key-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string d = dir;
  std::ofstream(d + "/hex") << "  000102030405060708090a0b0c0d0e0f101112131415161718191A1B1C1D1E1F\n";
  {
    std::ofstream raw(d + "/raw", std::ios::binary);
    for (int i = 0; i < 32; ++i) raw.put(static_cast<char>(i));
  }
  std::ofstream(d + "/short") << "0001";
  std::ofstream(d + "/bad") << std::string(63, '0') << "g";
  auto hex = TeamKey::from_file(d + "/hex");
  auto raw = TeamKey::from_file(d + "/raw");
  ASSERT_TRUE(hex.ok()) << hex.error().message;
  ASSERT_TRUE(raw.ok()) << raw.error().message;
  // The same key either way: a tag made with one verifies with the other.
  const std::vector<std::uint8_t> msg = {1, 2, 3};
  EXPECT_TRUE(raw.value().verify(msg, hex.value().sign(msg)));
  auto s = TeamKey::from_file(d + "/short");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(d + "/short: team key: 4 hexadecimal digits, expected 64"), std::string::npos) << s.error().message;
  auto b = TeamKey::from_file(d + "/bad");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("character 63 is not a hexadecimal digit"), std::string::npos) << b.error().message;
  auto dd = TeamKey::from_file(d);
  ASSERT_FALSE(dd.ok());
  EXPECT_NE(dd.error().message.find("is a directory"), std::string::npos);
  auto z = TeamKey::from_file("/dev/zero");
  ASSERT_FALSE(z.ok());
  EXPECT_NE(z.error().message.find("larger than the limit"), std::string::npos);
  std::system(("rm -rf '" + d + "'").c_str());
}

}  // namespace
}  // namespace commap::firmware::wire
