// The robot binary's config file (TOML, /etc/commap/robot.toml): the mission (who this robot is,
// its team, strategy, limits, seed, start pose) and where its hardware and files are (serial
// device, WiFi interface or a stand-in RSSI source, UDP radio, map, team key, output folder,
// optional external pose source). Parsing only: nothing is opened here. Every error names the
// file, the key and what is wrong; unknown keys are errors. Every key is in robot_config_help()
// and firmware/README.md ("Robot config"); firmware/config/example-robot.toml uses them all.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/result.hpp"
#include "firmware/mission/config.hpp"

namespace commap::firmware {

// Where the per-peer signal comes from.
enum class RssiKind : std::uint8_t {
  kNl80211,  // the WiFi card, through nl80211 station dumps on `interface` (the real robot)
  kFeed,     // a simulated world's signal feed on 127.0.0.1:feed_port (hal/fake/signal_feed.hpp):
             // robots run as processes on one machine (the two-process test), no WiFi card
};

struct RssiConfig {
  RssiKind kind = RssiKind::kNl80211;
  std::string interface = "wlan0";  // kNl80211
  std::uint16_t feed_port = 0;      // kFeed: the local UDP port the world sends the feed to
};

struct RadioConfig {
  std::uint16_t port = 47700;                  // local UDP port
  std::string bind_address = "0.0.0.0";        // numeric IPv4
  std::string destination = "255.255.255.255";  // broadcast, multicast group or unicast (IPv4)
  std::uint16_t destination_port = 47700;      // defaults to port
  std::string multicast_interface;             // local IPv4 of the interface (multicast only)
  std::string device;                          // SO_BINDTODEVICE, e.g. wlan0 (optional)
};

struct PoseSourceConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 47710;
  std::int64_t max_age_ms = 500;
  bool stamp_is_our_clock = true;
};

// Real-time settings of the loop thread, all off by default: a laptop's loop keeps its 20 ms
// period without them on an idle machine; under load they keep it (firmware/README.md).
struct RealtimeConfig {
  bool lock_memory = false;   // mlockall(MCL_CURRENT | MCL_FUTURE): no page fault in the loop
  int fifo_priority = 0;      // 1..99: the loop thread runs SCHED_FIFO at this priority; 0: off
  bool required = false;      // true: a setting that fails is an error at start (exit 1)
};

struct RobotConfig {
  std::string path;              // the config file, as given
  MissionConfig mission;
  std::string serial = "/dev/kobuki";  // the Kobuki's device node (resolved)
  // An absent serial device is refused at start unless this is set: then the robot starts
  // without its base (a log line says so) and the driver opens the device once it appears.
  bool wait_for_serial = false;
  RssiConfig rssi;
  RadioConfig radio;
  // A ROS map YAML (resolved) or a shipped name (office, cluttered, willow, grass), for
  // planning::load_environment.
  std::string map;
  std::string team_key;          // TeamKey::from_file (resolved)
  std::string output = "/var/lib/commap";  // the final map and reports go here (resolved)
  std::optional<PoseSourceConfig> pose;    // none: dead reckoning from the base
  RealtimeConfig realtime;
};

// The largest config file read (a real one is a few KiB).
inline constexpr std::size_t kMaxRobotConfigBytes = 256 * 1024;

// Parses config text; `path` names it in errors and relative paths resolve against its folder.
Result<RobotConfig> parse_robot_config(std::string_view text, const std::string& path);
// Reads (bounded) and parses a config file.
Result<RobotConfig> load_robot_config(const std::string& path);

// The --help text: usage and every key with its default.
const char* robot_config_help();

}  // namespace commap::firmware
