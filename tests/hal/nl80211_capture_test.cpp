// Capture files of commap-rssi: the framing round trip, errors with file offsets, and replays of
// the committed captures in tests/hal/data/ (built from the reference's layouts; regenerate
// them with COMMAP_WRITE_TEST_DATA=1 after changing the canned replies on purpose).
#include <gtest/gtest.h>

#include <linux/netlink.h>
#include <linux/nl80211.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hal/fake/canned_netlink.hpp"
#include "hal/nl80211/capture_file.hpp"
#include "hal/nl80211/netlink_writer.hpp"
#include "hal/nl80211/replay.hpp"
#include "tools/lib/station_json.hpp"

namespace commap::hal::nl {
namespace {

using tools::format_station_json;

constexpr std::uint16_t kFamily = 0x1d;

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::string session_capture() {
  std::string f = capture_header();
  for (const auto& c : fake::reference_session(kFamily)) append_capture_record(f, c);
  return f;
}

std::string one_station_capture() {
  std::string f = capture_header();
  const auto chunks = fake::reference_session(kFamily);
  append_capture_record(f, chunks[0]);
  std::vector<std::uint8_t> buf(1024);
  NetlinkWriter w(buf);
  fake::write_station(w, kFamily, 2, fake::reference_stations()[0], /*multi=*/false);
  append_capture_record(f, w.bytes());
  NetlinkWriter e(buf);
  fake::write_error(e, 3, ENOENT);  // a second query, for a MAC the kernel does not know
  append_capture_record(f, e.bytes());
  return f;
}

// The session with the IFINDEX attribute of the first station claiming 0xfff0 bytes.
std::string garbage_capture(std::size_t& bad_offset) {
  std::string f = capture_header();
  auto chunks = fake::reference_session(kFamily);
  store<std::uint16_t>(chunks[1].data() + 20, 0xfff0);
  append_capture_record(f, chunks[0]);
  bad_offset = f.size() + 4 + 20;
  for (std::size_t i = 1; i < chunks.size(); ++i) append_capture_record(f, chunks[i]);
  return f;
}

std::string data_path(const std::string& name) { return "tests/hal/data/" + name; }

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot read " << path << " (tests run from the repository root)";
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Compares a committed capture with what the canned replies build (or rewrites it on request).
void check_committed(const std::string& name, const std::string& built) {
  if (const char* w = std::getenv("COMMAP_WRITE_TEST_DATA"); w && std::string(w) == "1") {
    std::ofstream(data_path(name), std::ios::binary) << built;
  }
  EXPECT_EQ(read_file(data_path(name)), built) << name << " differs from the canned replies";
}

class LineSink final : public StationSink {
 public:
  void on_station(const StationInfo& s) override {
    char line[256];
    format_station_json(s, nullptr, line);
    text += line;
    text += '\n';
  }
  void on_kernel_error(std::size_t, int err) override { errors.push_back(err); }
  std::string text;
  std::vector<int> errors;
};

TEST(Nl80211Capture, WriterAndReaderRoundTripThroughAFile) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  const auto chunks = fake::reference_session(kFamily);
  {
    CaptureWriter w(f);
    for (const auto& c : chunks) w.on_chunk(c);
    EXPECT_TRUE(w.ok());
    EXPECT_EQ(w.records(), 3u);
  }
  std::rewind(f);
  std::vector<std::uint8_t> bytes;
  for (int ch; (ch = std::fgetc(f)) != EOF;) bytes.push_back(static_cast<std::uint8_t>(ch));
  std::fclose(f);
  CaptureReader r(bytes);
  std::span<const std::uint8_t> chunk;
  std::size_t offset = 0;
  for (const auto& c : chunks) {
    ASSERT_EQ(r.next(chunk, offset), CaptureReader::Status::kRecord);
    EXPECT_TRUE(std::equal(chunk.begin(), chunk.end(), c.begin(), c.end()));
  }
  EXPECT_EQ(r.next(chunk, offset), CaptureReader::Status::kEnd);
  EXPECT_EQ(offset, 8u + 4 + chunks[0].size() + 4 + chunks[1].size() + 4);
}

TEST(Nl80211Capture, FramingErrorsNameTheOffset) {
  const std::string good = session_capture();
  auto first_error = [](const std::string& f) {
    CaptureReader r(as_bytes(f));
    std::span<const std::uint8_t> c;
    std::size_t o = 0;
    while (r.next(c, o) == CaptureReader::Status::kRecord) {
    }
    return r.error();
  };
  EXPECT_EQ(first_error("not a capture"),
            "offset 0: not a commap-rssi capture (the file must start with \"CMNLCAP1\")");
  EXPECT_EQ(first_error(good.substr(0, good.size() - 5)).rfind("offset ", 0), 0u);
  std::string zero = capture_header() + std::string("\0\0\0\0", 4);
  EXPECT_EQ(first_error(zero), "offset 8: record length 0 out of range (1..65536)");
  std::string big = capture_header() + std::string("\xff\xff\xff\x7f", 4);
  EXPECT_EQ(first_error(big), "offset 8: record length 2147483647 out of range (1..65536)");
  std::string cut = capture_header() + std::string("\x10\0\0\0abc", 7);
  EXPECT_EQ(first_error(cut), "offset 8: record of 16 bytes but only 3 remain");
  EXPECT_EQ(first_error(capture_header() + "ab"), "offset 8: record length cut off (2 of 4 bytes)");
  EXPECT_EQ(first_error(good), "");
}

TEST(Nl80211Capture, ReplayParsesTheRecordedSessionWithTheFamilyAsFound) {
  LineSink sink;
  const ReplayResult r = replay_capture(as_bytes(session_capture()), sink);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.family, kFamily);
  EXPECT_EQ(r.chunks, 3u);
  EXPECT_EQ(r.replies, 1u);
  EXPECT_EQ(sink.text, read_file(data_path("nl80211_session.jsonl")));
}

