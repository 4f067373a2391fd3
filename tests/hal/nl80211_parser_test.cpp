// The nl80211 message builders and parsers on canned kernel replies: family resolution,
// multi-part dumps, nested flag, PAD and unknown attributes, truncation, oversize lengths,
// NLMSG_ERROR and the 0 dBm rule.
#include <gtest/gtest.h>
#include <linux/genetlink.h>
#include <linux/netlink.h>
#include <linux/nl80211.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <vector>

#include "hal/fake/canned_netlink.hpp"
#include "hal/nl80211/netlink_writer.hpp"
#include "hal/nl80211/requests.hpp"
#include "hal/nl80211/station_parser.hpp"

namespace commap::hal::nl {
namespace {

constexpr std::uint16_t kFamily = 0x1c;

std::vector<std::uint8_t> bytes_of(const NetlinkWriter& w) {
  return {w.bytes().begin(), w.bytes().end()};
}

fake::CannedStation station(std::uint8_t last, std::int8_t signal) {
  fake::CannedStation s;
  s.mac = {0x02, 0, 0, 0, 0, last};
  s.signal = signal;
  return s;
}

struct Parsed {
  std::array<StationInfo, 8> out{};
  std::size_t n = 0;
};

TEST(Nl80211Requests, GetFamilyIsByteExact) {
  std::array<std::uint8_t, kMaxRequestBytes> buf{};
  const std::size_t n = build_get_family(buf, 7);
  // nlmsghdr {len 32, type 16 (GENL_ID_CTRL), flags 1 (REQUEST), seq 7, pid 0},
  // genlmsghdr {cmd 3 (GETFAMILY), version 1}, attr {len 12, type 2 (FAMILY_NAME)} "nl80211\0".
  const std::vector<std::uint8_t> expected = {
      32, 0, 0, 0, 16, 0, 1, 0, 7, 0, 0, 0, 0, 0, 0, 0, 3, 1, 0, 0,
      12, 0, 2, 0, 'n', 'l', '8', '0', '2', '1', '1', 0};
  ASSERT_EQ(n, expected.size());
  EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + n), expected);
}

TEST(Nl80211Requests, StationDumpAndOneStationAreByteExact) {
  std::array<std::uint8_t, kMaxRequestBytes> buf{};
  std::size_t n = build_station_dump(buf, kFamily, 9, 4);
  const std::vector<std::uint8_t> dump = {28, 0, 0, 0, kFamily, 0, 0x01, 0x03, 9, 0, 0, 0,
                                          0,  0, 0, 0, 17, 0, 0, 0, 8, 0, 3, 0, 4, 0, 0, 0};
  ASSERT_EQ(n, dump.size());
  EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + n), dump);

  n = build_station_get(buf, kFamily, 10, 4, {0xaa, 0xbb, 0xcc, 0xdd, 0xee, 0xff});
  const std::vector<std::uint8_t> one = {40, 0, 0, 0, kFamily, 0, 0x01, 0x00, 10, 0, 0, 0,
                                         0, 0, 0, 0, 17, 0, 0, 0, 8, 0, 3, 0, 4, 0, 0, 0,
                                         10, 0, 6, 0, 0xaa, 0xbb, 0xcc, 0xdd, 0xee, 0xff, 0, 0};
  ASSERT_EQ(n, one.size());
  EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + n), one);
  // Too small a buffer is refused, not overrun.
  std::array<std::uint8_t, 20> tiny{};
  EXPECT_EQ(build_station_get(tiny, kFamily, 1, 4, {}), 0u);
}

TEST(Nl80211Family, ResolvesTheIdFromAKernelLikeReply) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  fake::write_family_reply(w, 1, 0x22);
  const FamilyReply fr = parse_family_reply(w.bytes(), 1);
  ASSERT_EQ(fr.status, FamilyReply::Status::kFound);
  EXPECT_EQ(fr.family_id, 0x22);
  // Another sequence number is not our answer.
  EXPECT_EQ(parse_family_reply(w.bytes(), 2).status, FamilyReply::Status::kNoReply);
}

