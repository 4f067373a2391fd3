// robot.toml text for one bench robot (tools/commap-sitl/robot_toml.hpp).
#include "tools/commap-sitl/robot_toml.hpp"

#include <cstdio>

#include "hal/nl80211/peer_table.hpp"
#include "tools/commap-sim/options.hpp"

namespace commap::sitl {

namespace {

// A TOML float (always with a point, so it never reads as an integer).
std::string toml_float(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

std::string robot_toml(const firmware::MissionConfig& m, const BenchLinks& l) {
  char buf[512];
  std::string t =
      "# Written by commap-sitl: robot " + std::to_string(m.self) + " of a bench team. On a robot, robot.serial is\n"
      "# /dev/kobuki, the radio a broadcast or multicast on the ad-hoc WiFi and wifi.rssi nl80211\n"
      "# (firmware/README.md, \"Robot config\").\n\n";
  std::snprintf(buf, sizeof buf,
                "[robot]\nid = %d\nserial = \"kobuki\"        # the bench's pty link to the Kobuki emulator\n"
                "map = \"%s\"\nteam_key = \"../team.key\"\noutput = \".\"\n\n",
                m.self, l.map.c_str());
  t += buf;
  std::snprintf(buf, sizeof buf, "[mission]\nstrategy = \"%s\"\nseed = %llu\nstart = { x = %.3f, y = %.3f, yaw = %.4f }\n\n",
                sim::strategy_name(m.strategy), static_cast<unsigned long long>(m.seed), m.start.x, m.start.y, m.start.yaw);
  t += buf;
  t += "[mission.limits]\nminutes = " + toml_float(m.limits.minutes) + "\nrange_m = " + toml_float(m.limits.range_m) +
       "\nlink_cutoff_dbm = " + toml_float(m.limits.link_cutoff_dbm) + "\n\n";
  for (const firmware::Member& p : m.team.members) {
    char mac[18];
    hal::format_mac(p.mac, mac);
    std::snprintf(buf, sizeof buf, "[[team.members]]\nid = %d\nmac = \"%s\"\nrole = \"%s\"\n", p.id, mac,
                  sim::role_name(p.role));
    t += buf;
    if (p.partner >= 0) t += "partner = " + std::to_string(p.partner) + "\n";
    t += "\n";
  }
  std::snprintf(buf, sizeof buf, "[radio]\nbind = \"%s\"\nport = %u\ndestination = \"%s\"\ndestination_port = %u\n",
                l.radio_bind.c_str(), static_cast<unsigned>(l.radio_port), l.radio_destination.c_str(),
                static_cast<unsigned>(l.radio_destination_port));
  t += buf;
  if (!l.multicast_interface.empty()) t += "multicast_interface = \"" + l.multicast_interface + "\"\n";
  t += "\n[wifi]\nrssi = \"feed:" + std::to_string(l.feed_port) + "\"   # the bench's signal feed; on a robot: nl80211\n";
  if (l.fifo_priority > 0)
    t += "\n[realtime]\nfifo_priority = " + std::to_string(l.fifo_priority) + "   # the loop thread at SCHED_FIFO (--fifo-priority)\n";
  return t;
}

}  // namespace commap::sitl
