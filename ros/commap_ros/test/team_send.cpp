// Test helper for make ros-check: sends what robots broadcast (state and readings messages,
// made by the firmware's own encoder and signed with the team key) to a UDP port, one per line
// of stdin, so the team status node is tested on the real wire format.
//   team_send KEY_HEX PORT    lines: "state ROBOT SEQ FACTS X Y YAW" | "readings ROBOT SEQ TAKER HELD_BELOW"
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "firmware/wire/messages.hpp"
#include "hal/radio_frame.hpp"

namespace wire = commap::firmware::wire;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: team_send KEY_HEX PORT\n");
    return 2;
  }
  auto key = wire::TeamKey::from_hex(argv[1]);
  if (!key.ok()) {
    std::fprintf(stderr, "team_send: %s\n", key.error().message.c_str());
    return 2;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(std::atoi(argv[2])));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  char line[256];
  while (std::fgets(line, sizeof line, stdin) != nullptr) {
    wire::Message m;
    unsigned robot = 0, facts = 0, taker = 0, held = 0;
    unsigned long long seq = 0;
    double x = 0, y = 0, yaw = 0;
    if (std::sscanf(line, "state %u %llu %u %lf %lf %lf", &robot, &seq, &facts, &x, &y, &yaw) == 6) {
      wire::StateMsg s;
      s.pose = {x, y, yaw};
      s.facts = static_cast<std::uint8_t>(facts);  // wire::StateFacts bits
      m.body = s;
    } else if (std::sscanf(line, "readings %u %llu %u %u", &robot, &seq, &taker, &held) == 4) {
      wire::ReadingsMsg r;
      r.summary_count = 1;
      r.summary[0] = {static_cast<std::uint16_t>(taker), held};
      m.body = r;
    } else {
      std::fprintf(stderr, "team_send: cannot read line: %s", line);
      return 2;
    }
    m.sender = static_cast<std::uint16_t>(robot);
    m.seq = seq;
    std::uint8_t body[wire::kMaxDatagram], frame[commap::hal::kMaxRadioFrame];
    const wire::Encoded e = wire::encode(m, key.value(), body);
    const std::size_t n = e.ok() ? e.value() : 0;
    const std::size_t f = commap::hal::encode_radio_frame(static_cast<int>(robot), {body, n}, frame);
    if (n == 0 || f == 0 || ::sendto(fd, frame, f, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) < 0) {
      std::fprintf(stderr, "team_send: could not encode or send: %s", line);
      return 1;
    }
  }
  return 0;
}
