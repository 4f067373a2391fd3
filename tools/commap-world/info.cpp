// commap-world info: size, resolution, free area, cell fractions, components and wall statistics.
#include <algorithm>
#include <array>
#include <cstdio>

#include "planning/free_space.hpp"
#include "planning/geometry.hpp"
#include "planning/wall_count.hpp"
#include "tools/commap-world/world.hpp"
#include "tools/lib/cli.hpp"

namespace commap::world {

int run_info(const Common& c, int pairs) {
  const auto loaded = load_world(c);
  if (!loaded) {
    std::fprintf(stderr, "commap-world: %s\n", loaded.error().message.c_str());
    return tools::exit_status(loaded.error());
  }
  const World* w = &loaded.value();  // stays put: make_signal's model refers to its grid
  const planning::OccupancyGrid& g = w->map.grid;
  std::size_t n_free = 0, n_occ = 0, n_unknown = 0;
  for (planning::Cell cell : g.cells()) {
    n_free += cell == planning::Cell::kFree;
    n_occ += cell == planning::Cell::kOccupied;
    n_unknown += cell == planning::Cell::kUnknown;
  }
  const double total = static_cast<double>(g.cells().size());
  const double cell_area = g.resolution() * g.resolution();
  const planning::FreeSpace fs(g);
  const planning::Geometry geo(g);
  const hal::fake::SignalParams& p = w->params;

  std::printf("environment  %s (%s)\n", w->name.c_str(), w->yaml.c_str());
  std::printf("size         %d x %d cells, %.1f m x %.1f m, resolution %.3f m, origin (%.2f, %.2f)\n", g.width(),
              g.height(), g.width_m(), g.height_m(), g.resolution(), g.origin().x, g.origin().y);
  std::printf("cells        free %.1f %%, occupied %.1f %%, unknown %.1f %%\n", 100.0 * n_free / total,
              100.0 * n_occ / total, 100.0 * n_unknown / total);
  std::printf("free area    %.1f m^2 raw, %.1f m^2 after inflation by %.2f m (the robot's free space)\n",
              n_free * cell_area, fs.free_area_m2(), fs.robot_radius());
  const double largest = fs.free_cells() > 0 ? 100.0 * fs.component_cells(0) / fs.free_cells() : 0.0;
  std::printf("components   %d connected free component%s (the largest holds %.1f %% of the free space)\n",
              fs.component_count(), fs.component_count() == 1 ? "" : "s", largest);
  std::printf("geometry     %zu merged occupied rectangles (FCL boxes)\n", geo.rects().size());
  std::printf("signal       P_d0 %g dBm at %g m, P_l %g, W_f %g dB, C %d walls, cutoff %g dBm, clamp %g dBm, "
              "noise %g dB, R_c %g m\n",
              p.p_d0_dbm, p.d0_m, p.path_loss, p.wall_factor_db, p.max_walls, p.cutoff_dbm, p.max_dbm,
              p.noise_sigma_db, p.range_m);

  const auto truth = make_signal(*w);
  if (w->realistic) {
    const auto& r = *w->realistic;
    const auto& rs = static_cast<const hal::fake::RealisticSignal&>(*truth);
    std::printf("realistic    %d wall pieces, loss lognormal median %g dB log sd %g; shadowing sd %g dB over %g m "
                "(%d features); %zu missing obstacles of %g m; seed %llu\n",
                rs.component_count(), r.wall_loss_median_db, r.wall_loss_log_sd, r.shadow_sd_db, r.shadow_length_m,
                r.shadow_features, rs.missing_centres().size(), r.missing_radius_m, static_cast<unsigned long long>(r.seed));
  }

  SplitMix64 rng(c.seed);
  std::array<int, 11> hist{};  // 0..9 walls, 10 or more
  int drawn = 0, max_walls = 0, sight = 0, linked = 0;
  double sum = 0, sum_d = 0;
  for (int k = 0; k < pairs; ++k) {
    const auto pr = sample_pair(fs, p.range_m, rng);
    if (!pr) break;
    const auto [a, b] = *pr;
    const planning::SegmentCrossing s = planning::grid_segment_crossing(g, a, b);
    ++drawn;
    sum += s.walls;
    sum_d += distance(a, b);
    max_walls = std::max(max_walls, s.walls);
    sight += s.line_of_sight;
    linked += truth->link(a, b);  // the chosen model's (the walls above are the map's count)
    ++hist[static_cast<std::size_t>(std::min(s.walls, 10))];
  }
  if (drawn == 0) {
    std::printf("walls        no pairs of free locations within %g m\n", p.range_m);
    return 0;
  }
  std::printf("walls        %d random free pairs within R_c = %g m (seed %llu, mean distance %.1f m): mean %.2f walls, "
              "max %d; line of sight %.1f %%; linked %.1f %%\n",
              drawn, p.range_m, static_cast<unsigned long long>(c.seed), sum_d / drawn, sum / drawn, max_walls,
              100.0 * sight / drawn, 100.0 * linked / drawn);
  const int peak = *std::max_element(hist.begin(), hist.end());
  for (std::size_t i = 0; i < hist.size(); ++i) {
    const int bar = peak > 0 ? (hist[i] * 50 + peak - 1) / peak : 0;
    std::printf("  %2zu%s walls %6d  %.*s\n", i, i == 10 ? "+" : " ", hist[i], bar,
                "##################################################");
  }
  return 0;
}

}  // namespace commap::world
