// commap-map shared pieces: environments, CSV files, bounds and wall counts, map files.
#include "tools/commap-map/map_tool.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "common/file_io.hpp"
#include "planning/environments.hpp"
#include "planning/wall_count.hpp"
#include "tools/lib/cli.hpp"

namespace commap::map_tool {

Result<Env> load_env(const std::string& name_or_path) {
  auto yaml = planning::resolve_environment(name_or_path);
  if (!yaml.ok()) {
    // Not a name and not a .yaml: bad usage. A known name whose file is missing: bad input.
    const bool known = name_or_path == "office" || name_or_path == "cluttered" || name_or_path == "willow" || name_or_path == "grass";
    return Error{"--env " + name_or_path + ": " + yaml.error().message, known ? Error::Kind::kBadInput : Error::Kind::kUsage};
  }
  auto m = planning::load_map(yaml.value());
  if (!m.ok()) return Error{"--env " + name_or_path + ": " + m.error().message};
  Env e;
  e.name = name_or_path;
  e.yaml = yaml.value();
  e.map = std::move(m).value();
  const auto& g = e.map.grid;
  e.bounds[0] = g.origin().x;
  e.bounds[1] = g.origin().y;
  e.bounds[2] = g.origin().x + g.width_m();
  e.bounds[3] = g.origin().y + g.height_m();
  return e;
}

std::optional<tools::CsvParse> read_csv(const std::string& path, tools::CsvKind kind) {
  auto bytes = read_file(path, kMaxCsvBytes);
  if (!bytes) {
    std::fprintf(stderr, "commap-map: %s\n", bytes.error().message.c_str());
    return std::nullopt;
  }
  const std::string_view text(reinterpret_cast<const char*>(bytes.value().data()), bytes.value().size());
  auto p = tools::parse_csv(text, kind);
  if (!p.ok()) {
    for (const auto& e : p.errors) std::fprintf(stderr, "commap-map: %s: %s\n", path.c_str(), e.c_str());
    if (p.error_count > p.errors.size())
      std::fprintf(stderr, "commap-map: %s: ... and %zu more errors\n", path.c_str(), p.error_count - p.errors.size());
    if (p.bad_rows == 0)  // an empty file: its one error says so
      std::fprintf(stderr, "commap-map: %s: nothing was used\n", path.c_str());
    else
      std::fprintf(stderr, "commap-map: %s: %zu bad row%s; nothing was used\n", path.c_str(), p.bad_rows, p.bad_rows == 1 ? "" : "s");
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
  if (bad > 0)
    std::fprintf(stderr, "commap-map: %s: %zu row%s outside the map; nothing was used\n", path.c_str(), bad, bad == 1 ? "" : "s");
  return bad == 0;
}

void count_walls(const Env& env, std::vector<tools::CsvRow>& rows) {
  for (auto& r : rows)
    r.pair.walls = static_cast<std::uint16_t>(std::min(planning::grid_wall_count(env.map.grid, r.pair.src, r.pair.dst), 65535));
}

std::unique_ptr<estimation::CommMap> load_cmap(const std::string& path, estimation::MapMeta& meta) {
  auto map = estimation::CommMap::create(estimation::ModelConfig{});
  if (const Status s = estimation::load_map_file(path, *map, meta); !s) {
    std::fprintf(stderr, "commap-map: %s\n", s.error().message.c_str());
    return nullptr;
  }
  return map;
}

bool output_is_an_input(const std::string& out, std::initializer_list<std::string> inputs, const Env* env, const char* flag) {
  auto in = tools::overwritten_input(out, inputs);
  if (!in && env != nullptr) in = tools::overwritten_input(out, {env->yaml, env->map.info.image_path});
  if (!in) return false;
  std::fprintf(stderr, "commap-map: %s %s: is the input file %s; refusing to overwrite it\n", flag, out.c_str(), in->c_str());
  return true;
}

void warn_if_other_env(const std::string& cmap, const estimation::MapMeta& meta, const Env& env) {
  if (meta.env.empty()) return;
  auto fitted = planning::resolve_environment(meta.env);
  bool same = fitted.ok() && same_file(fitted.value(), env.yaml);
  if (same && meta.has_bounds)
    for (int k = 0; k < 4; ++k) same = same && std::abs(meta.bounds[k] - env.bounds[k]) <= 1e-6;
  if (!same)
    std::fprintf(stderr,
                 "commap-map: warning: %s was fitted on environment '%s' [%g, %g] x [%g, %g] m, used here with '%s' "
                 "[%g, %g] x [%g, %g] m; its walls and extent may not match\n",
                 cmap.c_str(), meta.env.c_str(), meta.bounds[0], meta.bounds[2], meta.bounds[1], meta.bounds[3],
                 env.name.c_str(), env.bounds[0], env.bounds[2], env.bounds[1], env.bounds[3]);
}

void warn_far_pairs(const std::string& what, const estimation::CommMap& map, const estimation::MapMeta& meta,
                    std::span<const estimation::LocationPair> pairs) {
  if (map.inducing_count() == 0 || pairs.empty()) return;
  // The region the map knows: the box of its inducing pairs' ends (k-means centres of the
  // readings) joined with its recorded bounds, widened by two lengthscales, beyond which the
  // kernel is below e^-2 and a prediction is the prior mean with the prior's std.
  double box[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  auto grow = [&box](Vec2 p) {
    box[0] = std::min(box[0], p.x); box[1] = std::min(box[1], p.y);
    box[2] = std::max(box[2], p.x); box[3] = std::max(box[3], p.y);
  };
  for (int j = 0; j < map.inducing_count(); ++j) {
    grow(map.inducing_pair(j).src);
    grow(map.inducing_pair(j).dst);
  }
  if (meta.has_bounds) {
    grow({meta.bounds[0], meta.bounds[1]});
    grow({meta.bounds[2], meta.bounds[3]});
  }
  const double margin = 2.0 * std::max(map.hyper().lengthscale[0], map.hyper().lengthscale[1]);
  auto far = [&](Vec2 p) {
    return p.x < box[0] - margin || p.x > box[2] + margin || p.y < box[1] - margin || p.y > box[3] + margin;
  };
  std::size_t count = 0, first = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i)
    if (far(pairs[i].src) || far(pairs[i].dst)) { if (count++ == 0) first = i; }
  if (count > 0)
    std::fprintf(stderr,
                 "commap-map: warning: %s: %zu of %zu pairs (the first is pair %zu) lie more than %.1f m (two "
                 "lengthscales) outside the region the map was fitted on, [%g, %g] x [%g, %g] m: their predictions "
                 "are the prior mean\n",
                 what.c_str(), count, pairs.size(), first + 1, margin, box[0], box[2], box[1], box[3]);
}

std::unique_ptr<firmware::GridWallPieces> attach_wall_pieces(const Env& env, estimation::CommMap& map) {
  if (map.config().mean != estimation::MeanKind::kMapAware) return nullptr;
  auto pieces = std::make_unique<firmware::GridWallPieces>(env.map.grid);
  map.set_wall_pieces(pieces.get());
  return pieces;
}

std::optional<estimation::MeanKind> parse_mean(const std::string& s) {
  if (s == "constant") return estimation::MeanKind::kConstant;
  if (s == "pathloss") return estimation::MeanKind::kPathLoss;
  if (s == "map") return estimation::MeanKind::kMapAware;
  return std::nullopt;
}

int load_fitted_map(const std::string& cmap, const std::string& env_name, FittedMap& out) {
  using namespace estimation;
  out.map = load_cmap(cmap, out.meta);
  if (!out.map) return 1;
  if (!out.map->ready()) {
    std::fprintf(stderr, "commap-map: %s: the map holds no posterior (never fitted)\n", cmap.c_str());
    return 1;
  }
  const std::string use_env = env_name.empty() ? out.meta.env : env_name;
  if (!use_env.empty()) {
    auto env = load_env(use_env);
    if (!env) {
      std::fprintf(stderr, "commap-map: %s\n", env.error().message.c_str());
      return tools::exit_status(env.error());
    }
    out.env = std::move(env).value();
    warn_if_other_env(cmap, out.meta, *out.env);
    out.pieces = attach_wall_pieces(*out.env, *out.map);
  } else if (out.map->config().mean == MeanKind::kMapAware) {
    std::fprintf(stderr, "commap-map: %s uses the map-aware mean: give --env to count walls\n", cmap.c_str());
    return 2;
  }
  return 0;
}

}  // namespace commap::map_tool
