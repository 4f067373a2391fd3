// commap-world render: the map, and with --source the mean simulated signal from that source to
// every free cell as a heat map with a colour scale.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <vector>

#include "planning/free_space.hpp"
#include "tools/lib/render.hpp"
#include "hal/fake/signal_model.hpp"
#include "tools/commap-world/world.hpp"
#include "tools/lib/cli.hpp"

namespace commap::world {

int run_render(const Common& c, const std::string& source, int tx_robot, int scale, const std::string& out) {
  const auto loaded = load_world(c);
  if (!loaded) {
    std::fprintf(stderr, "commap-world: %s\n", loaded.error().message.c_str());
    return tools::exit_status(loaded.error());
  }
  const World* w = &loaded.value();  // stays put: make_signal's model refers to its grid
  if (output_is_an_input(*w, c, out)) return tools::kExitBadInput;
  const planning::OccupancyGrid& g = w->map.grid;
  if (scale <= 0) scale = std::clamp(1000 / std::max(1, std::max(g.width(), g.height())), 1, 8);
  if (tools::render_pixels(g, scale) > tools::kMaxRenderPixels) {
    std::fprintf(stderr, "commap-world: --scale %d: a %d x %d picture is more than %lld pixels; use a smaller scale\n",
                 scale, g.width() * scale, g.height() * scale, static_cast<long long>(tools::kMaxRenderPixels));
    return tools::kExitUsage;
  }
  tools::Image img(1, 1);
  if (source.empty()) {
    img = tools::render_map(g, scale);
  } else {
    const auto src = tools::parse_point(source);
    if (!src) {
      std::fprintf(stderr, "commap-world: --source: expected x,y in metres (map frame, decimal), got '%s'\n",
                   source.c_str());
      return tools::kExitUsage;
    }
    // Outside the map there is nothing to draw, and the wall count of every cell would walk the
    // whole way from the source (minutes for a source at 1e5 m): refused.
    const double x0 = g.origin().x, y0 = g.origin().y, x1 = x0 + g.width_m(), y1 = y0 + g.height_m();
    if (!(src->x >= x0 && src->x <= x1 && src->y >= y0 && src->y <= y1)) {
      std::fprintf(stderr, "commap-world: --source (%g, %g) is outside the map [%g, %g] x [%g, %g] m\n", src->x, src->y,
                   x0, x1, y0, y1);
      return tools::kExitUsage;
    }
    const planning::FreeSpace fs(g);
    if (!fs.is_free(*src)) {
      // in_bounds can still fail on the map's far edge (x == x1 is the next cell).
      const bool inside = g.in_bounds(g.cell_of(*src));
      const planning::Cell cell = inside ? g.at(g.cell_of(*src)) : planning::Cell::kUnknown;
      const char* why = !inside                             ? "on the map's edge"
                        : cell == planning::Cell::kOccupied ? "in an occupied cell"
                        : cell == planning::Cell::kUnknown  ? "in an unknown cell"
                                                            : "closer than the robot's radius to an obstacle";
      std::fprintf(stderr,
                   "commap-world: warning: source (%g, %g) is not in the free space (%s); drawing the signal "
                   "anyway\n",
                   src->x, src->y, why);
    }
    const auto sw = make_signal(*w);
    std::vector<float> values(g.cells().size(), NAN);
    double best = w->params.cutoff_dbm;
    for (int row = 0; row < g.height(); ++row)
      for (int col = 0; col < g.width(); ++col) {
        if (!g.is_free({col, row})) continue;
        const double v = sw->mean_dbm(*src, g.centre_of({col, row}), tx_robot);
        values[g.index({col, row})] = static_cast<float>(v);
        best = std::max(best, v);
      }
    tools::HeatStyle style;
    style.lo = w->params.cutoff_dbm;
    style.hi = std::min(w->params.max_dbm, std::ceil(best / 10.0) * 10.0);
    if (style.hi <= style.lo) style.hi = style.lo + 10.0;
    style.scale = scale;
    // The font has capitals only (and d, m for units): the name is written in capitals.
    std::string name = w->name;
    for (char& ch : name) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    char title[300];
    if (w->realistic) {
      std::snprintf(title, sizeof title, "%s: REALISTIC MEAN SIGNAL FROM (%.1f, %.1f)  P_L %g  SHADOWING %g dB", name.c_str(),
                    src->x, src->y, w->params.path_loss, w->realistic->shadow_sd_db);
    } else {
      std::snprintf(title, sizeof title, "%s: MEAN SIGNAL FROM (%.1f, %.1f)  P_L %g  W_F %g dB", name.c_str(), src->x, src->y,
                    w->params.path_loss, w->params.wall_factor_db);
    }
    style.title = title;
    img = tools::render_heat_map(g, values, style);
    const tools::Pixel px = tools::pixel_of(g, *src, scale);
    const tools::Pixel at = tools::heat_map_offset(style);
    tools::draw_marker(img, px.x + at.x, px.y + at.y, 6);
  }
  if (auto s = tools::write_png(img, out); !s.ok()) {
    std::fprintf(stderr, "commap-world: %s\n", s.error().message.c_str());
    return tools::kExitBadInput;
  }
  std::fprintf(tools::report_stream({out}), "wrote %s (%d x %d pixels)\n", out.c_str(), img.width(), img.height());
  return 0;
}

}  // namespace commap::world
