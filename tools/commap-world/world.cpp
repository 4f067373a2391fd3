// commap-world: loading an environment with its signal parameters, and pair sampling.
#include "tools/commap-world/world.hpp"

#include <cstdio>

#include "planning/environments.hpp"
#include "hal/fake/signal_params.hpp"
#include "tools/lib/cli.hpp"

namespace commap::world {

std::optional<World> load_world(const Common& c, int* exit_code) {
  World w;
  w.name = c.env;
  *exit_code = tools::kExitBadInput;
  auto yaml = planning::resolve_environment(c.env);
  if (!yaml.ok()) {
    // A name that is neither a known environment nor a .yaml is bad usage; a known one whose
    // file is missing (willow without ../shared/maps) is a missing input.
    const bool known = c.env == "willow" || c.env == "grass" || c.env == "office" || c.env == "cluttered";
    if (!known) *exit_code = tools::kExitUsage;
    std::fprintf(stderr, "commap-world: --env: %s\n", yaml.error().message.c_str());
    return std::nullopt;
  }
  w.yaml = yaml.value();
  auto map = planning::load_map(w.yaml);
  if (!map.ok()) {
    std::fprintf(stderr, "commap-world: %s\n", map.error().message.c_str());
    return std::nullopt;
  }
  w.map = std::move(map.value());
  hal::fake::SignalParams p = hal::fake::paper_signal_params();
  if (!c.signal_file.empty()) {
    auto r = hal::fake::load_signal_params(c.signal_file, p);
    if (!r.ok()) {
      std::fprintf(stderr, "commap-world: %s\n", r.error().message.c_str());
      return std::nullopt;
    }
    p = r.value();
  }
  // The realistic preset is chosen and refined here (its keys are not SignalParams keys); every
  // other setting goes to the seed's parser. A bare name (--signal realistic, --signal 20m) is
  // a preset. Settings apply in order, so a later preset replaces an earlier one.
  std::optional<hal::fake::RealisticParams> realistic;
  for (const std::string& given : c.signal_settings) {
    const std::string s = given.find('=') == std::string::npos ? "preset=" + given : given;
    const std::string key = s.substr(0, s.find('='));
    std::string value = s.substr(s.find('=') + 1);
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
    if (key == "preset" && value == "realistic") {
      realistic = hal::fake::RealisticParams{};
      p = realistic->base;
      continue;
    }
    if (key == "preset") realistic.reset();
    bool known = false;
    hal::fake::RealisticParams refined = realistic.value_or(hal::fake::RealisticParams{});
    const Status st = hal::fake::apply_realistic_setting(key, value, "--signal " + given, refined, &known);
    if (known) {
      if (!realistic) {
        std::fprintf(stderr, "commap-world: --signal %s: %s is a key of the realistic preset: give --signal realistic first\n",
                     given.c_str(), key.c_str());
      } else if (!st.ok()) {
        std::fprintf(stderr, "commap-world: %s\n", st.error().message.c_str());
      }
      if (!realistic || !st.ok()) {
        *exit_code = tools::kExitUsage;  // a bad --signal value is a bad argument
        return std::nullopt;
      }
      realistic = refined;
      continue;
    }
    auto r = hal::fake::apply_signal_setting(s, p);
    if (!r.ok() && key == "preset") {
      std::fprintf(stderr, "commap-world: --signal %s: signal.preset: must be one of %s, realistic, got '%s'\n", given.c_str(),
                   hal::fake::kSignalPresetNames, value.c_str());
      *exit_code = tools::kExitUsage;
      return std::nullopt;
    }
    if (!r.ok()) {
      std::fprintf(stderr, "commap-world: %s\n", r.error().message.c_str());
      *exit_code = tools::kExitUsage;  // a bad --signal value is a bad argument
      return std::nullopt;
    }
    p = r.value();
  }
  w.params = p;
  if (realistic) {
    realistic->base = p;
    w.realistic = realistic;
  }
  return w;
}

std::optional<std::pair<Vec2, Vec2>> sample_pair(const planning::FreeSpace& fs, double range, std::mt19937_64& rng) {
  if (fs.component_count() == 0) return std::nullopt;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const auto a = fs.sample(rng, 0);
    const auto b = fs.sample(rng, 0);
    if (!a || !b) return std::nullopt;
    if (distance(*a, *b) <= range) return std::pair{*a, *b};
  }
  return std::nullopt;
}

std::unique_ptr<hal::fake::TrueSignal> make_signal(const World& w) {
  if (w.realistic) return std::make_unique<hal::fake::RealisticSignal>(w.map.grid, *w.realistic);
  return std::make_unique<hal::fake::SeedSignal>(w.map.grid, w.params);
}

bool output_is_an_input(const World& w, const Common& c, const std::string& out) {
  const auto in = tools::overwritten_input(out, {w.yaml, w.map.info.image_path, c.signal_file});
  if (!in) return false;
  std::fprintf(stderr, "commap-world: -o %s: is the input file %s; refusing to overwrite it\n", out.c_str(), in->c_str());
  return true;
}

}  // namespace commap::world