TEST(Nl80211Family, NoNl80211IsAnEnoentErrorReply) {
  std::array<std::uint8_t, 128> buf{};
  NetlinkWriter w(buf);
  fake::write_error(w, 1, ENOENT);
  const FamilyReply fr = parse_family_reply(w.bytes(), 1);
  EXPECT_EQ(fr.status, FamilyReply::Status::kKernelError);
  EXPECT_EQ(fr.error, ENOENT);
}

TEST(Nl80211Family, TruncatedAndIdlessRepliesAreMalformed) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  fake::write_family_reply(w, 1, 0x22);
  const FamilyReply cut = parse_family_reply(w.bytes().first(w.size() - 8), 1);
  EXPECT_EQ(cut.status, FamilyReply::Status::kMalformed);
  EXPECT_EQ(cut.report.problem, Problem::kTruncatedMessage);

  NetlinkWriter w2(buf);
  w2.begin_message(GENL_ID_CTRL, 0, 1);
  w2.genl_header(CTRL_CMD_NEWFAMILY, 2);
  w2.put_string(CTRL_ATTR_FAMILY_NAME, "nl80211");
  w2.end_message();
  EXPECT_EQ(parse_family_reply(w2.bytes(), 1).status, FamilyReply::Status::kNoFamilyId);
}

