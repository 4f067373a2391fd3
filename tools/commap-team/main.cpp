// commap-team: what the team's robots say over the radio, as JSON lines: every state message
// (what it says it does, as the facts its teammates act on, and its pose) and every readings summary (how many readings each robot holds), verified
// with the team key. Read-only: it listens beside the robots (the ROS team status node runs it).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <string>

#include "firmware/node.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/radio_frame.hpp"
#include "tools/lib/cli.hpp"

namespace {

namespace wire = commap::firmware::wire;
using commap::tools::kExitBadInput;
using commap::tools::kExitOk;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

long long monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void print_message(const wire::Message& m, long long t) {
  if (const auto* s = std::get_if<wire::StateMsg>(&m.body)) {
    // The wire carries no mode (telemetry of the robot's own), only the facts it says.
    std::printf("{\"t_ns\": %lld, \"type\": \"state\", \"robot\": %u, \"facts\": [", t, m.sender);
    const char* sep = "";
    for (int bit = 0; bit < 8; ++bit) {
      const auto f = static_cast<std::uint8_t>(1u << bit);
      if ((s->facts & f) == 0) continue;
      std::printf("%s\"%s\"", sep, wire::fact_name(f));
      sep = ", ";
    }
    std::printf("], \"x\": %.17g, \"y\": %.17g, \"yaw\": %.17g}\n", s->pose.x, s->pose.y, s->pose.yaw);
  } else if (const auto* r = std::get_if<wire::ReadingsMsg>(&m.body)) {
    // The summary says, per taker, the sequence below which the sender holds every reading of
    // that taker: their sum is how many readings it holds.
    unsigned long long held = 0;
    std::printf("{\"t_ns\": %lld, \"type\": \"readings\", \"robot\": %u, \"summary\": [", t, m.sender);
    for (int i = 0; i < r->summary_count; ++i) {
      held += r->summary[static_cast<std::size_t>(i)].held_below;
      std::printf("%s[%u, %u]", i ? ", " : "", r->summary[static_cast<std::size_t>(i)].robot,
                  r->summary[static_cast<std::size_t>(i)].held_below);
    }
    std::printf("], \"held\": %llu, \"batch\": %u}\n", held, r->count);
  } else {
    static const char* const kNames[] = {"state", "poll", "reply", "readings", "directive", "ack", "rm_directive"};
    std::printf("{\"t_ns\": %lld, \"type\": \"%s\", \"robot\": %u}\n", t, kNames[m.body.index()], m.sender);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"commap-team: the team's state and readings messages heard on the radio, verified with the team key, "
               "as JSON lines"};
  std::string key_file, bind = "0.0.0.0";
  int port = 47700;
  double seconds = 0.0;
  app.add_option("--team-key", key_file, "the team key file (64 hex digits or 32 bytes)")->required()->check(commap::tools::file_name());
  app.add_option("--port", port, "the radio's UDP port (radio.port; 0: any free port, printed first)")
      ->check(commap::tools::whole_in(0, 65535))
      ->capture_default_str();
  app.add_option("--bind", bind, "local IPv4 address (0.0.0.0 hears broadcasts)")->capture_default_str();
  app.add_option("--seconds", seconds, "stop after this long (0: until SIGINT or SIGTERM)")
      ->check(commap::tools::finite_decimal())
      ->check(commap::tools::decimal_in(0.0, 1e7));
  if (const auto stop = commap::tools::parse_cli(app, argc, argv)) return *stop;

  auto key = wire::TeamKey::from_file(key_file);
  if (!key.ok()) {
    std::fprintf(stderr, "commap-team: %s\n", key.error().message.c_str());
    return kExitBadInput;
  }
  in_addr addr{};
  if (::inet_pton(AF_INET, bind.c_str(), &addr) != 1) {
    std::fprintf(stderr, "commap-team: --bind %s: not a numeric IPv4 address\n", bind.c_str());
    return commap::tools::kExitUsage;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr = addr;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  socklen_t len = sizeof a;
  // SO_REUSEADDR, as the robot's own radio (hal/linux/udp_radio.cpp) sets it: both sockets on
  // the port then hear the team's broadcasts.
  if (fd < 0 || ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
      ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    std::fprintf(stderr, "commap-team: cannot listen on %s:%d: %s\n", bind.c_str(), port, std::strerror(errno));
    return kExitBadInput;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  std::printf("{\"type\": \"listening\", \"port\": %d}\n", ntohs(a.sin_port));
  std::fflush(stdout);

  wire::ReplayWindow window;
  wire::WireCounters counters;
  const long long end = seconds > 0 ? monotonic_ns() + static_cast<long long>(seconds * 1e9) : 0;
  while (!g_stop && (end == 0 || monotonic_ns() < end)) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    std::uint8_t buf[commap::hal::kMaxRadioFrame + 1];
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) continue;
    const long long t = monotonic_ns();
    const auto frame = commap::hal::decode_radio_frame({buf, static_cast<std::size_t>(n)});
    if (frame.error != commap::hal::FrameError::kNone) {
      std::printf("{\"t_ns\": %lld, \"type\": \"refused\", \"reason\": \"radio frame: %s\"}\n", t,
                  commap::hal::describe(frame.error));
    } else {
      const wire::Decoded m = wire::decode(frame.payload, key.value(), window, counters, frame.sender_id);
      if (m.ok()) {
        print_message(m.value(), t);
      } else {
        std::printf("{\"t_ns\": %lld, \"type\": \"refused\", \"robot\": %d, \"reason\": \"%s\"}\n", t, frame.sender_id,
                    wire::to_string(m.error()));
      }
    }
    if (std::fflush(stdout) != 0) break;  // the reader went away
  }
  ::close(fd);
  return commap::tools::finish_stdout("commap-team", kExitOk);
}
