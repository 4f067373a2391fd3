// Command-line signal settings: the seed's keys and presets, and the realistic preset's keys.
#include "hal/fake/signal_settings.hpp"

#include "hal/fake/signal_params.hpp"

namespace commap::hal::fake {

Status apply_signal_settings(std::span<const std::string> settings, TrueSignalSettings& s) {
  for (const std::string& given : settings) {
    const std::string setting = given.find('=') == std::string::npos ? "preset=" + given : given;
    const std::string key = setting.substr(0, setting.find('='));
    std::string value = setting.substr(setting.find('=') + 1);
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
    if (key == "preset" && value == "realistic") {
      s.realistic = RealisticParams{};
      s.params = s.realistic->base;
      continue;
    }
    if (key == "preset") s.realistic.reset();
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
    auto r = apply_signal_setting(setting, s.params);
    if (!r.ok() && key == "preset")
      return Error{"--signal " + given + ": signal.preset: must be one of " + kTrueSignalPresetNames + ", got '" + value + "'"};
    if (!r.ok()) return Error{r.error().message};
    s.params = r.value();
  }
  if (s.realistic) s.realistic->base = s.params;
  return Done{};
}

std::unique_ptr<TrueSignal> make_true_signal(const planning::OccupancyGrid& grid, const TrueSignalSettings& s) {
  if (s.realistic) return std::make_unique<RealisticSignal>(grid, *s.realistic);
  return std::make_unique<SeedSignal>(grid, s.params);
}

}  // namespace commap::hal::fake
