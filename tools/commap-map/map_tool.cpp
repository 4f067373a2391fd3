// commap-map shared pieces: environments, CSV files, bounds and wall counts, map files.
#include "tools/commap-map/map_tool.hpp"

#include <fstream>
#include <iterator>
#include <sstream>

#include "planning/environments.hpp"
#include "planning/wall_count.hpp"

namespace commap::map_tool {

std::optional<Env> load_env(const std::string& name_or_path) {
  auto m = planning::load_environment(name_or_path);
  if (!m.ok()) {
    std::fprintf(stderr, "commap-map: --env %s: %s\n", name_or_path.c_str(), m.error().message.c_str());
    return std::nullopt;
  }
  Env e;
  e.name = name_or_path;
  e.map = std::move(m).value();
  const auto& g = e.map.grid;
  e.bounds[0] = g.origin().x;
  e.bounds[1] = g.origin().y;
  e.bounds[2] = g.origin().x + g.width_m();
  e.bounds[3] = g.origin().y + g.height_m();
  return e;
}

std::optional<tools::CsvParse> read_csv(const std::string& path, tools::CsvKind kind) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    std::fprintf(stderr, "commap-map: %s: cannot open\n", path.c_str());
    return std::nullopt;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  auto p = tools::parse_csv(ss.str(), kind);
  if (!p.ok()) {
    for (const auto& e : p.errors) std::fprintf(stderr, "commap-map: %s: %s\n", path.c_str(), e.c_str());
    if (p.error_count > p.errors.size())
      std::fprintf(stderr, "commap-map: %s: ... and %zu more errors\n", path.c_str(), p.error_count - p.errors.size());
    std::fprintf(stderr, "commap-map: %s: %zu bad rows; nothing was used\n", path.c_str(), p.bad_rows);
    return std::nullopt;
  }
  return p;
}

bool check_bounds(const std::string& path, const std::vector<tools::CsvRow>& rows, const double b[4]) {
  std::size_t bad = 0;
  auto inside = [&](Vec2 p) { return p.x >= b[0] && p.x <= b[2] && p.y >= b[1] && p.y <= b[3]; };
  for (const auto& r : rows) {
    const bool s = inside(r.pair.src), d = inside(r.pair.dst);
    if (s && d) continue;
    if (++bad <= 20)
      std::fprintf(stderr, "commap-map: %s: line %zu: %s (%g, %g) is outside the map [%g, %g] x [%g, %g]\n", path.c_str(),
                   r.line, s ? "destination" : "source", s ? r.pair.dst.x : r.pair.src.x, s ? r.pair.dst.y : r.pair.src.y,
                   b[0], b[2], b[1], b[3]);
  }
  if (bad > 20) std::fprintf(stderr, "commap-map: %s: ... and %zu more rows outside the map\n", path.c_str(), bad - 20);
  if (bad > 0) std::fprintf(stderr, "commap-map: %s: %zu rows outside the map; nothing was used\n", path.c_str(), bad);
  return bad == 0;
}

void count_walls(const Env& env, std::vector<tools::CsvRow>& rows) {
  for (auto& r : rows)
    r.pair.walls = static_cast<std::uint16_t>(std::min(planning::grid_wall_count(env.map.grid, r.pair.src, r.pair.dst), 65535));
}

std::unique_ptr<estimation::CommMap> load_cmap(const std::string& path, estimation::MapMeta& meta) {
  auto map = estimation::CommMap::create(estimation::ModelConfig{});
  const std::string err = estimation::load_map_file(path, *map, meta);
  if (!err.empty()) {
    std::fprintf(stderr, "commap-map: %s\n", err.c_str());
    return nullptr;
  }
  return map;
}

std::optional<estimation::MeanKind> parse_mean(const std::string& s) {
  if (s == "constant") return estimation::MeanKind::kConstant;
  if (s == "pathloss") return estimation::MeanKind::kPathLoss;
  if (s == "map") return estimation::MeanKind::kMapAware;
  return std::nullopt;
}

}  // namespace commap::map_tool