TEST(Nl80211Dump, MultiPartOverSeveralChunksEndsAtDone) {
  const auto chunks = fake::reference_session(kFamily);
  ASSERT_EQ(chunks.size(), 3u);
  StationDumpParser p;
  p.begin(kFamily, 2);
  Parsed r;
  EXPECT_EQ(p.feed(chunks[1], r.out, r.n).state, DumpState::kMore);
  EXPECT_EQ(r.n, 2u);
  EXPECT_EQ(p.feed(chunks[2], r.out, r.n).state, DumpState::kDone);
  ASSERT_EQ(r.n, 3u);

  const StationInfo& a = r.out[0];
  EXPECT_EQ(a.mac, (MacAddress{0x02, 0, 0, 0, 0, 1}));
  EXPECT_EQ(a.signal_dbm, -48);
  EXPECT_EQ(a.signal_avg_dbm, -50);
  EXPECT_EQ(a.inactive_ms, 40u);
  EXPECT_EQ(a.rx_bytes, 5'000'000'000ULL);  // the 64-bit counter wins over the wrapped u32
  EXPECT_EQ(a.tx_bytes, 123'456u);
  EXPECT_EQ(a.rx_packets, 1520u);
  EXPECT_EQ(a.tx_packets, 1490u);
  EXPECT_EQ(a.tx_retries, 12u);
  EXPECT_EQ(a.tx_failed, 1u);
  EXPECT_EQ(a.ifindex, 3u);
  EXPECT_EQ(a.generation, 7u);

  const StationInfo& b = r.out[1];  // STA_INFO without NLA_F_NESTED
  EXPECT_EQ(b.signal_dbm, -71);
  EXPECT_FALSE(b.signal_avg_dbm.has_value());
  EXPECT_EQ(b.inactive_ms, 880u);
  EXPECT_EQ(b.rx_bytes, 1000u);

  const StationInfo& c = r.out[2];  // 0 dBm: no reading; unknown attributes skipped
  EXPECT_FALSE(c.signal_dbm.has_value());
  EXPECT_FALSE(c.signal_avg_dbm.has_value());
  EXPECT_EQ(c.inactive_ms, 59'000u);

  const NetlinkCounters& k = p.counters();
  EXPECT_EQ(k.stations, 3u);
  EXPECT_EQ(k.dumps_done, 1u);
  EXPECT_EQ(k.no_signal, 2u);
  EXPECT_EQ(k.unknown_attributes, 2u);  // one at the top level, one inside STA_INFO
  EXPECT_EQ(k.skipped_attributes, 3u);  // the CHAIN_SIGNAL nests of the three stations
  EXPECT_EQ(k.truncated + k.bad_lengths + k.bad_attributes, 0u);
}

TEST(Nl80211Dump, NestedFlagDoesNotChangeTheResult) {
  for (bool flag : {true, false}) {
    std::array<std::uint8_t, 512> buf{};
    NetlinkWriter w(buf);
    auto s = station(9, -55);
    s.nested_flag = flag;
    fake::write_station(w, kFamily, 1, s);
    StationDumpParser p;
    p.begin(kFamily, 1);
    Parsed r;
    EXPECT_EQ(p.feed(w.bytes(), r.out, r.n).state, DumpState::kMore);
    ASSERT_EQ(r.n, 1u) << "nested flag " << flag;
    EXPECT_EQ(r.out[0].signal_dbm, -55);
    EXPECT_EQ(p.counters().unknown_attributes, 0u);
    EXPECT_EQ(p.counters().skipped_attributes, 1u);  // CHAIN_SIGNAL (nested): known, not read
  }
}

TEST(Nl80211Dump, PadBeforeU64IsSkippedAndTheValueRead) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  auto s = station(4, -60);
  s.rx_bytes.reset();
  s.rx_bytes64 = 0x0123456789abcdefULL;
  s.tx_bytes64 = 42;
  fake::write_station(w, kFamily, 1, s);
  // The writer put a PAD attribute before at least one of the 64-bit values.
  bool saw_pad = false;
  for (std::size_t i = 0; i + 4 <= w.size(); i += 4)
    if (load<std::uint16_t>(w.bytes().data() + i) == 4 &&
        load<std::uint16_t>(w.bytes().data() + i + 2) == NL80211_STA_INFO_PAD)
      saw_pad = true;
  EXPECT_TRUE(saw_pad);
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  p.feed(w.bytes(), r.out, r.n);
  ASSERT_EQ(r.n, 1u);
  EXPECT_EQ(r.out[0].rx_bytes, 0x0123456789abcdefULL);
  EXPECT_EQ(r.out[0].tx_bytes, 42u);
}

TEST(Nl80211Dump, ZeroAndPositiveDbmAreNoReadingButMinusOneIs) {
  std::array<std::uint8_t, 2048> buf{};
  NetlinkWriter w(buf);
  fake::write_station(w, kFamily, 1, station(1, 0));
  fake::write_station(w, kFamily, 1, station(2, 5));
  fake::write_station(w, kFamily, 1, station(3, -1));
  fake::write_station(w, kFamily, 1, station(4, -128));
  fake::write_done(w, 1);
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  EXPECT_EQ(p.feed(w.bytes(), r.out, r.n).state, DumpState::kDone);
  ASSERT_EQ(r.n, 4u);
  EXPECT_FALSE(r.out[0].signal_dbm);
  EXPECT_FALSE(r.out[1].signal_dbm);
  EXPECT_EQ(r.out[2].signal_dbm, -1);
  EXPECT_EQ(r.out[3].signal_dbm, -128);
  EXPECT_EQ(p.counters().no_signal, 2u);
}

TEST(Nl80211Dump, TruncatedChunkIsRejectedAndCounted) {
  std::array<std::uint8_t, 1024> buf{};
  NetlinkWriter w(buf);
  fake::write_station(w, kFamily, 1, station(1, -50));
  const std::size_t first = w.size();
  fake::write_station(w, kFamily, 1, station(2, -52));
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  // Cut inside the second message's body.
  FeedResult f = p.feed(w.bytes().first(first + 30), r.out, r.n);
  EXPECT_EQ(f.state, DumpState::kMalformed);
  EXPECT_EQ(f.report.problem, Problem::kTruncatedMessage);
  EXPECT_EQ(f.report.offset, first);
  EXPECT_EQ(f.report.available, 30u);
  EXPECT_EQ(r.n, 1u);  // the intact first station is kept
  // Cut inside the second message's header.
  f = p.feed(w.bytes().first(first + 10), r.out, r.n);
  EXPECT_EQ(f.report.problem, Problem::kTruncatedHeader);
  EXPECT_EQ(p.counters().truncated, 2u);
}

TEST(Nl80211Dump, OversizeAndUndersizeLengthsAreBounded) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  fake::write_station(w, kFamily, 1, station(1, -50));
  std::vector<std::uint8_t> msg = bytes_of(w);
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;

  // nlmsg_len larger than the chunk.
  auto big = msg;
  store<std::uint32_t>(big.data(), 0xfffffff0u);
  EXPECT_EQ(p.feed(big, r.out, r.n).report.problem, Problem::kTruncatedMessage);
  // nlmsg_len under the header.
  auto small = msg;
  store<std::uint32_t>(small.data(), 8);
  {
    const FeedResult fs = p.feed(small, r.out, r.n);
    EXPECT_EQ(fs.report.problem, Problem::kBadMessageLength);
    EXPECT_EQ(fs.report.claimed, 8u);
    EXPECT_EQ(fs.report.available, small.size());  // the bytes that remain, not the header size
  }
  // The first attribute (IFINDEX at offset 20) claims more than the message holds.
  auto attr = msg;
  store<std::uint16_t>(attr.data() + 20, 0xfff0);
  FeedResult f = p.feed(attr, r.out, r.n);
  EXPECT_EQ(f.report.problem, Problem::kBadAttributeLength);
  EXPECT_EQ(f.report.offset, 20u);
  // An attribute length under its own header.
  store<std::uint16_t>(attr.data() + 20, 2);
  EXPECT_EQ(p.feed(attr, r.out, r.n).report.problem, Problem::kBadAttributeLength);
  // The STA_INFO nest is fine but an attribute inside it claims past the nest's end: find the
  // nest (type 21 with the nested flag) and corrupt its first member.
  auto nest = msg;
  std::size_t at = 0;
  for (std::size_t i = 20; i + 4 <= nest.size(); i += 4)
    if ((load<std::uint16_t>(nest.data() + i + 2) & kNlaTypeMask) == NL80211_ATTR_STA_INFO) at = i;
  ASSERT_NE(at, 0u);
  const std::uint16_t nest_len = load<std::uint16_t>(nest.data() + at);
  store<std::uint16_t>(nest.data() + at + 4, static_cast<std::uint16_t>(nest_len));
  f = p.feed(nest, r.out, r.n);
  EXPECT_EQ(f.report.problem, Problem::kBadAttributeLength);
  EXPECT_EQ(f.report.offset, at + 4);
  EXPECT_EQ(r.n, 0u);  // nothing invented from broken messages
  EXPECT_EQ(p.counters().bad_lengths, 4u);
  EXPECT_EQ(p.counters().truncated, 1u);
}

TEST(Nl80211Dump, WrongSizedKnownAttributeIsRejected) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  w.begin_message(kFamily, NLM_F_MULTI, 1);
  w.genl_header(NL80211_CMD_NEW_STATION);
  const MacAddress mac{2, 0, 0, 0, 0, 1};
  w.put_bytes(NL80211_ATTR_MAC, mac.data(), 5);  // 5-byte MAC
  w.end_message();
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  const FeedResult f = p.feed(w.bytes(), r.out, r.n);
  EXPECT_EQ(f.report.problem, Problem::kBadAttributeSize);
  EXPECT_EQ(f.report.claimed, 5u);
  EXPECT_EQ(f.report.available, 6u);
  EXPECT_EQ(p.counters().bad_attributes, 1u);
}

