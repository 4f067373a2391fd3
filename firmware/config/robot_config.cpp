// The robot binary's config file (see robot_config.hpp): toml++ through common/toml.hpp.
#include "firmware/config/robot_config.hpp"
#include "common/hex_digit.hpp"

#include <arpa/inet.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <vector>

#include "common/file_io.hpp"
#include "common/toml.hpp"
#include "planning/environments.hpp"

namespace commap::firmware {
namespace {

struct Ctx {
  const std::string& file;
  std::string dir;  // the config's folder ("" for a bare file name)
};

std::string where(const Ctx& ctx, const toml::node* node, std::string_view key) {
  std::ostringstream out;
  out << ctx.file;
  if (node != nullptr && node->source().begin.line > 0) {
    out << ':' << node->source().begin.line << ':' << node->source().begin.column;
  }
  out << ": " << key << ": ";
  return out.str();
}

std::string shown(const toml::node& node) {
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  if (const auto* str = node.as_string()) {
    std::string q = "\"";
    for (char ch : str->get()) {
      if (ch == '"' || ch == '\\') q += '\\';
      q += ch;
    }
    return q + "\"";
  }
  std::ostringstream out;
  node.visit([&](auto&& v) { out << v; });
  return out.str();
}

Error bad(const Ctx& ctx, const toml::node& node, std::string_view key, std::string_view what) {
  return Error{where(ctx, &node, key) + std::string(what) + ", got " + shown(node)};
}
Error missing(const Ctx& ctx, std::string_view key, std::string_view what) {
  return Error{ctx.file + ": " + std::string(key) + ": missing (" + std::string(what) + ")"};
}

std::string join(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : std::string(prefix) + "." + std::string(key);
}

// Unknown keys are typos: refused, with the keys that table knows.
Status check_keys(const Ctx& ctx, const toml::table& t, std::string_view prefix,
                  std::initializer_list<std::string_view> known) {
  for (const auto& [k, node] : t) {
    bool found = false;
    for (std::string_view name : known) found = found || k.str() == name;
    if (found) continue;
    std::string list;
    for (std::string_view name : known) list += (list.empty() ? "" : ", ") + std::string(name);
    return Error{where(ctx, &node, join(prefix, k.str())) + "unknown key (known here: " + list + ")"};
  }
  return Done{};
}

// A sub-table, or nullptr when absent; an error when it is there but no table.
Result<const toml::table*> table_at(const Ctx& ctx, const toml::table& t, std::string_view prefix,
                                    std::string_view key) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return static_cast<const toml::table*>(nullptr);
  if (!n->is_table()) return bad(ctx, *n, join(prefix, key), "must be a table");
  return n->as_table();
}

// A finite number (integers are accepted) within [lo, hi] (lo excluded when lo_open).
Status number(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
              double lo, double hi, bool lo_open, double& out) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return Done{};
  std::ostringstream need;
  need << "must be a number " << (lo_open ? "> " : ">= ") << lo << " and <= " << hi;
  if (!n->is_number()) return bad(ctx, *n, join(prefix, key), need.str());
  const double v = n->value<double>().value_or(NAN);
  if (!std::isfinite(v) || v > hi || v < lo || (lo_open && v == lo)) return bad(ctx, *n, join(prefix, key), need.str());
  out = v;
  return Done{};
}

Status integer(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
               std::int64_t lo, std::int64_t hi, std::int64_t& out) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return Done{};
  const auto v = n->value_exact<std::int64_t>();
  if (!n->is_integer() || !v || *v < lo || *v > hi) {
    return bad(ctx, *n, join(prefix, key),
               "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  }
  out = *v;
  return Done{};
}

template <typename T>
Status integer_as(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
                  std::int64_t lo, std::int64_t hi, T& out) {
  std::int64_t v = static_cast<std::int64_t>(out);
  if (Status s = integer(ctx, t, prefix, key, lo, hi, v); !s) return s;
  out = static_cast<T>(v);
  return Done{};
}

Status string(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
              bool allow_empty, std::string& out) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return Done{};
  if (!n->is_string()) return bad(ctx, *n, join(prefix, key), "must be a string");
  std::string v = *n->value<std::string>();
  if (!allow_empty && v.empty()) return bad(ctx, *n, join(prefix, key), "must not be empty");
  out = std::move(v);
  return Done{};
}

