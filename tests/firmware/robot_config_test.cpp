// The robot binary's config file (firmware/config/robot_config.hpp): the example parses and every
// key it uses is documented; defaults; relative paths; and each class of bad input gives an
// error naming the file, the key and what is wrong, never a crash.
#include <gtest/gtest.h>

#include <cstring>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/rng.hpp"
#include "firmware/config/robot_config.hpp"

namespace commap::firmware {
namespace {

// A file of the source tree, from the working folder or from $(BUILD)/tests/test_firmware.
std::string tree_path(const std::string& rel) {
  std::vector<std::string> candidates = {rel};
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string p(exe, static_cast<std::size_t>(n));
    for (int i = 0; i < 3; ++i) p = p.substr(0, p.rfind('/'));
    candidates.push_back(p + "/" + rel);
  }
  for (const std::string& c : candidates) {
    if (std::ifstream(c)) return c;
  }
  return rel;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const char* const kMinimal = R"([robot]
id = 1
map = "office"
team_key = "team.key"

[mission]
start = { x = 1.0, y = 2.0 }

[[team.members]]
id = 1
mac = "aa:bb:cc:dd:ee:01"
role = "leader"
partner = 2

[[team.members]]
id = 2
mac = "aa:bb:cc:dd:ee:02"
role = "follower"
partner = 1
)";

// kMinimal with `from` replaced by `to` (which must be there).
std::string with(const std::string& from, const std::string& to, std::string text = kMinimal) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text, const std::string& path = "robot.toml") {
  const auto r = parse_robot_config(text, path);
  return r.ok() ? std::string("(parsed)") : r.error().message;
}

// The error starts with the file and its position and holds `what` (key and reason).
#define EXPECT_CONFIG_ERROR(text, what)                                                   \
  do {                                                                                    \
    const std::string e_ = error_of(text);                                                \
    EXPECT_EQ(e_.rfind("robot.toml", 0), 0u) << e_;                                       \
    EXPECT_NE(e_.find(what), std::string::npos) << "error: " << e_ << "\nwanted: " << (what); \
  } while (0)

