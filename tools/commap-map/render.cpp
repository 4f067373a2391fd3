// commap-map render: heat maps of the predicted mean and standard deviation from one source to
// every free cell (the seed paper's Figs. 5 and 7), stacked in one PNG, drawn with planning's
// renderer.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "common/file_io.hpp"
#include "tools/lib/render.hpp"
#include "planning/wall_count.hpp"
#include "tools/commap-map/map_tool.hpp"
#include "tools/lib/cli.hpp"

namespace commap::map_tool {

int run_render(const std::string& cmap, const std::string& env_name, const std::string& source, int scale,
               const std::string& out, const std::string& values) {
  using namespace estimation;
  using namespace commap::tools;
  MapMeta meta;
  auto map = load_cmap(cmap, meta);
  if (!map) return 1;
  if (!map->ready()) { std::fprintf(stderr, "commap-map: %s: the map holds no posterior (never fitted)\n", cmap.c_str()); return 1; }
  const auto src = tools::parse_point(source);
  if (!src) { std::fprintf(stderr, "commap-map: --source: expected x,y in metres (decimal), got '%s'\n", source.c_str()); return 2; }
  const auto loaded = load_env(env_name);
  if (!loaded) {
    std::fprintf(stderr, "commap-map: %s\n", loaded.error().message.c_str());
    return tools::exit_status(loaded.error());
  }
  const Env* env = &loaded.value();
  if (output_is_an_input(out, {cmap}, env)) return tools::kExitBadInput;
  // --values onto -o: both would be written, the PNG over the CSV, also when one is a link to
  // the other's file before that file exists (same_output).
  if (!values.empty() && one_destination(values, out)) {
    std::fprintf(stderr, "commap-map: --values %s: is also -o; give two files\n", values.c_str());
    return tools::kExitUsage;
  }
  if (!values.empty() && output_is_an_input(values, {cmap}, env, "--values")) return tools::kExitBadInput;
  warn_if_other_env(cmap, meta, *env);
  // Destroyed before the map, which keeps the pointer but never reads it once predictions end.
  const auto pieces = attach_wall_pieces(*env, *map);
  const auto& g = env->map.grid;
  if (src->x < env->bounds[0] || src->x > env->bounds[2] || src->y < env->bounds[1] || src->y > env->bounds[3]) {
    std::fprintf(stderr, "commap-map: --source (%g, %g) is outside the map [%g, %g] x [%g, %g]\n", src->x, src->y,
                 env->bounds[0], env->bounds[2], env->bounds[1], env->bounds[3]);
    return 2;
  }
  if (scale <= 0) scale = std::clamp(1000 / std::max(1, std::max(g.width(), g.height())), 1, 8);
  if (tools::render_pixels(g, scale, 2) > tools::kMaxRenderPixels) {  // mean above std
    std::fprintf(stderr, "commap-map: --scale %d: two %d x %d maps are more than %lld pixels; use a smaller scale\n",
                 scale, g.width() * scale, g.height() * scale, static_cast<long long>(tools::kMaxRenderPixels));
    return 2;
  }
  std::vector<LocationPair> q;
  std::vector<std::size_t> cell;
  for (int row = 0; row < g.height(); ++row)
    for (int col = 0; col < g.width(); ++col) {
      if (!g.is_free({col, row})) continue;
      const Vec2 c = g.centre_of({col, row});
      q.push_back({*src, c, static_cast<std::uint16_t>(std::min(planning::grid_wall_count(g, *src, c), 65535))});
      cell.push_back(g.index({col, row}));
    }
  std::vector<double> mean(q.size()), var(q.size());
  map->predict(q, mean, var);
  std::vector<float> mv(g.cells().size(), NAN), sv(g.cells().size(), NAN);
  double hi_mean = -93.0, hi_std = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    mv[cell[i]] = static_cast<float>(mean[i]);
    sv[cell[i]] = static_cast<float>(std::sqrt(var[i]));
    hi_mean = std::max(hi_mean, mean[i]);
    hi_std = std::max(hi_std, std::sqrt(var[i]));
  }
  std::string values_csv;
  if (!values.empty()) {
    // The numbers behind the picture, for checks that compare other renderings of the map
    // (the ROS OccupancyGrid) cell by cell.
    std::string csv = "col,row,x,y,walls,mean_dbm,std_db\n";
    char line[200];
    for (std::size_t i = 0; i < q.size(); ++i) {
      const std::size_t col = cell[i] % static_cast<std::size_t>(g.width()), row = cell[i] / static_cast<std::size_t>(g.width());
      std::snprintf(line, sizeof line, "%zu,%zu,%.17g,%.17g,%u,%.17g,%.17g\n", col, row, q[i].dst.x, q[i].dst.y,
                    static_cast<unsigned>(q[i].walls), mean[i], std::sqrt(var[i]));
      csv += line;
    }
    values_csv = std::move(csv);
  }
  tools::HeatStyle ms;
  ms.lo = -93.0;
  ms.hi = std::max(ms.lo + 10.0, std::ceil(hi_mean / 10.0) * 10.0);
  ms.scale = scale;
  ms.below_label = "BELOW -93";
  char title[200];
  std::snprintf(title, sizeof title, "PREDICTED MEAN FROM (%.1f, %.1f)", src->x, src->y);
  ms.title = title;
  tools::HeatStyle ss;
  ss.lo = 0.0;
  ss.hi = std::max(1.0, std::ceil(hi_std));
  ss.tick_step = ss.hi > 10.0 ? 2.0 : 1.0;
  ss.unit = "dB";
  ss.scale = scale;
  ss.below_label = "";
  std::snprintf(title, sizeof title, "PREDICTIVE STD FROM (%.1f, %.1f)", src->x, src->y);
  ss.title = title;
  tools::Image a = tools::render_heat_map(g, mv, ms);
  tools::Image b = tools::render_heat_map(g, sv, ss);
  const tools::Pixel px = tools::pixel_of(g, *src, scale);
  const tools::Pixel oa = tools::heat_map_offset(ms), ob = tools::heat_map_offset(ss);
  tools::draw_marker(a, px.x + oa.x, px.y + oa.y, 6);
  tools::draw_marker(b, px.x + ob.x, px.y + ob.y, 6);
  tools::Image img(std::max(a.width(), b.width()), a.height() + b.height());
  for (int y = 0; y < a.height(); ++y) for (int x = 0; x < a.width(); ++x) img.set(x, y, a.at(x, y));
  for (int y = 0; y < b.height(); ++y) for (int x = 0; x < b.width(); ++x) img.set(x, a.height() + y, b.at(x, y));
  // Both files are encoded and written under temporary names before either replaces its
  // target: the values CSV was renamed into place first, and a full disk then failed the PNG,
  // new values beside the old picture.
  auto png = tools::encode_png(img);
  if (!png.ok()) {
    std::fprintf(stderr, "commap-map: %s: %s\n", out.c_str(), png.error().message.c_str());
    return 1;
  }
  AtomicFile vf, pf;
  const auto written = [](AtomicFile& f, const std::string& path, std::span<const std::uint8_t> bytes) -> Status {
    if (Status st = f.open(path); !st.ok()) return st;
    if (!f.write(bytes) || std::fflush(f.stream()) != 0 || std::ferror(f.stream()) != 0)
      return Error{path + ": write failed (" + errno_text(errno ? errno : EIO) + "); the file was left as it was"};
    return Done{};
  };
  if (!values.empty()) {
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(values_csv.data());
    if (Status st = written(vf, values, {bytes, values_csv.size()}); !st.ok()) {
      std::fprintf(stderr, "commap-map: --values %s; -o %s was not written either\n", st.error().message.c_str(), out.c_str());
      return 1;
    }
  }
  if (Status st = written(pf, out, png.value()); !st.ok()) {
    std::fprintf(stderr, "commap-map: cannot write: %s%s\n", st.error().message.c_str(),
                 values.empty() ? "" : (" (--values " + values + " was not written either)").c_str());
    return 1;
  }
  if (!values.empty())
    if (Status st = vf.commit(); !st.ok()) {
      std::fprintf(stderr, "commap-map: --values %s; -o %s was not written either\n", st.error().message.c_str(), out.c_str());
      return 1;
    }
  if (Status st = pf.commit(); !st.ok()) {
    std::fprintf(stderr, "commap-map: cannot write: %s\n", st.error().message.c_str());
    return 1;
  }
  std::fprintf(tools::report_stream({out, values}), "wrote %s (%d x %d pixels, %zu cells)%s%s\n", out.c_str(), img.width(),
               img.height(), q.size(), values.empty() ? "" : " and its values ", values.c_str());
  return 0;
}

}  // namespace commap::map_tool
