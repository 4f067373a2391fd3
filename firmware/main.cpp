// The robot binary, `commap --config FILE`: loads the config, opens the real HAL (the Kobuki on
// its serial port, the UDP radio, the WiFi card's station table or a simulated world's signal
// feed, the monotonic clock, an optional external pose source), creates the Node and runs its
// 50 Hz loop on the main thread and its planning jobs on a worker thread. SIGUSR1 writes the
// timing report; SIGTERM and SIGINT halt the base and the mission; a mission that reaches its
// end keeps relaying for a grace period (the final merge) and then stops by itself. Either way
// it writes the final report, the readings (every robot) and a leader's map, and exits 0.
// `commap --stop-base` is the stop helper the systemd unit runs after the process ended.
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdarg>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include <unistd.h>

#include "common/file_io.hpp"
#include "estimation/budget.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "firmware/config/robot_config.hpp"
#include "firmware/config/setup_check.hpp"
#include "firmware/readings/readings_csv.hpp"
#include "firmware/node.hpp"
#include "firmware/wire/auth.hpp"
#include "hal/fake/signal_feed.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "hal/kobuki/stop_base.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/nl80211_socket.hpp"
#include "hal/linux/realtime.hpp"
#include "hal/linux/systemd_notify.hpp"
#include "hal/linux/thread_cpu_clock.hpp"
#include "hal/linux/termios_serial.hpp"
#include "hal/linux/udp_radio.hpp"
#include "hal/nl80211/peer_table.hpp"
#include "hal/nl80211/station_cache.hpp"
#include "hal/pose/udp_pose_source.hpp"
#include "planning/distance_field.hpp"
#include "planning/environments.hpp"
#include "planning/free_space.hpp"
#include "planning/travel_table.hpp"

namespace {

using namespace commap;

// The exit codes of every commap program (README.md, "Exit codes"): 1 a bad config, key, map
// or setup, or a hardware failure; 2 bad usage. The unit does not restart on 2.
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// After the mission time the robots keep relaying (the final merge: every reading reaches the
// leader) for this long before they stop by themselves; relays go out once a second.
constexpr hal::Nanos kFinalMergeGrace = 10 * hal::kNanosPerSecond;
// The station table's refresher asks nl80211 this often (each ask may wait up to its 200 ms
// budget, on its own thread): a reply's signal is then at most about this old, well inside the
// second the node accepts (kSignalFresh).
constexpr auto kStationRefresh = std::chrono::milliseconds(100);
// The final map's fit runs after the loop, off any budget of the mission: a generous bound.
constexpr std::uint32_t kFinalFitEvaluations = 60;
// A Kobuki streams feedback within a frame or two of its port opening; one that has not after
// this long is down (switched off), and the log says so once.
constexpr hal::Nanos kBaseAnswers = 2 * hal::kNanosPerSecond;
// The nice value of the threads beside the loop (SCHED_BATCH): on a busy core CFS gives a
// nice-10 thread a tenth of a nice-0 one's share, and the loop wins its wake-ups.
constexpr int kBesideTheLoopNice = 10;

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
void write_report_text(std::string_view text, const std::string& path) {
  std::fwrite(text.data(), 1, text.size(), stderr);
  const Status s = write_file_atomic(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  if (!s.ok()) std::fprintf(stderr, "commap: report not written: %s\n", s.error().message.c_str());
}

void write_report(const firmware::Node& node, const std::string& path) {
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* mem = ::open_memstream(&text, &size);
  if (mem == nullptr) {
    std::fprintf(stderr, "commap: report not written: out of memory\n");
    return;
  }
  node.write_report(mem);
  std::fclose(mem);
  write_report_text(std::string_view(text, size), path);
  std::free(text);
}

// The SIGUSR1 report without allocating on the loop: the loop formats it into a fixed buffer
// (fmemopen over it, unbuffered, so stdio keeps no buffer of its own to allocate) and the worker
// thread, off the loop, writes the bytes to the journal and the file. A request that comes while
// the previous report is still being written is folded into it.
class ReportSnapshot {
 public:
  ReportSnapshot() {
    mem_ = ::fmemopen(buf_.data(), buf_.size(), "w");
    if (mem_ != nullptr) std::setvbuf(mem_, nullptr, _IONBF, 0);
  }
  ~ReportSnapshot() {
    if (mem_ != nullptr) std::fclose(mem_);
  }
  ReportSnapshot(const ReportSnapshot&) = delete;
  ReportSnapshot& operator=(const ReportSnapshot&) = delete;
  bool ok() const { return mem_ != nullptr; }

  // The loop thread.
  void take(const firmware::Node& node) {
    if (ready_.load(std::memory_order_acquire)) return;
    std::rewind(mem_);
    node.write_report(mem_);
    const long n = std::ftell(mem_);
    size_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), buf_.size() - 1);
    ready_.store(true, std::memory_order_release);
  }
  // The worker thread.
  void flush(const std::string& path) {
    if (!ready_.load(std::memory_order_acquire)) return;
    write_report_text(std::string_view(buf_.data(), size_), path);
    ready_.store(false, std::memory_order_release);
  }