TEST(RobotConfig, TheExampleParses) {
  const std::string path = tree_path("firmware/config/example-robot.toml");
  const auto r = load_robot_config(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RobotConfig& c = r.value();
  const std::string dir = path.substr(0, path.rfind('/'));
  EXPECT_EQ(c.mission.self, 1);
  EXPECT_EQ(c.mission.strategy, Strategy::kPm);
  EXPECT_EQ(c.mission.seed, 7u);
  EXPECT_DOUBLE_EQ(c.mission.start.x, 2.0);
  EXPECT_DOUBLE_EQ(c.mission.start.y, 3.5);
  ASSERT_EQ(c.mission.team.members.size(), 2u);
  const Member* follower = c.mission.team.find(2);
  ASSERT_NE(follower, nullptr);
  EXPECT_EQ(follower->role, Role::kFollower);
  EXPECT_EQ(follower->partner, 1);
  EXPECT_EQ(follower->mac, (hal::MacAddress{0x02, 0xc0, 0x4d, 0x00, 0x00, 0x02}));
  EXPECT_EQ(c.mission.team.find_mac(follower->mac), 2);
  EXPECT_EQ(c.serial, "/dev/kobuki");
  EXPECT_EQ(c.map, "office");
  EXPECT_EQ(c.team_key, dir + "/team.key");
  EXPECT_EQ(c.output, "/var/lib/commap");
  EXPECT_EQ(c.radio.destination, "10.42.0.255");
  EXPECT_EQ(c.radio.port, 47700);
  EXPECT_EQ(c.rssi.kind, RssiKind::kNl80211);
  EXPECT_EQ(c.rssi.interface, "wlan0");
  ASSERT_TRUE(c.pose.has_value());
  EXPECT_EQ(c.pose->port, 47710);
  // Its limits are the defaults, written out.
  const MissionLimits d;
  EXPECT_EQ(c.mission.limits.minutes, d.minutes);
  EXPECT_EQ(c.mission.limits.candidates, d.candidates);
  EXPECT_EQ(c.mission.limits.arrive_radius_m, d.arrive_radius_m);
}

// Every key the example sets is in the --help text and in firmware/README.md.
TEST(RobotConfig, EveryKeyOfTheExampleIsDocumented) {
  const std::string example = slurp(tree_path("firmware/config/example-robot.toml"));
  const std::string readme = slurp(tree_path("firmware/README.md"));
  ASSERT_FALSE(example.empty());
  ASSERT_NE(readme.find("## Robot config"), std::string::npos);
  const std::string help = robot_config_help();
  std::set<std::string> keys;
  // Keys (`name = ...` at the start of a line) and tables (`[a.b]`, `[[a.b]]`). A hand parser:
  // std::regex trips GCC 12's maybe-uninitialized warning under AddressSanitizer.
  auto word = [](const std::string& l, std::size_t from, const char* chars) {
    std::size_t e = from;
    while (e < l.size() && std::strchr(chars, l[e]) != nullptr && l[e] != '\0') ++e;
    return l.substr(from, e - from);
  };
  std::istringstream in(example);
  std::string line;
  while (std::getline(in, line)) {
    const std::string key = word(line, 0, "abcdefghijklmnopqrstuvwxyz_");
    if (!key.empty() && line.compare(key.size(), 3, " = ") == 0) keys.insert(key);
    if (!line.empty() && line[0] == '[') {
      const std::size_t from = line.size() > 1 && line[1] == '[' ? 2 : 1;
      const std::string table = word(line, from, "abcdefghijklmnopqrstuvwxyz_.");
      if (!table.empty() && from + table.size() < line.size() && line[from + table.size()] == ']') keys.insert(table);
    }
  }
  keys.insert("x");
  keys.insert("yaw");
  EXPECT_GT(keys.size(), 30u);
  for (const std::string& k : keys) {
    EXPECT_NE(help.find(k), std::string::npos) << k << " is not in robot_config_help()";
    EXPECT_NE(readme.find(k), std::string::npos) << k << " is not in firmware/README.md";
  }
}

TEST(RobotConfig, DefaultsFillWhatIsLeftOut) {
  const auto r = parse_robot_config(kMinimal, "robot.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RobotConfig& c = r.value();
  const MissionLimits d;
  const MissionLimits& l = c.mission.limits;
  EXPECT_EQ(l.minutes, d.minutes);
  EXPECT_EQ(l.cruise_m_s, d.cruise_m_s);
  EXPECT_EQ(l.max_turn_rad_s, d.max_turn_rad_s);
  EXPECT_EQ(l.poll_period_s, d.poll_period_s);
  EXPECT_EQ(l.range_m, d.range_m);
  EXPECT_EQ(l.d_min_m, d.d_min_m);
  EXPECT_EQ(l.candidates, d.candidates);
  EXPECT_EQ(l.deadline_tolerance, d.deadline_tolerance);
  EXPECT_EQ(l.fit_budget_s, d.fit_budget_s);
  EXPECT_EQ(l.plan_budget_s, d.plan_budget_s);
  EXPECT_EQ(l.leader_silence_s, d.leader_silence_s);
  EXPECT_EQ(l.arrive_radius_m, d.arrive_radius_m);
  EXPECT_EQ(l.link_cutoff_dbm, -93.0);
  EXPECT_EQ(c.mission.strategy, Strategy::kPm);
  EXPECT_EQ(c.mission.seed, 1u);
  EXPECT_EQ(c.mission.start.yaw, 0.0);
  EXPECT_EQ(c.serial, "/dev/kobuki");
  EXPECT_EQ(c.team_key, "team.key");  // a bare file name: the folder is the working one
  EXPECT_EQ(c.radio.port, 47700);
  EXPECT_EQ(c.radio.destination_port, 47700);
  EXPECT_EQ(c.radio.bind_address, "0.0.0.0");
  EXPECT_EQ(c.radio.destination, "255.255.255.255");
  EXPECT_EQ(c.rssi.kind, RssiKind::kNl80211);
  EXPECT_EQ(c.rssi.interface, "wlan0");
  EXPECT_FALSE(c.pose.has_value());
  // destination_port follows port unless given.
  const auto p = parse_robot_config(std::string(kMinimal) + "[radio]\nport = 5000\n", "robot.toml");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p.value().radio.destination_port, 5000);
}

TEST(RobotConfig, RelativePathsResolveAgainstTheConfigFolder) {
  std::string text = with("map = \"office\"", "map = \"maps/floor.yaml\"\nserial = \"ttyUSB0\"\noutput = \"/srv/out\"");
  const auto r = parse_robot_config(text, "/etc/commap/robot.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().map, "/etc/commap/maps/floor.yaml");
  EXPECT_EQ(r.value().team_key, "/etc/commap/team.key");
  EXPECT_EQ(r.value().serial, "/etc/commap/ttyUSB0");
  EXPECT_EQ(r.value().output, "/srv/out");
}

TEST(RobotConfig, TheSignalFeedOfASimulatedWorld) {
  const auto f = parse_robot_config(std::string(kMinimal) + "[wifi]\nrssi = \"feed:47801\"\n", "robot.toml");
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f.value().rssi.kind, RssiKind::kFeed);
  EXPECT_EQ(f.value().rssi.feed_port, 47801);
  const auto top = parse_robot_config(std::string(kMinimal) + "[wifi]\nrssi = \"feed:65535\"\n", "robot.toml");
  ASSERT_TRUE(top.ok()) << top.error().message;
  EXPECT_EQ(top.value().rssi.feed_port, 65535);
}

TEST(RobotConfig, ASoloTeamWithRand) {
  const std::string text = R"([robot]
id = 3
map = "cluttered"
team_key = "/etc/commap/team.key"
[mission]
strategy = "rand"
start = { x = 0, y = 0, yaw = 6.0 }
[[team.members]]
id = 3
mac = "AA:BB:CC:DD:EE:03"
role = "solo"
[[team.members]]
id = 4
mac = "aa:bb:cc:dd:ee:04"
role = "solo"
)";
  const auto r = parse_robot_config(text, "robot.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().mission.strategy, Strategy::kRand);
  EXPECT_NEAR(r.value().mission.start.yaw, 6.0 - 2 * M_PI, 1e-12);  // wrapped
  EXPECT_EQ(r.value().mission.team.members[0].mac[0], 0xaa);
}

TEST(RobotConfig, AnRmGroup) {
  const std::string text = R"([robot]
id = 2
map = "office"
team_key = "team.key"
[mission]
strategy = "rm"
start = { x = 1.0, y = 2.0 }
[[team.members]]
id = 1
mac = "aa:bb:cc:dd:ee:01"
role = "leader"
[[team.members]]
id = 2
mac = "aa:bb:cc:dd:ee:02"
role = "follower"
partner = 1
[[team.members]]
id = 3
mac = "aa:bb:cc:dd:ee:03"
role = "follower"
partner = 1
)";
  const auto r = parse_robot_config(text, "robot.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().mission.strategy, Strategy::kRm);
  EXPECT_EQ(r.value().mission.team.members[2].partner, 1);
  EXPECT_TRUE(check(r.value().mission).ok());
  auto with_text = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_CONFIG_ERROR(with_text("role = \"leader\"\n", "role = \"leader\"\npartner = 2\n"),
                      "team.members[0].partner: an RM leader has no partner");
  EXPECT_CONFIG_ERROR(with_text("partner = 1\n[[team.members]]\nid = 3", "partner = 3\n[[team.members]]\nid = 3"),
                      "team.members[1].partner: an RM follower's partner must be the id of a leader");
  EXPECT_CONFIG_ERROR(with_text("role = \"follower\"\npartner = 1\n[[team.members]]\nid = 3",
                                "role = \"solo\"\n[[team.members]]\nid = 3"),
                      "team.members[1].role: must be \"leader\" or \"follower\" with strategy \"rm\"");
  // Groups as a whole: a leader without followers.
  EXPECT_CONFIG_ERROR(with_text("role = \"follower\"\npartner = 1\n[[team.members]]\nid = 3\nmac = \"aa:bb:cc:dd:ee:03\"\nrole = \"follower\"\npartner = 1",
                                "role = \"follower\"\npartner = 1\n[[team.members]]\nid = 3\nmac = \"aa:bb:cc:dd:ee:03\"\nrole = \"leader\""),
                      "team.members: robot 3: an RM leader needs 1 to 5 followers, it has 0");
}

TEST(RobotConfig, BadMembersNameTheMemberAndKey) {
  EXPECT_CONFIG_ERROR(with("mac = \"aa:bb:cc:dd:ee:02\"", "mac = \"zz\""),
                      "team.members[1].mac: not a MAC address (aa:bb:cc:dd:ee:ff): \"zz\"");
  EXPECT_CONFIG_ERROR(with("mac = \"aa:bb:cc:dd:ee:02\"", "mac = \"aa:bb:cc:dd:ee:0g\""), "team.members[1].mac: not a MAC");
  EXPECT_CONFIG_ERROR(with("mac = \"aa:bb:cc:dd:ee:02\"", "mac = \"aa-bb-cc-dd-ee-02\""), "team.members[1].mac: not a MAC");
  EXPECT_CONFIG_ERROR(with("mac = \"aa:bb:cc:dd:ee:02\"", "mac = 12"), "team.members[1].mac: not a MAC address (aa:bb:cc:dd:ee:ff): 12");
  EXPECT_CONFIG_ERROR(with("mac = \"aa:bb:cc:dd:ee:02\"", "mac = \"01:00:5e:00:00:01\""), "team.members[1].mac: a group (multicast) address");
  EXPECT_CONFIG_ERROR(with("mac = \"aa:bb:cc:dd:ee:02\"", "mac = \"aa:bb:cc:dd:ee:01\""),
                      "team.members[1].mac: MAC aa:bb:cc:dd:ee:01 is also team.members[0]'s");
  EXPECT_CONFIG_ERROR(with("id = 2\n", "id = 1\n"), "team.members[1].id: id 1 is also team.members[0]'s");
  EXPECT_CONFIG_ERROR(with("id = 2\n", "id = 64\n"), "team.members[1].id: must be an integer from 0 to 63, got 64");
  EXPECT_CONFIG_ERROR(with("role = \"follower\"", "role = \"boss\""),
                      "team.members[1].role: must be \"leader\", \"follower\" or \"solo\", got \"boss\"");
  EXPECT_CONFIG_ERROR(with("role = \"follower\"\n", ""), "team.members[1].role: missing");
  EXPECT_CONFIG_ERROR(with("role = \"follower\"", "role = \"follower\"\nrank = 2"), "team.members[1].rank: unknown key (known here: id, mac, role, partner)");
  const std::string team = std::string(kMinimal).substr(std::string(kMinimal).find("[[team.members]]"));
  EXPECT_CONFIG_ERROR(with(team, "[team]\nmembers = 5\n"), "team.members: must be 1 to 8 [[team.members]] tables, got 5");
  EXPECT_CONFIG_ERROR(with(team, "[team]\nmembers = []\n"), "team.members: must be 1 to 8");
  std::string nine = with(team, "");
  for (int i = 0; i < 9; ++i) nine += "[[team.members]]\nid = " + std::to_string(i + 1) + "\nmac = \"aa:bb:cc:dd:ee:1" + std::to_string(i) + "\"\nrole = \"solo\"\n";
  EXPECT_CONFIG_ERROR(nine, "team.members: must be 1 to 8");
  EXPECT_CONFIG_ERROR(with(team, "[team]\nmembers = [1]\n"), "team.members[0]: must be a table with id, mac, role, got 1");
  EXPECT_CONFIG_ERROR(with(team, ""), "team: missing");
}

TEST(RobotConfig, PairsMustBeMutualAndOfOppositeRoles) {
  EXPECT_CONFIG_ERROR(with("partner = 1", "partner = 9"), "team.members[1].partner: not the id of a team member, got 9");
  EXPECT_CONFIG_ERROR(with("role = \"follower\"", "role = \"leader\""),
                      "team.members[0].partner: a leader's partner must be a follower, robot 2 is a leader");
  const std::string three = std::string(kMinimal) + "[[team.members]]\nid = 3\nmac = \"aa:bb:cc:dd:ee:03\"\nrole = \"follower\"\npartner = 1\n";
  EXPECT_CONFIG_ERROR(three, "team.members[2].partner: robot 1 names robot 2 as its partner, not 3");
  EXPECT_CONFIG_ERROR(with("partner = 2\n", "partner = 3\n", three), "team.members[1].partner: robot 1 names robot 3 as its partner, not 2");
  EXPECT_CONFIG_ERROR(with("partner = 1\n", ""), "team.members[1].partner: missing");
  EXPECT_CONFIG_ERROR(with("role = \"follower\"", "role = \"solo\""), "team.members[0].partner");
  EXPECT_CONFIG_ERROR(with("[mission]\n", "[mission]\nstrategy = \"rand\"\n"),
                      "team.members[0].role: must be \"solo\" with strategy \"rand\", got \"leader\"");
  EXPECT_CONFIG_ERROR(with("id = 1\nmap", "id = 5\nmap"), "robot.id: 5 is not one of team.members");
}

// Every limit at the edge of what the parser accepts is one the mission's own check() takes, so
// a config that parses is one Node::create does not refuse (the fuzz target checks the same).
TEST(RobotConfig, TheParsersRangesAreWithinTheMissionsCheck) {
  const std::string lim = std::string(kMinimal) + "[mission.limits]\n";
  for (const char* edge : {"minutes = 1440", "cruise_m_s = 0.7", "max_turn_rad_s = 3.141592653589793",
                           "poll_period_s = 600", "poll_period_s = 0", "range_m = 1000", "d_min_m = 1000",
                           "candidates = 10000", "candidates = 1", "deadline_tolerance = 1",
                           "fit_budget_s = 60", "plan_budget_s = 60", "leader_silence_s = 3600",
                           "arrive_radius_m = 10", "link_cutoff_dbm = -120", "link_cutoff_dbm = 0"}) {
    const auto r = parse_robot_config(lim + edge + "\n", "robot.toml");
    ASSERT_TRUE(r.ok()) << edge << ": " << r.error().message;
    const Status e = check(r.value().mission);
    EXPECT_TRUE(e.ok()) << edge << ": " << (e ? "" : e.error().message);
  }
}

// Issue 21: a mission shorter than one period of the robot's 20 ms loop (1e-300 minutes, a
// mistyped value) was taken; refused as commap-sim's --minutes refuses it, with the file, the
// line, the key and the range. 0.001 itself, and 0.0010 as typed, are missions.
TEST(RobotConfig, MinutesBelowOnePeriodOfTheLoopAreRefused) {
  const std::string lim = std::string(kMinimal) + "[mission.limits]\n";
  const std::size_t line = static_cast<std::size_t>(std::count(lim.begin(), lim.end(), '\n')) + 1;
  for (const char* v : {"1e-300", "0", "-1"})
    EXPECT_EQ(error_of(lim + "minutes = " + v + "\n"), "robot.toml:" + std::to_string(line) +
                                                         ":11: mission.limits.minutes: must be a number >= 0.001 and <= 1440, got " + v)
        << v;
  // Shown as toml++ prints a double (0.00050000000000000001), as every float in these messages.
  for (const char* v : {"0.0005", "0.00099", "0.000999999"})
    EXPECT_CONFIG_ERROR(lim + "minutes = " + v + "\n", "mission.limits.minutes: must be a number >= 0.001 and <= 1440, got 0.000");
  for (const char* v : {"0.001", "0.0010", "1440"}) {
    const auto r = parse_robot_config(lim + "minutes = " + v + "\n", "robot.toml");
    ASSERT_TRUE(r.ok()) << v << ": " << r.error().message;
    EXPECT_EQ(r.value().mission.limits.minutes, std::stod(v));
    EXPECT_TRUE(check(r.value().mission).ok()) << v;
  }
  EXPECT_EQ(kMinMissionMinutes, 0.001);
}

TEST(RobotConfig, NumbersOutOfPhysicalRange) {
  const std::string lim = std::string(kMinimal) + "[mission.limits]\n";
  EXPECT_CONFIG_ERROR(lim + "cruise_m_s = -0.2\n", "mission.limits.cruise_m_s: must be a number > 0 and <= 0.7, got -0.2");
  EXPECT_CONFIG_ERROR(lim + "cruise_m_s = 0.8\n", "mission.limits.cruise_m_s: must be a number > 0 and <= 0.7");
  EXPECT_CONFIG_ERROR(lim + "cruise_m_s = nan\n", "mission.limits.cruise_m_s: must be a number > 0 and <= 0.7, got nan");
  EXPECT_CONFIG_ERROR(lim + "minutes = inf\n", "mission.limits.minutes: must be a number >= 0.001");
  EXPECT_CONFIG_ERROR(lim + "minutes = \"30\"\n", "mission.limits.minutes: must be a number >= 0.001 and <= 1440, got \"30\"");
  EXPECT_CONFIG_ERROR(lim + "max_turn_rad_s = 0\n", "mission.limits.max_turn_rad_s: must be a number > 0");
  EXPECT_CONFIG_ERROR(lim + "candidates = 0\n", "mission.limits.candidates: must be an integer from 1 to 10000, got 0");
  EXPECT_CONFIG_ERROR(lim + "candidates = 10001\n", "mission.limits.candidates: must be an integer from 1 to 10000");
  EXPECT_CONFIG_ERROR(lim + "poll_period_s = 601\n", "mission.limits.poll_period_s: must be a number >= 0 and <= 600");
  EXPECT_CONFIG_ERROR(lim + "candidates = 2.5\n", "mission.limits.candidates: must be an integer");
  EXPECT_CONFIG_ERROR(lim + "deadline_tolerance = 1.5\n", "mission.limits.deadline_tolerance: must be a number >= 0 and <= 1");
  EXPECT_CONFIG_ERROR(lim + "range_m = -1\n", "mission.limits.range_m");
  EXPECT_CONFIG_ERROR(lim + "poll_period_s = -3\n", "mission.limits.poll_period_s");
  EXPECT_CONFIG_ERROR(lim + "d_min_m = -1\n", "mission.limits.d_min_m");
  EXPECT_CONFIG_ERROR(lim + "fit_budget_s = 0\n", "mission.limits.fit_budget_s");
  EXPECT_CONFIG_ERROR(lim + "plan_budget_s = -1\n", "mission.limits.plan_budget_s");
  EXPECT_CONFIG_ERROR(lim + "leader_silence_s = 0\n", "mission.limits.leader_silence_s");
  EXPECT_CONFIG_ERROR(lim + "arrive_radius_m = 0\n", "mission.limits.arrive_radius_m");
  EXPECT_CONFIG_ERROR(lim + "link_cutoff_dbm = -121\n", "mission.limits.link_cutoff_dbm: must be a number >= -120 and <= 0");
  EXPECT_CONFIG_ERROR(lim + "link_cutoff_dbm = 3\n", "mission.limits.link_cutoff_dbm");
  EXPECT_CONFIG_ERROR(lim + "link_cutoff_dbm = nan\n", "mission.limits.link_cutoff_dbm");
  EXPECT_CONFIG_ERROR(lim + "minuts = 20\n", "mission.limits.minuts: unknown key (known here: minutes, cruise_m_s,");
  EXPECT_CONFIG_ERROR(with("x = 1.0", "x = nan"), "mission.start.x: must be a number >= -100000 and <= 100000, got nan");
  EXPECT_CONFIG_ERROR(with("y = 2.0 }", "y = 2.0, yaw = 7 }"), "mission.start.yaw: must be a number");
  EXPECT_CONFIG_ERROR(with("x = 1.0, ", ""), "mission.start.x: missing");
  EXPECT_CONFIG_ERROR(with("[mission]\n", "[mission]\nseed = -1\n"), "mission.seed: must be an integer from 0 to");
  EXPECT_CONFIG_ERROR(with("id = 1\nmap", "id = -1\nmap"), "robot.id: must be an integer from 0 to 63, got -1");
}

TEST(RobotConfig, MissingAndUnknownKeysAndTables) {
  EXPECT_CONFIG_ERROR(with("id = 1\nmap", "map"), "robot.id: missing");
  EXPECT_CONFIG_ERROR(with("map = \"office\"\n", ""), "robot.map: missing");
  EXPECT_CONFIG_ERROR(with("team_key = \"team.key\"\n", ""), "robot.team_key: missing");
  EXPECT_CONFIG_ERROR(with("start = { x = 1.0, y = 2.0 }\n", ""), "mission.start: missing");
  EXPECT_CONFIG_ERROR(std::string(kMinimal) + "[radoi]\nport = 1\n", "radoi: unknown key (known here: robot, mission, team, radio, wifi, pose, realtime)");
  EXPECT_CONFIG_ERROR(with("map = \"office\"", "map = \"office\"\nserail = \"/dev/ttyUSB0\""), "robot.serail: unknown key");
  EXPECT_CONFIG_ERROR(with("[mission]\n", "[mission]\nstrategy = \"greedy\"\n"), "mission.strategy: must be \"pm\", \"rm\" or \"rand\", got \"greedy\"");
  EXPECT_CONFIG_ERROR("mission = 3\n" + with("[mission]\nstart = { x = 1.0, y = 2.0 }\n", ""), "mission: must be a table, got 3");
  EXPECT_CONFIG_ERROR(with("map = \"office\"", "map = \"moon\""), "robot.map: must be a map YAML file (ending in .yaml) or one of office, cluttered");
  EXPECT_CONFIG_ERROR(with("map = \"office\"", "map = \"\""), "robot.map: must not be empty");
  EXPECT_EQ(error_of("[robot]\nid = \n").rfind("robot.toml:2:", 0), 0u) << error_of("[robot]\nid = \n");
  EXPECT_NE(error_of("[robot]\nid = \n").find("not valid TOML"), std::string::npos);
  EXPECT_EQ(error_of("# caf\xc3\xa9\n").rfind("robot.toml:1:6: byte 0xc3 not allowed", 0), 0u);
  EXPECT_EQ(error_of(with("id = 1\nmap", "id = 1\nid = 2\nmap")).rfind("robot.toml:3:", 0), 0u);  // duplicate key
  // An empty config names every required key it lacks, not only the first (issue 21).
  EXPECT_EQ(error_of(""), "robot.toml: missing required keys: robot.id, robot.map, robot.team_key, mission.start, "
                          "team.members (firmware/README.md, \"Robot config\")");
  EXPECT_EQ(error_of("[mission]\n[robot]\nid = 0\n"), "robot.toml: missing required keys: robot.map, robot.team_key, "
                                                       "mission.start, team.members (firmware/README.md, \"Robot config\")");
}

TEST(RobotConfig, RadioWifiAndPoseSettings) {
  const std::string base = kMinimal;
  EXPECT_CONFIG_ERROR(base + "[radio]\nport = 0\n", "radio.port: must be an integer from 1 to 65535, got 0");
  EXPECT_CONFIG_ERROR(base + "[radio]\nport = 70000\n", "radio.port: must be an integer from 1 to 65535");
  EXPECT_CONFIG_ERROR(base + "[radio]\ndestination = \"10.42.0.256\"\n", "radio.destination: not a numeric IPv4 address, got \"10.42.0.256\"");
  EXPECT_CONFIG_ERROR(base + "[radio]\nbind = \"localhost\"\n", "radio.bind: not a numeric IPv4 address");
  EXPECT_CONFIG_ERROR(base + "[radio]\ndestination = \"239.1.2.3\"\n", "radio.multicast_interface: missing");
  EXPECT_CONFIG_ERROR(base + "[radio]\nmulticast_interface = \"10.42.0.1\"\n", "radio.multicast_interface: only for a multicast destination");
  EXPECT_CONFIG_ERROR(base + "[radio]\ndevice = \"wlan 0\"\n", "radio.device: not a network interface name");
  EXPECT_CONFIG_ERROR(base + "[radio]\nprot = 1\n", "radio.prot: unknown key");
  const auto mc = parse_robot_config(base + "[radio]\ndestination = \"239.1.2.3\"\nmulticast_interface = \"10.42.0.1\"\n", "robot.toml");
  EXPECT_TRUE(mc.ok()) << mc.error().message;
  EXPECT_CONFIG_ERROR(base + "[wifi]\nrssi = \"iw\"\n", "wifi.rssi: must be \"nl80211\" or \"feed:PORT\" (PORT 1..65535), got \"iw\"");
  // What earlier versions accepted but no build could open is refused, not silently kept.
  EXPECT_CONFIG_ERROR(base + "[wifi]\nrssi = \"model\"\n", "wifi.rssi: must be \"nl80211\" or \"feed:PORT\"");
  EXPECT_CONFIG_ERROR(base + "[wifi]\nrssi = \"replay:run.cap\"\n", "wifi.rssi: must be");
  for (const char* port : {"feed:", "feed:0", "feed:65536", "feed:-1", "feed:+80", "feed: 80", "feed:80x", "feed:0x50", "feed:999999"}) {
    EXPECT_CONFIG_ERROR(base + "[wifi]\nrssi = \"" + port + "\"\n", "wifi.rssi: must be \"nl80211\" or \"feed:PORT\"");
  }
  EXPECT_CONFIG_ERROR(base + "[wifi]\nrssi = \"feed:47801\"\ninterface = \"wlan0\"\n", "wifi.interface: only with wifi.rssi = \"nl80211\"");
  EXPECT_CONFIG_ERROR(base + "[wifi]\ninterface = \"a/b\"\n", "wifi.interface: not a network interface name");
  EXPECT_CONFIG_ERROR(base + "[wifi]\ninterface = \"averyveryverylongname\"\n", "wifi.interface: not a network interface name");
  EXPECT_CONFIG_ERROR(base + "[wifi]\nsignal = \"paper\"\n", "wifi.signal: unknown key (known here: rssi, interface)");
  EXPECT_CONFIG_ERROR(base + "[pose]\nport = -1\n", "pose.port: must be an integer from 1 to 65535");
  EXPECT_CONFIG_ERROR(base + "[pose]\nmax_age_ms = 0\n", "pose.max_age_ms: must be an integer from 1 to 10000");
  EXPECT_CONFIG_ERROR(base + "[pose]\nstamp_is_our_clock = 1\n", "pose.stamp_is_our_clock: must be true or false, got 1");
  const auto pose = parse_robot_config(base + "[pose]\n", "robot.toml");
  ASSERT_TRUE(pose.ok()) << pose.error().message;
  ASSERT_TRUE(pose.value().pose.has_value());
  EXPECT_EQ(pose.value().pose->bind_address, "127.0.0.1");
}

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/commap-robotconfig-XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

// The loop thread's real-time settings: off by default, each key in its range.
TEST(RobotConfig, RealtimeSettings) {
  const auto d = parse_robot_config(kMinimal, "robot.toml");
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_FALSE(d.value().realtime.lock_memory);
  EXPECT_EQ(d.value().realtime.fifo_priority, 0);
  EXPECT_FALSE(d.value().realtime.required);
  const auto r = parse_robot_config(std::string(kMinimal) + "[realtime]\nlock_memory = true\nfifo_priority = 99\nrequired = true\n",
                                    "robot.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r.value().realtime.lock_memory);
  EXPECT_EQ(r.value().realtime.fifo_priority, 99);
  EXPECT_TRUE(r.value().realtime.required);
  EXPECT_CONFIG_ERROR(std::string(kMinimal) + "[realtime]\nfifo_priority = 100\n", "realtime.fifo_priority");
  EXPECT_CONFIG_ERROR(std::string(kMinimal) + "[realtime]\nfifo_priority = -1\n", "realtime.fifo_priority");
  EXPECT_CONFIG_ERROR(std::string(kMinimal) + "[realtime]\nlock_memory = 1\n", "realtime.lock_memory");
  EXPECT_CONFIG_ERROR(std::string(kMinimal) + "[realtime]\nmlock = true\n", "realtime.mlock: unknown key");
}

TEST(RobotConfig, FilesThatAreNoConfig) {
  TempDir d;
  auto dir = load_robot_config(d.path);
  ASSERT_FALSE(dir.ok());
  EXPECT_EQ(dir.error().message, d.path + ": is a directory, not a file (robot config file)");
  auto zero = load_robot_config("/dev/zero");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "/dev/zero: larger than the limit of 262144 bytes (robot config file)");
  const std::string huge = d.path + "/huge.toml";
  ASSERT_EQ(std::system(("truncate -s 4G '" + huge + "'").c_str()), 0);
  auto h = load_robot_config(huge);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().message, huge + ": 4294967296 bytes, larger than the limit of 262144 bytes (robot config file)");
  auto none = load_robot_config(d.path + "/none.toml");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("none.toml: cannot open: No such file or directory"), std::string::npos);
  // A real file in that folder: its relative paths land next to it.
  const std::string file = d.path + "/robot.toml";
  std::ofstream(file) << kMinimal;
  auto ok = load_robot_config(file);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok.value().team_key, d.path + "/team.key");
  EXPECT_EQ(ok.value().path, file);
}