Status boolean(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
               bool& out) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return Done{};
  if (!n->is_boolean()) return bad(ctx, *n, join(prefix, key), "must be true or false");
  out = *n->value<bool>();
  return Done{};
}

// Relative paths are relative to the config file's folder, not to wherever the binary started.
std::string resolve(const Ctx& ctx, const std::string& p) {
  if (p.empty() || p.front() == '/' || ctx.dir.empty()) return p;
  return ctx.dir + "/" + p;
}

Status path(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
            std::string& out) {
  if (Status s = string(ctx, t, prefix, key, false, out); !s) return s;
  if (t.get(key) != nullptr) out = resolve(ctx, out);
  return Done{};
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

Status ipv4(const Ctx& ctx, const toml::table& t, std::string_view prefix, std::string_view key,
            bool allow_empty, std::string& out) {
  if (Status s = string(ctx, t, prefix, key, allow_empty, out); !s) return s;
  const toml::node* n = t.get(key);
  if (n != nullptr && !(allow_empty && out.empty()) && !is_ipv4(out)) {
    return bad(ctx, *n, join(prefix, key), "not a numeric IPv4 address");
  }
  return Done{};
}


// "aa:bb:cc:dd:ee:ff" (either case).
std::optional<hal::MacAddress> parse_mac(std::string_view s) {
  if (s.size() != 17) return std::nullopt;
  hal::MacAddress mac{};
  for (std::size_t i = 0; i < 6; ++i) {
    const int hi = hex_digit(s[3 * i]), lo = hex_digit(s[3 * i + 1]);
    if (hi < 0 || lo < 0 || (i < 5 && s[3 * i + 2] != ':')) return std::nullopt;
    mac[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return mac;
}

// A network interface name as the kernel takes it (IFNAMSIZ 16 with the terminator).
bool is_interface_name(const std::string& s) {
  if (s.empty() || s.size() > 15 || s == "." || s == "..") return false;
  for (char c : s) {
    if (c == '/' || c == ':' || c <= ' ' || c > '~') return false;
  }
  return true;
}

bool is_environment_name(std::string_view s) {
  std::string_view names = planning::kEnvironmentNames;  // "office, cluttered, ..."
  while (!names.empty()) {
    const std::size_t comma = names.find(',');
    std::string_view name = names.substr(0, comma);
    while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
    if (name == s) return true;
    if (comma == std::string_view::npos) break;
    names.remove_prefix(comma + 1);
  }
  return false;
}

const char* role_name(Role r) {
  switch (r) {
    case Role::kLeader: return "leader";
    case Role::kFollower: return "follower";
    case Role::kSolo: return "solo";
  }
  return "?";
}

Status parse_robot(const Ctx& ctx, const toml::table& doc, RobotConfig& c) {
  auto rt = table_at(ctx, doc, "", "robot");
  if (!rt) return rt.error();
  if (rt.value() == nullptr) return missing(ctx, "robot", "a [robot] table with id, map and team_key");
  const toml::table& t = *rt.value();
  if (Status s = check_keys(ctx, t, "robot", {"id", "serial", "wait_for_serial", "map", "team_key", "output"}); !s) return s;
  if (t.get("id") == nullptr) return missing(ctx, "robot.id", "this robot's id, 0..63, one of team.members");
  if (Status s = integer_as(ctx, t, "robot", "id", 0, 63, c.mission.self); !s) return s;
  if (Status s = path(ctx, t, "robot", "serial", c.serial); !s) return s;
  if (Status s = boolean(ctx, t, "robot", "wait_for_serial", c.wait_for_serial); !s) return s;
  if (Status s = path(ctx, t, "robot", "team_key", c.team_key); !s) return s;
  if (c.team_key.empty()) return missing(ctx, "robot.team_key", "the team key file");
  if (Status s = path(ctx, t, "robot", "output", c.output); !s) return s;
  const toml::node* map = t.get("map");
  if (map == nullptr) return missing(ctx, "robot.map", "a ROS map YAML file or one of " + std::string(planning::kEnvironmentNames));
  if (Status s = string(ctx, t, "robot", "map", false, c.map); !s) return s;
  if (c.map.size() > 5 && c.map.ends_with(".yaml")) {
    c.map = resolve(ctx, c.map);
  } else if (!is_environment_name(c.map)) {
    return bad(ctx, *map, "robot.map",
               "must be a map YAML file (ending in .yaml) or one of " + std::string(planning::kEnvironmentNames));
  }
  return Done{};
}

Status parse_limits(const Ctx& ctx, const toml::table& t, MissionLimits& l) {
  constexpr std::string_view p = "mission.limits";
  if (Status s = check_keys(ctx, t, p, {"minutes", "cruise_m_s", "max_turn_rad_s", "poll_period_s", "range_m",
                                        "d_min_m", "candidates", "deadline_tolerance", "fit_budget_s",
                                        "plan_budget_s", "leader_silence_s", "arrive_radius_m", "link_cutoff_dbm"});
      !s) {
    return s;
  }
  // Physical ranges: a TurtleBot 2 drives at most 0.7 m/s and turns at most 180 deg/s. No range
  // is wider than the mission's own check() (firmware/mission/config.cpp): a config this parser
  // accepts is one Node::create takes.
  // At least one period of the robot's loop, as commap-sim's --minutes (issue 21: 1e-300 was
  // taken, a mission over before it began).
  if (Status s = number(ctx, t, p, "minutes", kMinMissionMinutes, 24 * 60, false, l.minutes); !s) return s;
  if (Status s = number(ctx, t, p, "cruise_m_s", 0, 0.7, true, l.cruise_m_s); !s) return s;
  if (Status s = number(ctx, t, p, "max_turn_rad_s", 0, std::numbers::pi, true, l.max_turn_rad_s); !s) return s;
  if (Status s = number(ctx, t, p, "poll_period_s", 0, 600, false, l.poll_period_s); !s) return s;
  if (Status s = number(ctx, t, p, "range_m", 0, 1000, true, l.range_m); !s) return s;
  if (Status s = number(ctx, t, p, "d_min_m", 0, 1000, false, l.d_min_m); !s) return s;
  if (Status s = integer_as(ctx, t, p, "candidates", 1, 10'000, l.candidates); !s) return s;
  if (Status s = number(ctx, t, p, "deadline_tolerance", 0, 1, false, l.deadline_tolerance); !s) return s;
  if (Status s = number(ctx, t, p, "fit_budget_s", 0, 60, true, l.fit_budget_s); !s) return s;
  if (Status s = number(ctx, t, p, "plan_budget_s", 0, 60, true, l.plan_budget_s); !s) return s;
  if (Status s = number(ctx, t, p, "leader_silence_s", 0, 3600, true, l.leader_silence_s); !s) return s;
  if (Status s = number(ctx, t, p, "arrive_radius_m", 0, 10, true, l.arrive_radius_m); !s) return s;
  // The wire's range of signals (a censored reading carries the cutoff).
  if (Status s = number(ctx, t, p, "link_cutoff_dbm", -120, 0, false, l.link_cutoff_dbm); !s) return s;
  return Done{};
}

Status parse_mission(const Ctx& ctx, const toml::table& doc, MissionConfig& m) {
  auto mt = table_at(ctx, doc, "", "mission");
  if (!mt) return mt.error();
  if (mt.value() == nullptr) return missing(ctx, "mission", "a [mission] table with strategy and start");
  const toml::table& t = *mt.value();
  if (Status s = check_keys(ctx, t, "mission", {"strategy", "seed", "start", "limits"}); !s) return s;
  if (const toml::node* s = t.get("strategy")) {
    const auto v = s->value<std::string>();
    if (!s->is_string() || !v || (*v != "pm" && *v != "rand" && *v != "rm"))
      return bad(ctx, *s, "mission.strategy", "must be \"pm\", \"rm\" or \"rand\"");
    m.strategy = *v == "pm" ? Strategy::kPm : *v == "rm" ? Strategy::kRm : Strategy::kRand;
  }
  std::int64_t seed = static_cast<std::int64_t>(m.seed);
  if (Status s = integer(ctx, t, "mission", "seed", 0, INT64_MAX, seed); !s) return s;
  m.seed = static_cast<std::uint64_t>(seed);

  auto st = table_at(ctx, t, "mission", "start");
  if (!st) return st.error();
  if (st.value() == nullptr) return missing(ctx, "mission.start", "the start pose in the map frame: {x, y, yaw}");
  const toml::table& start = *st.value();
  if (Status s = check_keys(ctx, start, "mission.start", {"x", "y", "yaw"}); !s) return s;
  for (std::string_view k : {"x", "y"}) {
    if (start.get(k) == nullptr) return missing(ctx, join("mission.start", k), "metres in the map frame");
  }
  // The wire refuses coordinates beyond 100 km.
  if (Status s = number(ctx, start, "mission.start", "x", -1e5, 1e5, false, m.start.x); !s) return s;
  if (Status s = number(ctx, start, "mission.start", "y", -1e5, 1e5, false, m.start.y); !s) return s;
  double yaw = 0.0;
  if (Status s = number(ctx, start, "mission.start", "yaw", -2 * std::numbers::pi, 2 * std::numbers::pi, false, yaw); !s) return s;
  m.start.yaw = wrap_angle(yaw);

  auto lt = table_at(ctx, t, "mission", "limits");
  if (!lt) return lt.error();
  if (lt.value() != nullptr) return parse_limits(ctx, *lt.value(), m.limits);
  return Done{};
}

Status parse_team(const Ctx& ctx, const toml::table& doc, MissionConfig& m) {
  auto tt = table_at(ctx, doc, "", "team");
  if (!tt) return tt.error();
  if (tt.value() == nullptr) return missing(ctx, "team", "[[team.members]] entries with id, mac, role");
  const toml::table& t = *tt.value();
  if (Status s = check_keys(ctx, t, "team", {"members"}); !s) return s;
  const toml::node* mn = t.get("members");
  if (mn == nullptr) return missing(ctx, "team.members", "[[team.members]] entries with id, mac, role");
  const toml::array* arr = mn->as_array();
  if (arr == nullptr || arr->empty() || arr->size() > kMaxTeam) {
    return bad(ctx, *mn, "team.members", "must be 1 to " + std::to_string(kMaxTeam) + " [[team.members]] tables");
  }
  std::vector<const toml::node*> nodes;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string p = "team.members[" + std::to_string(i) + "]";
    const toml::node& node = (*arr)[i];
    if (!node.is_table()) return bad(ctx, node, p, "must be a table with id, mac, role");
    const toml::table& mt = *node.as_table();
    if (Status s = check_keys(ctx, mt, p, {"id", "mac", "role", "partner"}); !s) return s;
    Member mem;
    for (std::string_view k : {"id", "mac", "role"}) {
      if (mt.get(k) == nullptr) return missing(ctx, join(p, k), "every member has id, mac and role");
    }
    if (Status s = integer_as(ctx, mt, p, "id", 0, 63, mem.id); !s) return s;
    const toml::node& macn = *mt.get("mac");
    const auto mac_text = macn.value<std::string>();
    const auto mac = macn.is_string() && mac_text ? parse_mac(*mac_text) : std::nullopt;
    if (!mac) return Error{where(ctx, &macn, join(p, "mac")) + "not a MAC address (aa:bb:cc:dd:ee:ff): " + shown(macn)};
    if ((*mac)[0] & 1) return Error{where(ctx, &macn, join(p, "mac")) + "a group (multicast) address, not a station's: " + shown(macn)};
    mem.mac = *mac;
    const toml::node& rn = *mt.get("role");
    const auto role = rn.value<std::string>();
    if (!rn.is_string() || !role || (*role != "leader" && *role != "follower" && *role != "solo")) {
      return bad(ctx, rn, join(p, "role"), "must be \"leader\", \"follower\" or \"solo\"");
    }
    mem.role = *role == "leader" ? Role::kLeader : *role == "follower" ? Role::kFollower : Role::kSolo;
    if (Status s = integer_as(ctx, mt, p, "partner", 0, 63, mem.partner); !s) return s;
    for (std::size_t j = 0; j < m.team.members.size(); ++j) {
      const Member& other = m.team.members[j];
      const std::string q = "team.members[" + std::to_string(j) + "]";
      if (other.id == mem.id) return Error{where(ctx, mt.get("id"), join(p, "id")) + "id " + std::to_string(mem.id) + " is also " + q + "'s"};
      if (other.mac == mem.mac) return Error{where(ctx, &macn, join(p, "mac")) + "MAC " + *mac_text + " is also " + q + "'s"};
    }
    (void)m.team.members.push_back(mem);  // fits: at most kMaxTeam entries, checked above
    nodes.push_back(&node);
  }
  // Roles and pairs against the strategy: PM pairs each leader with one follower (both name the
  // other as partner); RAND robots are solo. First each member on its own, then mutuality.
  for (std::size_t i = 0; i < m.team.members.size(); ++i) {
    const Member& mem = m.team.members[i];
    const std::string p = "team.members[" + std::to_string(i) + "]";
    const toml::table& mt = *nodes[i]->as_table();
    const toml::node* pn = mt.get("partner");
    if (m.strategy == Strategy::kRand) {
      if (mem.role != Role::kSolo) return bad(ctx, *mt.get("role"), join(p, "role"), "must be \"solo\" with strategy \"rand\"");
      if (pn != nullptr) return bad(ctx, *pn, join(p, "partner"), "a solo robot has no partner");
      continue;
    }
    if (m.strategy == Strategy::kRm) {
      // RM: each follower names its leader; leaders name no one (check() counts the groups).
      if (mem.role == Role::kSolo) return bad(ctx, *mt.get("role"), join(p, "role"), "must be \"leader\" or \"follower\" with strategy \"rm\"");
      if (mem.role == Role::kLeader) {
        if (pn != nullptr) return bad(ctx, *pn, join(p, "partner"), "an RM leader has no partner (its followers name it)");
        continue;
      }
      if (pn == nullptr) return missing(ctx, join(p, "partner"), "with strategy \"rm\" every follower names its leader");
      const Member* leader = m.team.find(mem.partner);
      if (leader == nullptr || leader->role != Role::kLeader)
        return bad(ctx, *pn, join(p, "partner"), "an RM follower's partner must be the id of a leader");
      continue;
    }
    if (mem.role == Role::kSolo) return bad(ctx, *mt.get("role"), join(p, "role"), "must be \"leader\" or \"follower\" with strategy \"pm\"");
    if (pn == nullptr) return missing(ctx, join(p, "partner"), "with strategy \"pm\" every leader names its follower and every follower its leader");
    const Member* partner = m.team.find(mem.partner);
    if (partner == nullptr) return bad(ctx, *pn, join(p, "partner"), "not the id of a team member");
    const Role want = mem.role == Role::kLeader ? Role::kFollower : Role::kLeader;
    if (partner->role != want) {
      return Error{where(ctx, pn, join(p, "partner")) + "a " + role_name(mem.role) + "'s partner must be a " +
                   role_name(want) + ", robot " + std::to_string(partner->id) + " is a " + role_name(partner->role)};
    }
  }
  for (std::size_t i = 0; m.strategy == Strategy::kPm && i < m.team.members.size(); ++i) {
    const Member& mem = m.team.members[i];
    const Member* partner = m.team.find(mem.partner);  // there: checked above
    if (partner->partner != mem.id) {
      return Error{where(ctx, nodes[i]->as_table()->get("partner"), "team.members[" + std::to_string(i) + "].partner") +
                   "robot " + std::to_string(partner->id) + " names robot " + std::to_string(partner->partner) +
                   " as its partner, not " + std::to_string(mem.id)};
    }
  }
  if (m.team.find(m.self) == nullptr) {
    return Error{ctx.file + ": robot.id: " + std::to_string(m.self) + " is not one of team.members"};
  }
  // RM's groups as a whole (at most 2 leaders, 1 to 5 followers each): the mission's own check,
  // so that a config this parser accepts is one Node::create takes.
  if (m.strategy == Strategy::kRm) {
    if (Status s = check(m); !s) return Error{ctx.file + ": team.members: " + s.error().message};
  }
  return Done{};
}

Status parse_radio(const Ctx& ctx, const toml::table& doc, RadioConfig& r) {
  auto rt = table_at(ctx, doc, "", "radio");
  if (!rt) return rt.error();
  if (rt.value() == nullptr) return Done{};
  const toml::table& t = *rt.value();
  if (Status s = check_keys(ctx, t, "radio", {"port", "bind", "destination", "destination_port", "multicast_interface", "device"}); !s) return s;
  if (Status s = integer_as(ctx, t, "radio", "port", 1, 65535, r.port); !s) return s;
  r.destination_port = r.port;
  if (Status s = integer_as(ctx, t, "radio", "destination_port", 1, 65535, r.destination_port); !s) return s;
  if (Status s = ipv4(ctx, t, "radio", "bind", false, r.bind_address); !s) return s;
  if (Status s = ipv4(ctx, t, "radio", "destination", false, r.destination); !s) return s;
  if (Status s = ipv4(ctx, t, "radio", "multicast_interface", true, r.multicast_interface); !s) return s;
  if (Status s = string(ctx, t, "radio", "device", true, r.device); !s) return s;
  if (!r.device.empty() && !is_interface_name(r.device)) return bad(ctx, *t.get("device"), "radio.device", "not a network interface name");
  in_addr dest{};
  (void)inet_pton(AF_INET, r.destination.c_str(), &dest);
  const bool multicast = (ntohl(dest.s_addr) >> 28) == 0xE;
  if (multicast && r.multicast_interface.empty()) {
    return missing(ctx, "radio.multicast_interface", "the local IPv4 address to join " + r.destination + " on");
  }
  if (!multicast && !r.multicast_interface.empty()) {
    return bad(ctx, *t.get("multicast_interface"), "radio.multicast_interface",
               "only for a multicast destination (224.0.0.0/4), and radio.destination is " + r.destination);
  }
  return Done{};
}

Status parse_wifi(const Ctx& ctx, const toml::table& doc, RssiConfig& w) {
  auto wt = table_at(ctx, doc, "", "wifi");
  if (!wt) return wt.error();
  if (wt.value() == nullptr) return Done{};
  const toml::table& t = *wt.value();
  if (Status s = check_keys(ctx, t, "wifi", {"rssi", "interface"}); !s) return s;
  if (const toml::node* n = t.get("rssi")) {
    const auto v = n->value<std::string>();
    constexpr std::string_view feed = "feed:";
    constexpr std::string_view need = "must be \"nl80211\" or \"feed:PORT\" (PORT 1..65535)";
    if (n->is_string() && v && *v == "nl80211") {
      w.kind = RssiKind::kNl80211;
    } else if (n->is_string() && v && v->starts_with(feed)) {
      // Digits only, 1..65535: no sign, no spaces, no trailing text.
      const std::string_view digits = std::string_view(*v).substr(feed.size());
      std::uint32_t port = 0;
      bool ok = !digits.empty() && digits.size() <= 5;
      for (char ch : digits) {
        ok = ok && ch >= '0' && ch <= '9';
        if (ok) port = port * 10 + static_cast<std::uint32_t>(ch - '0');
      }
      if (!ok || port < 1 || port > 65535) return bad(ctx, *n, "wifi.rssi", need);
      w.kind = RssiKind::kFeed;
      w.feed_port = static_cast<std::uint16_t>(port);
    } else {
      return bad(ctx, *n, "wifi.rssi", need);
    }
  }
  if (const toml::node* n = t.get("interface")) {
    if (Status s = string(ctx, t, "wifi", "interface", false, w.interface); !s) return s;
    if (!is_interface_name(w.interface)) return bad(ctx, *n, "wifi.interface", "not a network interface name");
    if (w.kind != RssiKind::kNl80211) return bad(ctx, *n, "wifi.interface", "only with wifi.rssi = \"nl80211\"");
  }
  return Done{};
}

Status parse_pose(const Ctx& ctx, const toml::table& doc, std::optional<PoseSourceConfig>& pose) {
  auto pt = table_at(ctx, doc, "", "pose");
  if (!pt) return pt.error();
  if (pt.value() == nullptr) return Done{};
  const toml::table& t = *pt.value();
  if (Status s = check_keys(ctx, t, "pose", {"bind", "port", "max_age_ms", "stamp_is_our_clock"}); !s) return s;
  PoseSourceConfig p;
  if (Status s = ipv4(ctx, t, "pose", "bind", false, p.bind_address); !s) return s;
  if (Status s = integer_as(ctx, t, "pose", "port", 1, 65535, p.port); !s) return s;
  if (Status s = integer(ctx, t, "pose", "max_age_ms", 1, 10'000, p.max_age_ms); !s) return s;
  if (Status s = boolean(ctx, t, "pose", "stamp_is_our_clock", p.stamp_is_our_clock); !s) return s;
  pose = p;
  return Done{};
}

Status parse_realtime(const Ctx& ctx, const toml::table& doc, RealtimeConfig& r) {
  auto rt = table_at(ctx, doc, "", "realtime");
  if (!rt) return rt.error();
  if (rt.value() == nullptr) return Done{};
  const toml::table& t = *rt.value();
  if (Status s = check_keys(ctx, t, "realtime", {"lock_memory", "fifo_priority", "required"}); !s) return s;
  if (Status s = boolean(ctx, t, "realtime", "lock_memory", r.lock_memory); !s) return s;
  // SCHED_FIFO's range on Linux (sched_get_priority_max is 99).
  if (Status s = integer_as(ctx, t, "realtime", "fifo_priority", 0, 99, r.fifo_priority); !s) return s;
  if (Status s = boolean(ctx, t, "realtime", "required", r.required); !s) return s;
  return Done{};
}

// Every required key the document lacks, named at once when more than one is missing: an empty
// config named only "mission" and, fixed, the next, one run at a time. One missing key keeps its
// own message (what it is for).
Status all_missing(const Ctx& ctx, const toml::table& doc) {
  static constexpr std::pair<std::string_view, std::string_view> kRequired[] = {
      {"robot", "id"}, {"robot", "map"}, {"robot", "team_key"}, {"mission", "start"}, {"team", "members"}};
  std::string names;
  int n = 0;
  for (const auto& [table, key] : kRequired) {
    const toml::table* t = doc.get_as<toml::table>(table);
    if (t != nullptr ? t->get(key) != nullptr : doc.get(table) != nullptr) continue;  // not a table: its own message
    names += (n++ > 0 ? ", " : "") + join(table, key);
  }
  if (n < 2) return Done{};
  return Error{ctx.file + ": missing required keys: " + names + " (firmware/README.md, \"Robot config\")"};
}

}  // namespace

Result<RobotConfig> parse_robot_config(std::string_view text, const std::string& path) {
  auto parsed = parse_toml(text, path);
  if (!parsed) return parsed.error();
  const toml::table& doc = parsed.value();
  const std::size_t slash = path.rfind('/');
  const Ctx ctx{path, slash == std::string::npos ? std::string() : slash == 0 ? std::string("/") : path.substr(0, slash)};
  if (Status s = check_keys(ctx, doc, "", {"robot", "mission", "team", "radio", "wifi", "pose", "realtime"}); !s) return s.error();
  if (Status s = all_missing(ctx, doc); !s) return s.error();
  RobotConfig c;
  c.path = path;
  // The mission first: the team's roles are checked against its strategy.
  if (Status s = parse_mission(ctx, doc, c.mission); !s) return s.error();
  if (Status s = parse_robot(ctx, doc, c); !s) return s.error();
  if (Status s = parse_team(ctx, doc, c.mission); !s) return s.error();
  if (Status s = parse_radio(ctx, doc, c.radio); !s) return s.error();
  if (Status s = parse_wifi(ctx, doc, c.rssi); !s) return s.error();
  if (Status s = parse_pose(ctx, doc, c.pose); !s) return s.error();
  if (Status s = parse_realtime(ctx, doc, c.realtime); !s) return s.error();
  return c;
}

Result<RobotConfig> load_robot_config(const std::string& path) {
  const auto bytes = read_file(path, kMaxRobotConfigBytes);
  if (!bytes) return Error{bytes.error().message + " (robot config file)"};
  const std::vector<std::uint8_t>& b = bytes.value();
  return parse_robot_config(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()), path);
}

}  // namespace commap::firmware
