// The nl80211 station reader over canned kernel replies: requests it sends, readings it makes,
// failures it reports, and a poll that never allocates.
#include <gtest/gtest.h>
#include <linux/netlink.h>
#include <linux/nl80211.h>

#include <array>
#include <cerrno>
#include <vector>

#include "hal/fake/canned_netlink.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "hal/nl80211/netlink_writer.hpp"
#include "hal/nl80211/station_reader.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::nl {
namespace {

constexpr std::uint16_t kFamily = 0x1d;
constexpr std::uint32_t kIfindex = 3;

struct Rig {
  fake::CannedTransport transport;
  VirtualClock clock{1'000 * kNanosPerSecond};
  PeerTable peers;
  StationReader reader;
  explicit Rig(bool echo = true)
      : transport(echo), reader(transport, clock, peers, StationReaderConfig{kIfindex, kFamily, 100 * kNanosPerMilli}) {
    EXPECT_TRUE(peers.add({0x02, 0, 0, 0, 0, 1}, 11));
    EXPECT_TRUE(peers.add({0x02, 0, 0, 0, 0, 2}, 12));
  }
  void queue_reference_dump() {
    const auto chunks = fake::reference_session(kFamily);
    transport.queue(chunks[1]);
    transport.queue(chunks[2]);
  }
};

TEST(Nl80211Reader, PollSendsADumpAndReportsPeersWithASignal) {
  Rig rig;
  rig.queue_reference_dump();
  std::array<RssiReading, 8> out{};
  const auto n = rig.reader.poll(out);
  ASSERT_TRUE(n.has_value());
  ASSERT_EQ(*n, 2u);  // the third peer reports 0 dBm: no reading
  EXPECT_EQ(out[0].robot_id, 11);
  EXPECT_EQ(out[0].signal_dbm, -48.0);
  EXPECT_EQ(out[0].signal_avg_dbm, -50.0);
  EXPECT_EQ(out[0].age, 40 * kNanosPerMilli);
  EXPECT_EQ(out[0].stamp, rig.clock.now());
  EXPECT_EQ(out[1].robot_id, 12);
  EXPECT_EQ(out[1].signal_dbm, -71.0);
  EXPECT_FALSE(out[1].signal_avg_dbm.has_value());

  const auto req = rig.transport.last_request();
  ASSERT_EQ(req.size(), 28u);
  EXPECT_EQ(load<std::uint16_t>(req.data() + 4), kFamily);
  EXPECT_EQ(load<std::uint16_t>(req.data() + 6), NLM_F_REQUEST | NLM_F_DUMP);
  EXPECT_EQ(req[16], NL80211_CMD_GET_STATION);
  EXPECT_EQ(load<std::uint32_t>(req.data() + 24), kIfindex);
  EXPECT_EQ(rig.reader.counters().failures, 0u);
}

TEST(Nl80211Reader, PollStationsKeepsPeersWithoutASignal) {
  Rig rig;
  rig.queue_reference_dump();
  std::array<StationInfo, 8> out{};
  const auto n = rig.reader.poll_stations(out);
  ASSERT_EQ(n, 3u);
  EXPECT_FALSE(out[2].signal_dbm.has_value());
}

TEST(Nl80211Reader, PollDoesNotAllocate) {
  Rig rig;
  for (int i = 0; i < 20; ++i) rig.queue_reference_dump();
  std::array<RssiReading, 8> out{};
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 20; ++i) {
    const auto n = rig.reader.poll(out);
    ASSERT_EQ(n, 2u);
  }
  EXPECT_EQ(wire.violations(), 0u);
}

TEST(Nl80211Reader, QueryAsksForOneMacAndReadsTheSingleReply) {
  Rig rig;
  std::array<std::uint8_t, 512> buf{};
  NetlinkWriter w(buf);
  fake::CannedStation s = fake::reference_stations()[1];
  fake::write_station(w, kFamily, 0, s, /*multi=*/false);
  rig.transport.queue(w.bytes());
  const auto r = rig.reader.query(s.mac);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->robot_id, 12);
  EXPECT_EQ(r->signal_dbm, -71.0);
  const auto req = rig.transport.last_request();
  ASSERT_EQ(req.size(), 40u);
  EXPECT_EQ(load<std::uint16_t>(req.data() + 6), NLM_F_REQUEST);
  EXPECT_EQ(load<std::uint16_t>(req.data() + 30), NL80211_ATTR_MAC);
  EXPECT_TRUE(std::equal(s.mac.begin(), s.mac.end(), req.begin() + 32));
}

