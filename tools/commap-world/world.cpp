// commap-world: loading an environment with its signal parameters, and pair sampling.
#include "tools/commap-world/world.hpp"

#include <cstdio>

#include "planning/environments.hpp"
#include "hal/fake/signal_params.hpp"
#include "hal/fake/signal_settings.hpp"
#include "tools/lib/cli.hpp"

namespace commap::world {

Result<World> load_world(const Common& c) {
  World w;
  w.name = c.env;
  auto yaml = planning::resolve_environment(c.env);
  if (!yaml.ok()) {
    // A name that is neither a known environment nor a .yaml is bad usage; a known one whose
    // file is missing (willow without ../shared/maps) is a missing input.
    const bool known = c.env == "willow" || c.env == "grass" || c.env == "office" || c.env == "cluttered";
    return Error{"--env: " + yaml.error().message, known ? Error::Kind::kBadInput : Error::Kind::kUsage};
  }
  w.yaml = yaml.value();
  auto map = planning::load_map(w.yaml);
  if (!map.ok()) return map.error();
  w.map = std::move(map.value());
  hal::fake::SignalParams p = hal::fake::paper_signal_params();
  if (!c.signal_file.empty()) {
    auto r = hal::fake::load_signal_params(c.signal_file, p);
    if (!r.ok()) return r.error();
    p = r.value();
  }
  // The realistic preset and its keys, and every seed's key, in order (hal/fake/signal_settings).
  hal::fake::TrueSignalSettings settings{p, std::nullopt};
  const Status st = hal::fake::apply_signal_settings(c.signal_settings, settings);
  if (!st.ok()) return Error{st.error().message, Error::Kind::kUsage};  // a bad --signal value is a bad argument
  w.params = settings.params;
  w.realistic = settings.realistic;
  return w;
}

std::optional<std::pair<Vec2, Vec2>> sample_pair(const planning::FreeSpace& fs, double range, SplitMix64& rng) {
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
  return hal::fake::make_true_signal(w.map.grid, hal::fake::TrueSignalSettings{w.params, w.realistic});
}

bool output_is_an_input(const World& w, const Common& c, const std::string& out) {
  const auto in = tools::overwritten_input(out, {w.yaml, w.map.info.image_path, c.signal_file});
  if (!in) return false;
  std::fprintf(stderr, "commap-world: -o %s: is the input file %s; refusing to overwrite it\n", out.c_str(), in->c_str());
  return true;
}

}  // namespace commap::world