TEST(Nl80211Dump, ErrorReplyCarriesTheErrno) {
  std::array<std::uint8_t, 128> buf{};
  NetlinkWriter w(buf);
  fake::write_error(w, 1, ENODEV);
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  const FeedResult f = p.feed(w.bytes(), r.out, r.n);
  EXPECT_EQ(f.state, DumpState::kKernelError);
  EXPECT_EQ(f.error, ENODEV);
  EXPECT_EQ(p.counters().error_replies, 1u);
  // An error message too short to hold the errno is malformed, not read past its end.
  NetlinkWriter w2(buf);
  w2.begin_message(NLMSG_ERROR, 0, 1);
  w2.put_raw("\x01\x02", 2);
  w2.end_message();
  std::vector<std::uint8_t> shortmsg = bytes_of(w2);
  store<std::uint32_t>(shortmsg.data(), 18);
  EXPECT_EQ(p.feed(std::span<const std::uint8_t>(shortmsg).first(18), r.out, r.n).report.problem,
            Problem::kTruncatedPayload);
}

TEST(Nl80211Dump, NonsenseErrnoValuesAreEprotoNotOverflow) {
  // Found by fuzz_netlink_station: -INT32_MIN overflows.
  for (std::int32_t v : {std::int32_t{INT32_MIN}, std::int32_t{5}, std::int32_t{-5000}}) {
    std::array<std::uint8_t, 128> buf{};
    NetlinkWriter w(buf);
    w.begin_message(NLMSG_ERROR, 0, 1);
    w.put_raw(&v, 4);
    w.end_message();
    StationDumpParser p;
    p.begin(kFamily, 1);
    Parsed r;
    const FeedResult f = p.feed(w.bytes(), r.out, r.n);
    EXPECT_EQ(f.state, DumpState::kKernelError);
    EXPECT_EQ(f.error, EPROTO) << v;
    EXPECT_EQ(parse_family_reply(w.bytes(), 1).error, EPROTO) << v;
  }
}

