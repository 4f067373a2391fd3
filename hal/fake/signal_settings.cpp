// Command-line signal settings: the seed's keys and presets, and the realistic preset's keys.
#include "hal/fake/signal_settings.hpp"

#include <string_view>
#include <vector>

#include "hal/fake/signal_params.hpp"

namespace commap::hal::fake {
namespace {

// True when `word` is one of the keys listed in `keys` ("a, b, c").
bool listed(std::string_view keys, std::string_view word) {
  for (std::size_t at = 0; at < keys.size();) {
    std::size_t end = keys.find(", ", at);
    if (end == std::string_view::npos) end = keys.size();
    if (keys.substr(at, end - at) == word) return true;
    at = end + 2;
  }
  return false;
}

}  // namespace

Status apply_signal_settings(std::span<const std::string> settings, TrueSignalSettings& s) {
  // The seed's keys since the last preset, applied together (apply_signal_settings_together):
  // cutoff_dbm and max_dbm, tx_offset_seed and tx_offset_sigma_db are checked as a whole, not in
  // the order given. A preset replaces everything before it, so it closes a group.
  std::vector<std::string> group;
  const auto apply_group = [&]() -> Status {
    if (group.empty()) return Done{};
    auto r = apply_signal_settings_together(group, s.params);
    group.clear();
    if (!r.ok()) return r.error();
    s.params = r.value();
    return Done{};
  };
  for (const std::string& given : settings) {
    const bool bare = given.find('=') == std::string::npos;
    // A key without its value read as a preset's name said "signal.preset: must be one of ...".
    if (bare && (listed(kSignalKeys, given) || listed(kRealisticKeys, given)) && given != "preset")
      return Error{"--signal " + given + ": " + given + " is a setting, give " + given +
                   "=VALUE (presets are names: " + kTrueSignalPresetNames + ")"};
    const std::string setting = bare ? "preset=" + given : given;
    const std::string key = setting.substr(0, setting.find('='));
    std::string value = setting.substr(setting.find('=') + 1);
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
    if (key == "preset") {
      if (Status st = apply_group(); !st) return st;
      if (value == "realistic") {
        s.realistic = RealisticParams{};
        s.params = s.realistic->base;
        continue;
      }
      s.realistic.reset();
      auto r = apply_signal_setting(setting, s.params);
      if (!r.ok())
        return Error{"--signal " + given + ": signal.preset: must be one of " + kTrueSignalPresetNames + ", got '" + value + "'"};
      s.params = r.value();
      continue;
    }
    bool known = false;
    RealisticParams refined = s.realistic.value_or(RealisticParams{});
    const Status st = apply_realistic_setting(key, value, "--signal " + given, refined, &known);
    if (known) {
      if (!s.realistic)
        return Error{"--signal " + given + ": " + key + " is a key of the realistic preset: give --signal realistic first"};
      if (!st.ok()) return st;
      s.realistic = refined;
      continue;
    }
    group.push_back(given);
  }
  if (Status st = apply_group(); !st) return st;
  if (s.realistic) s.realistic->base = s.params;
  return Done{};
}

std::unique_ptr<TrueSignal> make_true_signal(const planning::OccupancyGrid& grid, const TrueSignalSettings& s) {
  if (s.realistic) return std::make_unique<RealisticSignal>(grid, *s.realistic);
  return std::make_unique<SeedSignal>(grid, s.params);
}

}  // namespace commap::hal::fake
