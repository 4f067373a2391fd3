// The --help text of the robot binary: every key of the config file with its default. Kept in
// step with parse_robot_config (tests/firmware/robot_config_test.cpp checks that every key the
// example file uses is named here) and with firmware/README.md, "Robot config".
#include "firmware/config/robot_config.hpp"

namespace commap::firmware {

const char* robot_config_help() {
  return R"(usage: commap --config FILE [--team-key FILE]
                                run this robot's mission (--team-key overrides robot.team_key;
                                the systemd unit passes the key as a credential)
       commap --stop-base (--config FILE | --serial DEVICE)
                                send the base zero velocity and exit (the systemd unit's
                                ExecStopPost: the base stops however the firmware ended)
       commap --help            this text

Exit status: 0 ok; 1 a bad config, key, map or setup (a serial device that does not exist, an
output that is not a writable folder, a start outside the free space) or a hardware failure;
2 bad usage.

The config file is TOML. Unknown keys are errors. Relative paths are relative to the config
file's folder. Signals: SIGUSR1 writes the timing report; SIGTERM or SIGINT stops the base and
the mission and writes the final report.

[robot]
  id = 1                      required; this robot's id (0..63), one of team.members
  serial = "/dev/kobuki"      the Kobuki's serial device
  wait_for_serial = false     false: an absent serial device is refused at start (exit 1);
                              true: start without it (logged); the base joins once it appears
  map = "office"              required; a ROS map YAML file (*.yaml) or a shipped map:
                              office, cluttered, willow, grass
  team_key = "team.key"       required; 64 hex digits or 32 raw bytes, the same on every robot
  output = "/var/lib/commap"  folder for the final map and the reports

[mission]
  strategy = "pm"             "pm" (leader/follower pairs), "rm" (Region Mapping: up to 2 leaders,
                              1 to 5 followers each naming its leader) or "rand" (solo robots)
  seed = 1                    integer >= 0: RAND's destinations, PM's candidates
  start = { x = 0.0, y = 0.0, yaw = 0.0 }
                              required (x and y); the start pose in the map frame (m, rad)

[mission.limits]              all optional; the seed paper's values are the defaults
  minutes = 30.0              mission length, then the final merge (0.001 <= m <= 1440)
  cruise_m_s = 0.45           driving speed (0 < v <= 0.7, the base's limit)
  max_turn_rad_s = 1.2        turn rate (0 < w <= pi)
  poll_period_s = 0.0         0: the seed's table for the team size and strategy (0..600)
  range_m = 50.0              R_c, the indicative communication range (0 < r <= 1000)
  d_min_m = 0.0               0: the seed's table (25, 20, 15 m for 2, 4, 6 robots)
  candidates = 10000          PM candidate pairs scored per plan (1..10000)
  deadline_tolerance = 0.04   share over the longer estimated arrival (0..1)
  fit_budget_s = 0.25         a leader's GP refit (0 < s <= 60)
  plan_budget_s = 0.25        the PM planner after the fit (0 < s <= 60)
  leader_silence_s = 15.0     a follower that hears nothing from its leader this long goes
                              to its backup (0 < s <= 3600)
  arrive_radius_m = 0.4       a target is reached within this distance (0 < r <= 10)
  link_cutoff_dbm = -93.0     the weakest signal the radio reports: an unanswered poll is a
                              censored reading below it (-120..0)

[[team.members]]              one table per robot of the team, this one included (1..8)
  id = 1                      required; 0..63, unique
  mac = "aa:bb:cc:dd:ee:01"   required; its WiFi MAC (unique, not a group address): the RSSI
                              source names peers by MAC
  role = "leader"             required; "leader" or "follower" (pm), "solo" (rand)
  partner = 2                 pm: required; the follower of a leader, the leader of a
                              follower (each must name the other); rand: not allowed

[radio]                       the UDP radio between robots
  port = 47700                local port (1..65535)
  bind = "0.0.0.0"            local IPv4 address to bind (0.0.0.0 for broadcast)
  destination = "255.255.255.255"
                              where datagrams go: broadcast (e.g. 10.42.0.255), a multicast
                              group (224.0.0.0/4) or one robot's address
  destination_port = 47700    defaults to port
  multicast_interface = ""    multicast only, and then required: local IPv4 to join on
  device = ""                 optional SO_BINDTODEVICE interface (needs CAP_NET_RAW)

[wifi]                        where each peer's signal comes from
  rssi = "nl80211"            "nl80211": the WiFi card's station table (the real robot);
                              "feed:PORT": a simulated world sends each peer's signal to
                              127.0.0.1:PORT (hal/fake/signal_feed.hpp; robots run as
                              processes on one machine, no WiFi card)
  interface = "wlan0"         nl80211 only: the ad-hoc WiFi interface

[pose]                        optional; present: poses from an external localiser over UDP
                              (hal/pose/pose_datagram.hpp), absent: dead reckoning
  bind = "127.0.0.1"          local IPv4 address the localiser sends to
  port = 47710                (1..65535)
  max_age_ms = 500            older poses are not used (1..10000)
  stamp_is_our_clock = true   the localiser stamps with this machine's CLOCK_MONOTONIC

[realtime]                    optional; the loop thread's real-time settings, all off by default
  lock_memory = false         true: mlockall (no page faults in the loop; needs CAP_IPC_LOCK or
                              a memlock limit above the process's size, LimitMEMLOCK=infinity)
  fifo_priority = 0           1..99: the loop thread runs SCHED_FIFO at this priority (the
                              worker threads stay normal; needs CAP_SYS_NICE or LimitRTPRIO=);
                              0: the normal scheduler
  required = false            false: a setting the system refuses is logged and the mission
                              runs without it; true: it is an error at start (exit 1)
)";
}

}  // namespace commap::firmware