TEST(Nl80211Capture, ReplayWithoutTheFamilyReplyTakesTheIdOfTheFirstMessage) {
  std::string f = capture_header();
  const auto chunks = fake::reference_session(0x2a);
  append_capture_record(f, chunks[1]);
  append_capture_record(f, chunks[2]);
  LineSink sink;
  const ReplayResult r = replay_capture(as_bytes(f), sink);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.family, 0x2a);
  EXPECT_EQ(sink.text, read_file(data_path("nl80211_session.jsonl")));
}

TEST(Nl80211Capture, ReplayReportsRecordedKernelErrorsAndKeepsGoing) {
  LineSink sink;
  const ReplayResult r = replay_capture(as_bytes(one_station_capture()), sink);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.kernel_errors, 1u);
  ASSERT_EQ(sink.errors.size(), 1u);
  EXPECT_EQ(sink.errors[0], ENOENT);
  EXPECT_EQ(sink.text, read_file(data_path("nl80211_one_station.jsonl")));
}

TEST(Nl80211Capture, GarbageInAReplayIsAnErrorAtItsFileOffset) {
  std::size_t bad = 0;
  const std::string f = garbage_capture(bad);
  LineSink sink;
  const ReplayResult r = replay_capture(as_bytes(f), sink);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "offset " + std::to_string(bad) +
                         ": attribute length out of bounds (length 65520, " +
                         std::to_string(load<std::uint32_t>(fake::reference_session(kFamily)[1].data()) - 20) +
                         " bytes remain)")
      << "(the attributes of the first station message start 20 bytes in)";
  EXPECT_TRUE(sink.text.empty());
}

TEST(Nl80211Capture, ReplayKeepsEveryStationOfALargeRecord) {
  // 300 minimal station messages (MAC only: 32 bytes each) in one recv() record.
  std::vector<std::uint8_t> buf(16384);
  NetlinkWriter w(buf);
  for (int i = 0; i < 300; ++i) {
    w.begin_message(kFamily, NLM_F_MULTI, 2);
    w.genl_header(NL80211_CMD_NEW_STATION);
    const MacAddress mac{2, 0, 0, 0, static_cast<std::uint8_t>(i >> 8), static_cast<std::uint8_t>(i)};
    w.put_bytes(NL80211_ATTR_MAC, mac.data(), mac.size());
    w.end_message();
  }
  fake::write_done(w, 2);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w.size(), 300u * 32 + 20);
  std::string f = capture_header();
  append_capture_record(f, w.bytes());
  LineSink sink;
  const ReplayResult r = replay_capture(as_bytes(f), sink);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.counters.stations, 300u);
  EXPECT_EQ(r.counters.overflow, 0u);
  EXPECT_EQ(std::count(sink.text.begin(), sink.text.end(), '\n'), 300);
}

TEST(Nl80211Capture, CommittedCapturesMatchTheCannedReplies) {
  check_committed("nl80211_session.nlcap", session_capture());
  check_committed("nl80211_one_station.nlcap", one_station_capture());
  std::size_t bad = 0;
  check_committed("nl80211_garbage.nlcap", garbage_capture(bad));
}

}  // namespace
}  // namespace commap::hal::nl