TEST(Nl80211Reader, UnknownStationIsEnoentNotAReading) {
  Rig rig;
  std::array<std::uint8_t, 128> buf{};
  NetlinkWriter w(buf);
  fake::write_error(w, 0, ENOENT);
  rig.transport.queue(w.bytes());
  EXPECT_FALSE(rig.reader.query({0x02, 0, 0, 0, 0, 9}).has_value());
  EXPECT_EQ(rig.reader.last_error(), ReaderError::kKernel);
  EXPECT_EQ(rig.reader.last_errno(), ENOENT);
  EXPECT_EQ(rig.reader.counters().kernel_errors, 1u);
}

TEST(Nl80211Reader, MissingReplyTimesOut) {
  Rig rig;
  const auto chunks = fake::reference_session(kFamily);
  rig.transport.queue(chunks[1]);  // dump without its end
  std::array<RssiReading, 8> out{};
  EXPECT_FALSE(rig.reader.poll(out).has_value());
  EXPECT_EQ(rig.reader.last_error(), ReaderError::kTimeout);
  EXPECT_EQ(rig.reader.counters().timeouts, 1u);
}

TEST(Nl80211Reader, MalformedAndOversizeRepliesFailThePoll) {
  Rig rig;
  auto chunks = fake::reference_session(kFamily);
  auto bad = chunks[1];
  store<std::uint32_t>(bad.data(), static_cast<std::uint32_t>(bad.size() + 100));
  rig.transport.queue(bad);
  std::array<RssiReading, 8> out{};
  EXPECT_FALSE(rig.reader.poll(out).has_value());
  EXPECT_EQ(rig.reader.last_error(), ReaderError::kMalformed);
  EXPECT_EQ(rig.reader.last_problem().problem, Problem::kTruncatedMessage);
  EXPECT_EQ(rig.reader.parse_counters().truncated, 1u);

  std::vector<std::uint8_t> huge(kRecvBufferBytes + 10, 0);
  rig.transport.queue(huge);
  EXPECT_FALSE(rig.reader.poll(out).has_value());
  EXPECT_EQ(rig.reader.last_error(), ReaderError::kTruncated);
  EXPECT_EQ(rig.reader.counters().truncated_datagrams, 1u);
}

TEST(Nl80211Reader, StaleAnswersToAnEarlierPollAreSkipped) {
  Rig rig(/*echo=*/false);
  std::array<RssiReading, 8> out{};
  EXPECT_FALSE(rig.reader.poll(out).has_value());  // seq 1 times out
  std::array<std::uint8_t, 2048> buf{};
  NetlinkWriter w(buf);
  auto st = fake::reference_stations();
  fake::write_station(w, kFamily, 1, st[0]);  // the late answer to seq 1
  fake::write_done(w, 1);
  fake::write_station(w, kFamily, 2, st[1]);
  fake::write_done(w, 2);
  rig.transport.queue(w.bytes());
  const auto n = rig.reader.poll(out);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(out[0].robot_id, 12);
  EXPECT_EQ(rig.reader.parse_counters().foreign, 2u);
}

TEST(Nl80211Reader, SendFailureIsReported) {
  Rig rig;
  rig.transport.fail_sends_with(ENOBUFS);
  std::array<RssiReading, 8> out{};
  EXPECT_FALSE(rig.reader.poll(out).has_value());
  EXPECT_EQ(rig.reader.last_error(), ReaderError::kSend);
  EXPECT_EQ(rig.reader.last_errno(), ENOBUFS);
}

TEST(Nl80211Reader, ResolvesTheFamilyOverATransport) {
  fake::CannedTransport t;
  VirtualClock clock;
  std::array<std::uint8_t, 4096> buf{};
  t.queue(fake::reference_session(kFamily)[0]);
  FamilyReply fr = resolve_nl80211_family(t, clock, kNanosPerSecond, buf);
  EXPECT_EQ(fr.status, FamilyReply::Status::kFound);
  EXPECT_EQ(fr.family_id, kFamily);

  NetlinkWriter w(buf);
  std::array<std::uint8_t, 128> ebuf{};
  NetlinkWriter e(ebuf);
  fake::write_error(e, 1, ENOENT);
  t.queue(e.bytes());
  fr = resolve_nl80211_family(t, clock, kNanosPerSecond, buf);
  EXPECT_EQ(fr.status, FamilyReply::Status::kKernelError);
  EXPECT_EQ(fr.error, ENOENT);

  fr = resolve_nl80211_family(t, clock, kNanosPerSecond, buf);  // nothing queued
  EXPECT_EQ(fr.status, FamilyReply::Status::kMalformed);
  EXPECT_EQ(fr.error, ETIMEDOUT);
}

}  // namespace
}  // namespace commap::hal::nl