// The example mangled 3000 ways (bytes replaced by TOML's punctuation, spans cut, lines doubled):
// each parses or gives an error naming the file, never a crash or an empty message.
TEST(RobotConfig, MangledExamplesGiveErrorsNotCrashes) {
  const std::string example = slurp(tree_path("firmware/config/example-robot.toml"));
  ASSERT_FALSE(example.empty());
  SplitMix64 rng(42);
  const std::string alphabet = "[]{}=\"',.#\n 0123456789-+eEnaif:_xyzlmor";
  int errors = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string t = example;
    const int edits = 1 + static_cast<int>(rng.next() % 3);
    for (int k = 0; k < edits && !t.empty(); ++k) {
      const std::size_t at = rng.next() % t.size();
      switch (rng.next() % 3) {
        case 0: t[at] = alphabet[rng.next() % alphabet.size()]; break;
        case 1: t.erase(at, 1 + rng.next() % 40); break;
        default: {
          const std::size_t start = t.rfind('\n', at) == std::string::npos ? 0 : t.rfind('\n', at) + 1;
          const std::size_t end = t.find('\n', at);
          t.insert(start, t.substr(start, end == std::string::npos ? std::string::npos : end - start + 1));
        }
      }
    }
    const auto r = parse_robot_config(t, "robot.toml");
    if (r.ok()) continue;
    ++errors;
    ASSERT_EQ(r.error().message.rfind("robot.toml", 0), 0u) << r.error().message << "\n" << t;
    ASSERT_GT(r.error().message.size(), 14u) << t;
  }
  EXPECT_GT(errors, 1500);  // most manglings break something; the rest are still valid configs
}

TEST(RobotConfig, HelpNamesUsage) {
  const std::string help = robot_config_help();
  EXPECT_EQ(help.rfind("usage: commap --config FILE", 0), 0u);
  EXPECT_NE(help.find("SIGUSR1"), std::string::npos);
}

}  // namespace
}  // namespace commap::firmware
