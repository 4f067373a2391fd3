// commap-team: the team's radio datagrams, made by the firmware's own encoder and signed with
// the team key, come out as JSON lines (state: its facts and pose; readings: the held count);
// forged, replayed and malformed datagrams are refused and named.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/node.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/radio_frame.hpp"
#include "tests/tools/run_tool.hpp"

namespace {

namespace wire = commap::firmware::wire;
using commap::test::ScratchDir;
using commap::test::spit;
using commap::test::tool_path;

constexpr const char* kKeyHex = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";

std::vector<std::uint8_t> datagram(const wire::Message& m, const wire::TeamKey& key, int frame_sender) {
  std::array<std::uint8_t, wire::kMaxDatagram> body{};
  const wire::Encoded e = wire::encode(m, key, body);
  EXPECT_TRUE(e.ok());
  const std::size_t n = e.ok() ? e.value() : 0;
  std::vector<std::uint8_t> frame(commap::hal::kMaxRadioFrame);
  frame.resize(commap::hal::encode_radio_frame(frame_sender, {body.data(), n}, frame));
  return frame;
}

TEST(CommapTeam, StateAndReadingsMessagesBecomeJsonLinesAndBadOnesAreRefused) {
  if (access(tool_path("commap-team").c_str(), X_OK) != 0) GTEST_SKIP() << "commap-team not built";
  ScratchDir dir("team");
  spit(dir("team.key"), std::string(kKeyHex) + "\n");
  const std::string cmd = tool_path("commap-team").string() + " --team-key " + dir("team.key") +
                          " --bind 127.0.0.1 --port 0 --seconds 2 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[1024];
  ASSERT_NE(std::fgets(line, sizeof line, p), nullptr);
  int port = 0;
  ASSERT_EQ(std::sscanf(line, "{\"type\": \"listening\", \"port\": %d}", &port), 1) << line;

  const auto key = wire::TeamKey::from_hex(kKeyHex).value();
  const auto other = wire::TeamKey::from_hex(std::string(64, '7')).value();
  wire::Message state;
  state.sender = 2;
  state.seq = 1000;
  wire::StateMsg s;
  s.pose = {12.5, 7.25, 0.5};
  s.facts = wire::StateFacts::kArrived | wire::StateFacts::kWaitsHere;
  state.body = s;
  wire::Message readings;
  readings.sender = 2;
  readings.seq = 1001;
  wire::ReadingsMsg r;
  r.summary_count = 2;
  r.summary[0] = {2, 40};
  r.summary[1] = {3, 17};
  readings.body = r;
  wire::Message forged = state;
  forged.seq = 1002;

  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  auto send = [&](const std::vector<std::uint8_t>& b) {
    ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    ::usleep(20000);
  };
  send(datagram(state, key, 2));
  send(datagram(readings, key, 2));
  send(datagram(state, key, 2));       // the same sequence again: a replay
  send(datagram(forged, other, 2));    // another team's key
  send(datagram(forged, key, 5));      // the radio says robot 5, the message robot 2
  send({'C', 'R', 9});                 // not a radio frame
  ::close(fd);
  std::string out;
  while (std::fgets(line, sizeof line, p) != nullptr) out += line;
  EXPECT_EQ(WEXITSTATUS(::pclose(p)), 0) << out;
  EXPECT_NE(out.find("\"type\": \"state\", \"robot\": 2, \"facts\": [\"arrived\", \"waits here\"], \"x\": 12.5, \"y\": 7.25, \"yaw\": 0.5}"),
            std::string::npos) << out;
  EXPECT_NE(out.find("\"type\": \"readings\", \"robot\": 2, \"summary\": [[2, 40], [3, 17]], \"held\": 57"),
            std::string::npos) << out;
  EXPECT_NE(out.find("\"reason\": \"" + std::string(wire::to_string(wire::DecodeError::kReplayed))), std::string::npos) << out;
  EXPECT_NE(out.find("\"reason\": \"" + std::string(wire::to_string(wire::DecodeError::kForged))), std::string::npos) << out;
  EXPECT_NE(out.find("\"robot\": 5, \"reason\": \"" + std::string(wire::to_string(wire::DecodeError::kBadSender))),
            std::string::npos) << out;
  EXPECT_NE(out.find("radio frame: "), std::string::npos) << out;
}

TEST(CommapTeam, BadKeyAndUsageAreRefused) {
  if (access(tool_path("commap-team").c_str(), X_OK) != 0) GTEST_SKIP() << "commap-team not built";
  ScratchDir dir("team-bad");
  spit(dir("bad.key"), "not a key");
  const auto r = commap::test::run_tool("commap-team", "--team-key " + dir("bad.key") + " --seconds 1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("bad.key"), std::string::npos) << r.out;
  EXPECT_EQ(commap::test::run_tool("commap-team", "--seconds 1").status, 2);
  EXPECT_EQ(commap::test::run_tool("commap-team", "--team-key x --port 70000").status, 2);
  EXPECT_EQ(commap::test::run_tool("commap-team", "--team-key x --seconds nan").status, 2);
}

// Found by the careless-user review (round 5): a key file saved with a byte order mark was
// refused as "67 hexadecimal digits, expected 64" (it has 64, and three bytes that are none);
// and a hex key cut short to 32 bytes (31 digits and a newline) was taken as a raw key: another
// key than the team's, so every teammate's message would have been refused as forged.
TEST(CommapTeam, AKeyFileWithAByteOrderMarkOrCutShortSaysWhatIsWrong) {
  if (access(tool_path("commap-team").c_str(), X_OK) != 0) GTEST_SKIP() << "commap-team not built";
  ScratchDir dir("team-key-text");
  spit(dir("bom.key"), "\xef\xbb\xbf" + std::string(kKeyHex) + "\n");
  auto r = commap::test::run_tool("commap-team", "--team-key " + dir("bom.key") + " --seconds 0.1 --port 0");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(dir("bom.key") + ": team key: character 0 is not a hexadecimal digit (byte 0xef)"), std::string::npos)
      << r.out;
  spit(dir("cut.key"), std::string(kKeyHex).substr(0, 31) + "\n");
  r = commap::test::run_tool("commap-team", "--team-key " + dir("cut.key") + " --seconds 0.1 --port 0");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(dir("cut.key") + ": team key: 31 hexadecimal digits, expected 64"), std::string::npos) << r.out;
  // 32 raw bytes are still a key.
  std::string raw;
  for (int i = 0; i < 32; ++i) raw += static_cast<char>(i * 7 + 1);
  spit(dir("raw.key"), raw);
  r = commap::test::run_tool("commap-team", "--team-key " + dir("raw.key") + " --seconds 0.1 --port 0");
  EXPECT_EQ(r.status, 0) << r.out;
}

}  // namespace