 private:
  std::array<char, 32 * 1024> buf_{};  // a report is 2-3 KiB
  std::FILE* mem_ = nullptr;
  std::size_t size_ = 0;
  std::atomic<bool> ready_{false};
};

// A leader's final map: its own GP (the map it planned with, wall pieces and all), refitted in
// place on every reading the robot holds at the end (its own and its teammates', after the
// final merge), not only the readings of its last plan.
Status write_final_map(const firmware::RobotConfig& config, firmware::Node& node, const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  const estimation::CommMap* map = node.refit_final_map(kFinalFitEvaluations);
  const double fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // save_map_file needs a fitted map (it must not be handed an unfitted one).
  if (map == nullptr) return Error{"the fit on " + std::to_string(node.readings().size()) + " readings failed"};
  estimation::MapMeta meta;
  meta.env = config.map;
  meta.fit_time_ms = fit_ms;
  return estimation::save_map_file(path, *map, meta, true);
}

struct Args {
  std::string config;
  std::string team_key;  // overrides robot.team_key (the unit passes the systemd credential)
  std::string serial;    // --stop-base only: the device, instead of the config's robot.serial
  bool stop_base = false;
};

// One line on stderr from the loop: formatted on the stack and written with one write(2), so
// the loop neither allocates nor takes stdio's lock for it.
__attribute__((format(printf, 1, 2))) void loop_log(const char* fmt, ...) {
  char line[400];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(line, sizeof line - 1, fmt, ap);
  va_end(ap);
  if (n <= 0) return;
  std::size_t len = std::min(static_cast<std::size_t>(n), sizeof line - 2);
  line[len++] = '\n';
  (void)!::write(STDERR_FILENO, line, len);
}

