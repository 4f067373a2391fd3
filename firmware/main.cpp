// The robot binary, `commap --config FILE`: loads the config, opens the real HAL (the Kobuki on
// its serial port, the UDP radio, the WiFi card's station table, the monotonic clock, an
// optional external pose source), creates the Node and runs its 50 Hz loop on the main thread
// and its planning jobs on a worker thread. SIGUSR1 writes the timing report; SIGTERM and SIGINT
// halt the base and the mission and write the final report (and a leader's map).
// A first version, written against firmware/node.hpp before Node is implemented; the Makefile
// builds it only once firmware/node.cpp exists.
#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "common/file_io.hpp"
#include "estimation/map_file.hpp"
#include "firmware/config/robot_config.hpp"
#include "firmware/node.hpp"
#include "firmware/wire/auth.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/nl80211_socket.hpp"
#include "hal/linux/termios_serial.hpp"
#include "hal/linux/udp_radio.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/pose/udp_pose_source.hpp"
#include "planning/environments.hpp"
#include "planning/free_space.hpp"
#include "planning/travel_table.hpp"

namespace {

using namespace commap;

// sysexits.h's EX_USAGE and EX_CONFIG: the unit does not restart on a config error.
constexpr int kExitUsage = 64;
constexpr int kExitConfig = 78;

// Set by the signal handlers, read by the loop: lock-free atomics are async-signal-safe.
std::atomic<bool> g_stop{false};
std::atomic<bool> g_report{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int) { g_stop.store(true); }
extern "C" void on_report_signal(int) { g_report.store(true); }

bool install_handlers() {
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = on_stop_signal;
  if (sigaction(SIGTERM, &sa, nullptr) != 0 || sigaction(SIGINT, &sa, nullptr) != 0) return false;
  sa.sa_handler = on_report_signal;
  return sigaction(SIGUSR1, &sa, nullptr) == 0;
}

int fail(int code, const std::string& what) {
  std::fprintf(stderr, "commap: %s\n", what.c_str());
  return code;
}

// The report into the output folder (replaced whole) and onto stderr (the journal).
void write_report(const firmware::Node& node, const std::string& path) {
  node.write_report(stderr);
  AtomicFile f;
  if (const Status s = f.open(path); !s.ok()) {
    std::fprintf(stderr, "commap: report not written: %s\n", s.error().message.c_str());
    return;
  }
  node.write_report(f.stream());
  if (const Status s = f.commit(); !s.ok()) {
    std::fprintf(stderr, "commap: report not written: %s\n", s.error().message.c_str());
  }
}

struct Args {
  std::string config;
  std::string team_key;  // overrides robot.team_key (the unit passes the systemd credential)
};

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(firmware::robot_config_help(), stdout);
      return 0;
    }
    if ((a == "--config" || a == "--team-key") && i + 1 < argc) {
      (a == "--config" ? args.config : args.team_key) = argv[++i];
    } else {
      return fail(kExitUsage, "unknown or incomplete argument \"" + a + "\" (commap --help)");
    }
  }
  if (args.config.empty()) return fail(kExitUsage, "no --config FILE (commap --help)");

  // ---- everything that allocates happens here, before the loop ----
  auto loaded = firmware::load_robot_config(args.config);
  if (!loaded) return fail(kExitConfig, loaded.error().message);
  const firmware::RobotConfig& config = loaded.value();
  const int self = config.mission.self;

  auto key = firmware::wire::TeamKey::from_file(args.team_key.empty() ? config.team_key : args.team_key);
  if (!key) return fail(kExitConfig, key.error().message);

  auto env = planning::load_environment(config.map);
  if (!env) return fail(kExitConfig, "robot.map: " + env.error().message);
  const planning::FreeSpace free_space(env.value().grid);
  auto travel = planning::TravelTable::build(free_space);
  if (!travel) return fail(kExitConfig, "robot.map: " + travel.error().message);
  const firmware::World world{&env.value().grid, &free_space, travel.value().get()};

  if (::mkdir(config.output.c_str(), 0750) != 0 && errno != EEXIST) {
    return fail(kExitConfig, "robot.output: " + config.output + ": cannot create: " + std::strerror(errno));
  }

  hal::MonotonicClock clock;
  hal::TermiosSerial serial(config.serial.c_str());
  hal::kobuki::KobukiBase base(serial);

  hal::UdpRadioConfig rc;
  rc.self_id = self;
  rc.bind_address = config.radio.bind_address;
  rc.port = config.radio.port;
  rc.destination = config.radio.destination;
  rc.destination_port = config.radio.destination_port;
  rc.multicast_interface = config.radio.multicast_interface;
  rc.device = config.radio.device;
  auto radio = hal::UdpRadio::open(rc, clock);
  if (!radio) return fail(1, "radio: " + radio.error().message);

  hal::PeerTable peers;
  for (const firmware::Member& m : config.mission.team.members) {
    if (!peers.add(m.mac, m.id)) return fail(kExitConfig, "team.members: the peer table is full");
  }
  std::unique_ptr<hal::Nl80211Reader> nl80211;
  hal::RssiSource* rssi = nullptr;
  switch (config.rssi.kind) {
    case firmware::RssiKind::kNl80211: {
      auto r = hal::open_nl80211_reader(config.rssi.interface, clock, peers);
      if (!r) return fail(1, "wifi: " + r.error().message);
      nl80211 = std::move(r.value());
      rssi = nl80211->reader.get();
      break;
    }
    case firmware::RssiKind::kReplay:
    case firmware::RssiKind::kModel:
      // The config accepts them; their RssiSource implementations are not in hal/ yet.
      return fail(kExitConfig, std::string("wifi.rssi: \"") +
                                   (config.rssi.kind == firmware::RssiKind::kReplay ? "replay" : "model") +
                                   "\" is not available in this build of the robot binary yet");
  }

  std::unique_ptr<hal::UdpPoseSource> pose;
  if (config.pose) {
    hal::UdpPoseConfig pc;
    pc.pose.robot_id = self;
    pc.pose.max_age = config.pose->max_age_ms * hal::kNanosPerMilli;
    pc.pose.stamp_is_our_clock = config.pose->stamp_is_our_clock;
    pc.bind_address = config.pose->bind_address;
    pc.port = config.pose->port;
    auto p = hal::UdpPoseSource::open(pc, clock);
    if (!p) return fail(1, "pose: " + p.error().message);
    pose = std::move(p.value());
  }

  const firmware::Board board{&clock, &base, rssi, radio.value().get(), pose.get()};
  auto created = firmware::Node::create(config.mission, board, world, key.value());
  if (!created) return fail(kExitConfig, created.error().message);
  firmware::Node& node = *created.value();
  if (!install_handlers()) return fail(1, std::string("cannot install signal handlers: ") + std::strerror(errno));
  std::fprintf(stderr, "commap: robot %d running (%s)\n", self, config.path.c_str());

  // ---- the worker: planning jobs off the loop ----
  std::atomic<bool> worker_stop{false};
  std::thread worker([&] {
    while (!worker_stop.load()) {
      if (node.job_waiting()) {
        (void)node.run_job();
        node.job_done(clock.now());
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
  });

  // ---- the loop ----
  const std::string report_path = config.output + "/report-" + std::to_string(self) + ".txt";
  while (!g_stop.load() && node.mode() != firmware::Mode::kFinished) {
    node.tick();
    if (g_report.exchange(false)) write_report(node, report_path);
  }
  // Halted for good: a few more periods so that the zero setpoint and the last messages go out.
  node.halt();
  for (int i = 0; i < 25; ++i) node.tick();
  worker_stop.store(true);
  worker.join();

  write_report(node, report_path);
  if (const estimation::CommMap* map = node.map()) {
    estimation::MapMeta meta;
    meta.env = config.map;
    const std::string path = config.output + "/map-" + std::to_string(self) + ".cmap";
    if (const std::string err = estimation::save_map_file(path, *map, meta, true); !err.empty()) {
      return fail(1, "final map not written: " + err);
    }
    std::fprintf(stderr, "commap: final map in %s\n", path.c_str());
  }
  return 0;
}
