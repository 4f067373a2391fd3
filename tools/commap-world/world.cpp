// commap-world: loading an environment with its signal parameters, and pair sampling.
#include "tools/commap-world/world.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "planning/environments.hpp"
#include "hal/fake/signal_params.hpp"

namespace commap::world {

std::optional<World> load_world(const Common& c) {
  World w;
  w.name = c.env;
  auto yaml = planning::resolve_environment(c.env);
  if (!yaml.ok()) {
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
  for (const std::string& s : c.signal_settings) {
    auto r = hal::fake::apply_signal_setting(s, p);
    if (!r.ok()) {
      std::fprintf(stderr, "commap-world: %s\n", r.error().message.c_str());
      return std::nullopt;
    }
    p = r.value();
  }
  w.params = p;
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

std::optional<Vec2> parse_point(const std::string& text) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos) return std::nullopt;
  const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
  auto num = [](const std::string& s) -> std::optional<double> {
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  };
  const auto x = num(xs), y = num(ys);
  if (!x || !y) return std::nullopt;
  return Vec2{*x, *y};
}

}  // namespace commap::world