// `commap --stop-base`: zero velocity to the base, from a process of its own. The systemd unit
// runs it as ExecStopPost, so the base stops however the firmware ended (a crash, kill -9, the
// watchdog): the Kobuki keeps its last setpoint forever otherwise.
int stop_base(const Args& args) {
  std::string device = args.serial;
  // Both: the config's robot.serial was ignored without a word (and the config never read).
  if (!device.empty() && !args.config.empty())
    return fail(kExitUsage, "--stop-base takes --config FILE or --serial DEVICE, not both (commap --help)");
  if (device.empty()) {
    if (args.config.empty()) return fail(kExitUsage, "--stop-base needs --config FILE or --serial DEVICE (commap --help)");
    auto loaded = firmware::load_robot_config(args.config);
    if (!loaded) return fail(kExitFailure, loaded.error().message);
    device = loaded.value().serial;
  }
  hal::MonotonicClock clock;
  hal::TermiosSerial port(device.c_str());
  const Status s = hal::kobuki::send_stop(port, clock, device.c_str());
  if (!s) return fail(kExitFailure, "--stop-base: " + s.error().message);
  std::fprintf(stderr, "commap: base on %s stopped (zero velocity sent)\n", device.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(firmware::robot_config_help(), stdout);
      return 0;
    }
    // --opt=VALUE as every other program takes it (CLI11), and each option once: a second
    // --config silently replaced the first, so the robot ran another config than the one read.
    const std::size_t eq = a.rfind("--", 0) == 0 ? a.find('=') : std::string::npos;
    const std::string name = eq == std::string::npos ? a : a.substr(0, eq);
    if ((name == "--config" || name == "--team-key" || name == "--serial") && (eq != std::string::npos || i + 1 < argc)) {
      std::string& value = name == "--config" ? args.config : name == "--team-key" ? args.team_key : args.serial;
      const std::string given = eq != std::string::npos ? a.substr(eq + 1) : argv[++i];
      if (given.empty()) return fail(kExitUsage, name + ": an empty file name (commap --help)");
      if (!value.empty()) return fail(kExitUsage, name + " given twice ('" + value + "', '" + given + "'): give it once");
      value = given;
    } else if (a == "--stop-base") {
      args.stop_base = true;
    } else {
      return fail(kExitUsage, "unknown or incomplete argument \"" + a + "\" (commap --help)");
    }
  }
  if (args.stop_base) return stop_base(args);
  if (!args.serial.empty()) return fail(kExitUsage, "--serial is for --stop-base only (the config names the device)");
  if (args.config.empty()) return fail(kExitUsage, "no --config FILE (commap --help)");

  // ---- everything that allocates happens here, before the loop ----
  auto loaded = firmware::load_robot_config(args.config);
  if (!loaded) return fail(kExitFailure, loaded.error().message);
  const firmware::RobotConfig& config = loaded.value();
  const int self = config.mission.self;
  // What the config names outside itself, before anything else is loaded or opened.
  bool serial_absent = false;
  if (Status s = firmware::check_serial(config.serial, config.wait_for_serial, &serial_absent); !s) {
    return fail(kExitFailure, s.error().message);
  }
  if (Status s = firmware::check_output_folder(config.output); !s) return fail(kExitFailure, s.error().message);
  if (Status s = firmware::check_outputs_are_not_inputs(
          config.output, self,
          {{"the config", args.config},
           {args.team_key.empty() ? "robot.team_key" : "--team-key", args.team_key.empty() ? config.team_key : args.team_key},
           {"robot.map", config.map}});
      !s) {
    return fail(kExitFailure, s.error().message);
  }

  auto key = firmware::wire::TeamKey::from_file(args.team_key.empty() ? config.team_key : args.team_key);
  if (!key) return fail(kExitFailure, key.error().message);

  auto env = planning::load_environment(config.map);
  if (!env) return fail(kExitFailure, "robot.map: " + env.error().message);
  const planning::FreeSpace free_space(env.value().grid);
  if (Status s = firmware::check_start(config.mission.start, env.value().grid, free_space); !s) {
    return fail(kExitFailure, s.error().message);
  }
  // Node::create builds a distance field over it: a map too big for one is named here.
  if (Status s = planning::DistanceField::check(free_space); !s) return fail(kExitFailure, "robot.map: " + s.error().message);
  auto travel = planning::TravelTable::build(free_space);
  if (!travel) return fail(kExitFailure, "robot.map: " + travel.error().message);
  const firmware::World world{&env.value().grid, &free_space, travel.value().get()};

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
    if (!peers.add(m.mac, m.id)) return fail(kExitFailure, "team.members: the peer table is full");
  }
  std::unique_ptr<hal::Nl80211Reader> nl80211;
  std::unique_ptr<hal::nl::StationCache> stations;  // the loop's view of nl80211, refreshed off it
  std::unique_ptr<hal::fake::SignalFeedSource> feed;
  hal::RssiSource* rssi = nullptr;
  switch (config.rssi.kind) {
    case firmware::RssiKind::kNl80211: {
      auto r = hal::open_nl80211_reader(config.rssi.interface, clock, peers);
      if (!r) return fail(1, "wifi: " + r.error().message);
      nl80211 = std::move(r.value());
      std::vector<hal::MacAddress> macs;
      for (const firmware::Member& m : config.mission.team.members)
        if (m.id != self) macs.push_back(m.mac);
      stations = std::make_unique<hal::nl::StationCache>(*nl80211->reader, clock, macs);
      stations->refresh();  // a first table before the loop asks
      rssi = stations.get();
      break;
    }
    case firmware::RssiKind::kFeed: {
      auto f = hal::fake::SignalFeedSource::open(config.rssi.feed_port, clock);
      if (!f) return fail(1, "wifi.rssi: feed:" + std::to_string(config.rssi.feed_port) + ": " + f.error().message);
      feed = std::move(f.value());
      rssi = feed.get();
      break;
    }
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

  // The tasks are timed in the loop thread's CPU time: a task's row says what it costs, and the
  // report's period row (the clock, start to start) says when the machine made the loop wait.
  hal::ThreadCpuClock cpu_clock;
  const firmware::Board board{&clock, &base, rssi, radio.value().get(), pose.get(), &cpu_clock};
  auto created = firmware::Node::create(config.mission, board, world, key.value());
  if (!created) return fail(kExitFailure, created.error().message);
  firmware::Node& node = *created.value();
  if (!install_handlers()) return fail(1, std::string("cannot install signal handlers: ") + std::strerror(errno));
  std::fprintf(stderr, "commap: robot %d running (%s)\n", self, config.path.c_str());
  if (serial_absent) {
    std::fprintf(stderr, "commap: robot.serial: %s does not exist yet; waiting for it (robot.wait_for_serial)\n",
                 config.serial.c_str());
  }
  // Under systemd (Type=notify, WatchdogSec=): ready now, then a watchdog ping from the loop.
  hal::SystemdNotifier notifier;

  // Memory locked before the threads start (their stacks are locked with it).
  if (config.realtime.lock_memory) {
    if (Status s = hal::lock_memory(); s) {
      std::fprintf(stderr, "commap: realtime.lock_memory: memory locked (mlockall)\n");
    } else if (config.realtime.required) {
      return fail(kExitFailure, "realtime.lock_memory: " + s.error().message + " (realtime.required = true)");
    } else {
      std::fprintf(stderr, "commap: realtime.lock_memory: %s; running without it (realtime.required = false)\n",
                   s.error().message.c_str());
    }
  }

  // ---- the worker: planning jobs off the loop, and the SIGUSR1 report's file ----
  const std::string report_path = config.output + "/report-" + std::to_string(self) + ".txt";
  ReportSnapshot snapshot;
  if (!snapshot.ok()) return fail(1, "cannot set up the report buffer");
  std::atomic<bool> worker_stop{false};
  // The threads beside the loop run at a lower priority than it: a leader's fit and plan take
  // hundreds of milliseconds of CPU, and on a loaded core they must not delay the loop's period.
  const auto lower_or_log = [](const char* who) {
    if (Status s = hal::lower_this_thread(kBesideTheLoopNice); !s)
      std::fprintf(stderr, "commap: %s keeps the loop's priority: %s\n", who, s.error().message.c_str());
  };
  // nl80211 off the loop: the station table refreshed on a thread of its own (a planning job on
  // the worker may take hundreds of milliseconds; the signal must not wait for it).
  std::thread station_refresher;
  if (stations) {
    station_refresher = std::thread([&] {
      lower_or_log("the station refresher");
      while (!worker_stop.load()) {
        stations->refresh();
        std::this_thread::sleep_for(kStationRefresh);
      }
    });
  }
  std::thread worker([&] {
    lower_or_log("the worker");
    while (!worker_stop.load()) {
      snapshot.flush(report_path);
      if (node.job_waiting()) {
        (void)node.run_job();
        node.job_done(clock.now());
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    snapshot.flush(report_path);
  });

  // SCHED_FIFO for this thread only, now that the workers run: they keep the normal scheduler,
  // so a long planning job can never hold the loop off its core.
  if (config.realtime.fifo_priority > 0) {
    if (Status s = hal::set_fifo_priority(config.realtime.fifo_priority); s) {
      std::fprintf(stderr, "commap: realtime.fifo_priority: the loop runs SCHED_FIFO at priority %d\n",
                   config.realtime.fifo_priority);
    } else if (config.realtime.required) {
      worker_stop.store(true);
      worker.join();
      if (station_refresher.joinable()) station_refresher.join();
      return fail(kExitFailure, "realtime.fifo_priority: " + s.error().message + " (realtime.required = true)");
    } else {
      std::fprintf(stderr, "commap: realtime.fifo_priority: %s; running without it (realtime.required = false)\n",
                   s.error().message.c_str());
    }
  }

  // ---- the loop: nothing here allocates ----
  hal::Nanos finished_at = -1;
  bool serial_up = serial.status().connected;
  bool pose_lost = false;
  bool base_up = false, base_seen = false;
  const hal::Nanos started = clock.now();
  notifier.ready();
  while (!g_stop.load()) {
    node.tick();
    notifier.keepalive(clock.now());
    // The pose's losses (with the cause) and returns, once each: no reading is taken meanwhile.
    if (node.pose_lost() != pose_lost) {
      pose_lost = !pose_lost;
      if (pose_lost) {
        loop_log("commap: pose lost (mission step %s): %s; the base stands and no reading is taken until it is back",
                 firmware::to_string(node.mode()), node.pose_lost_cause());
      } else {
        loop_log("commap: pose back (mission step %s)", firmware::to_string(node.mode()));
      }
    }
    // The base's feedback (the link may be up with the base switched off), once each way; a base
    // that never streamed is named once, after the time it takes to answer.
    const hal::BaseState& bs = base.state();
    if (bs.streaming != base_up && (base_up || base_seen || clock.now() - started >= kBaseAnswers)) {
      base_up = bs.streaming;
      if (base_up) {
        loop_log("commap: base up: %s", config.serial.c_str());
      } else {
        loop_log("commap: base down (mission step %s): %s; the robot stands", firmware::to_string(node.mode()),
                 bs.status);
      }
      base_seen = true;
    }
    // The serial link's losses and returns, once each, in the log (the report has the counts).
    if (serial.status().connected != serial_up) {
      serial_up = !serial_up;
      if (serial_up) {
        loop_log("commap: serial port up: %s", config.serial.c_str());
      } else {
        loop_log("commap: serial port lost: %s", serial.status().last_error);
      }
    }
    if (g_report.exchange(false)) snapshot.take(node);
    if (node.mode() == firmware::Mode::kFinished) {
      const hal::Nanos t = clock.now();
      if (finished_at < 0) {
        finished_at = t;
        std::fprintf(stderr, "commap: mission over; final merge for %.0f s\n",
                     static_cast<double>(kFinalMergeGrace) / static_cast<double>(hal::kNanosPerSecond));
      } else if (t - finished_at >= kFinalMergeGrace) {
        break;
      }
    }
  }
  // Halted for good: a few more periods so that the zero setpoint and the last messages go out.
  notifier.stopping();
  node.halt();
  for (int i = 0; i < 25; ++i) node.tick();
  worker_stop.store(true);
  worker.join();
  if (station_refresher.joinable()) station_refresher.join();

  write_report(node, report_path);
  // Every robot's readings, whatever its role: a follower's and a RAND robot's too.
  const std::string id = std::to_string(self);
  for (const auto& [file, rows] : {std::pair{"/readings-", node.readings()}, std::pair{"/censored-", node.censored()}}) {
    const std::string path = config.output + file + id + ".csv";
    if (Status s = firmware::write_readings_csv(path, rows); !s) return fail(kExitFailure, "readings not written: " + s.error().message);
  }
  std::fprintf(stderr, "commap: readings in %s/readings-%s.csv (%zu) and censored-%s.csv (%zu)\n", config.output.c_str(),
               id.c_str(), node.readings().size(), id.c_str(), node.censored().size());
  if (node.map() != nullptr && node.readings().empty()) {
    std::fprintf(stderr, "commap: no readings, so no final map\n");
  } else if (node.map() != nullptr) {
    const std::string path = config.output + "/map-" + std::to_string(self) + ".cmap";
    if (Status s = write_final_map(config, node, path); !s) {
      return fail(1, "final map not written: " + s.error().message);
    }
    std::fprintf(stderr, "commap: final map in %s (%zu readings, %zu censored held)\n", path.c_str(),
                 node.readings().size(), node.censored().size());
  }
  std::fprintf(stderr, "commap: robot %d stopped (%s)\n", self,
               g_stop.load() ? "signal" : "mission over");
  return 0;
}
