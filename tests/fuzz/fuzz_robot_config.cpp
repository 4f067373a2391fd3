// libFuzzer target: the robot binary's config file (firmware/config/robot_config.hpp). Any text
// must give a config or an Error naming the file, never a crash; a config it accepts must pass
// the mission's own checks and name only sound values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "firmware/config/robot_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace commap::firmware;
  if (size > kMaxRobotConfigBytes) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // A folder in the name: relative paths resolve against it.
  const auto r = parse_robot_config(text, "/etc/commap/robot.toml");
  if (!r.ok()) {
    if (r.error().message.rfind("/etc/commap/robot.toml", 0) != 0) std::abort();
    return 0;
  }
  const RobotConfig& c = r.value();
  if (!check(c.mission)) std::abort();
  if (c.mission.team.find(c.mission.self) == nullptr) std::abort();
  if (!std::isfinite(c.mission.start.x) || !std::isfinite(c.mission.start.y) || !std::isfinite(c.mission.start.yaw))
    std::abort();
  if (c.map.empty() || c.team_key.empty()) std::abort();
  if (c.rssi.kind == RssiKind::kFeed && c.rssi.feed_port == 0) std::abort();
  if (c.radio.port == 0 || c.radio.destination_port == 0) std::abort();
  return 0;
}