TEST(Nl80211Dump, StaleSequenceNumbersAndOtherFamiliesAreSkipped) {
  std::array<std::uint8_t, 2048> buf{};
  NetlinkWriter w(buf);
  fake::write_station(w, kFamily, 4, station(1, -50));  // answer to an earlier request
  fake::write_done(w, 4);
  fake::write_station(w, kFamily + 1, 5, station(2, -50));  // another family
  fake::write_station(w, kFamily, 5, station(3, -57));
  fake::write_done(w, 5);
  StationDumpParser p;
  p.begin(kFamily, 5);
  Parsed r;
  EXPECT_EQ(p.feed(w.bytes(), r.out, r.n).state, DumpState::kDone);
  ASSERT_EQ(r.n, 1u);
  EXPECT_EQ(r.out[0].mac[5], 3);
  EXPECT_EQ(p.counters().foreign, 3u);
}

TEST(Nl80211Dump, FamilyTakenAsFoundWhenUnknown) {
  std::array<std::uint8_t, 1024> buf{};
  NetlinkWriter w(buf);
  fake::write_station(w, 0x33, 1, station(1, -50));
  fake::write_station(w, 0x34, 1, station(2, -50));  // a second family is then foreign
  StationDumpParser p;
  p.begin(std::nullopt, std::nullopt);
  Parsed r;
  p.feed(w.bytes(), r.out, r.n);
  EXPECT_EQ(p.family(), 0x33);
  EXPECT_EQ(r.n, 1u);
}

TEST(Nl80211Dump, OneStationReplyWithoutMultiIsComplete) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  fake::write_station(w, kFamily, 1, station(7, -66), /*multi=*/false);
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  EXPECT_EQ(p.feed(w.bytes(), r.out, r.n).state, DumpState::kDone);
  EXPECT_EQ(r.n, 1u);
}

TEST(Nl80211Dump, StationWithoutMacIsCountedNotInvented) {
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  w.begin_message(kFamily, NLM_F_MULTI, 1);
  w.genl_header(NL80211_CMD_NEW_STATION);
  w.put_u32(NL80211_ATTR_IFINDEX, 3);
  w.end_message();
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  EXPECT_EQ(p.feed(w.bytes(), r.out, r.n).state, DumpState::kMore);
  EXPECT_EQ(r.n, 0u);
  EXPECT_EQ(p.counters().missing_mac, 1u);
}

TEST(Nl80211Dump, FullOutputCountsOverflow) {
  std::array<std::uint8_t, 4096> buf{};
  NetlinkWriter w(buf);
  for (std::uint8_t i = 0; i < 5; ++i) fake::write_station(w, kFamily, 1, station(i, -50));
  fake::write_done(w, 1);
  StationDumpParser p;
  p.begin(kFamily, 1);
  std::array<StationInfo, 3> out{};
  std::size_t n = 0;
  EXPECT_EQ(p.feed(w.bytes(), out, n).state, DumpState::kDone);
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(p.counters().overflow, 2u);
}

TEST(Nl80211Dump, DoneCarryingANegativeErrnoIsAnError) {
  std::array<std::uint8_t, 128> buf{};
  NetlinkWriter w(buf);
  w.begin_message(NLMSG_DONE, NLM_F_MULTI, 1);
  const std::int32_t err = -EINVAL;
  w.put_raw(&err, 4);
  w.end_message();
  StationDumpParser p;
  p.begin(kFamily, 1);
  Parsed r;
  const FeedResult f = p.feed(w.bytes(), r.out, r.n);
  EXPECT_EQ(f.state, DumpState::kKernelError);
  EXPECT_EQ(f.error, EINVAL);
}

}  // namespace
}  // namespace commap::hal::nl
