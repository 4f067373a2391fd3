// The robot config (robot.toml) commap-sitl writes for each robot: the mission commap-sim would
// give that robot, with the bench's ports. Relative paths only (the pty link, the team key, the
// output folder), so the file reads as an example of a real robot's config.
#pragma once

#include <cstdint>
#include <string>

#include "firmware/mission/config.hpp"

namespace commap::sitl {

struct BenchLinks {
  std::string map;                  // robot.map: an environment name or a map YAML
  std::string radio_bind;           // radio.bind
  std::uint16_t radio_port = 0;
  std::string radio_destination;    // a teammate (two robots) or the multicast group
  std::uint16_t radio_destination_port = 0;
  std::string multicast_interface;  // with a multicast group: the loopback address
  std::uint16_t feed_port = 0;      // wifi.rssi = "feed:PORT"
  int fifo_priority = 0;            // > 0: a [realtime] table with fifo_priority
};

// The TOML text; robot.serial = "kobuki", robot.team_key = "../team.key", robot.output = ".".
std::string robot_toml(const firmware::MissionConfig& mission, const BenchLinks& links);

}  // namespace commap::sitl
