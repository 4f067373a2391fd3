// commap-sim's outputs: CSV, JSON and the pictures.
#include "tools/commap-sim/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/file_io.hpp"
#include "planning/wall_count.hpp"
#include "tools/lib/json.hpp"

namespace commap::sim {

std::string format_metrics_csv(std::span<const MetricsRow> rows) {
  std::string out = std::string(kMetricsHeader) + "\n";
  char line[256];
  // rmse_link_db and brier are empty where undefined (no test pair with a link).
  for (const MetricsRow& r : rows) {
    char link[32] = "", brier[32] = "";
    if (std::isfinite(r.rmse_link_db)) std::snprintf(link, sizeof link, "%.4f", r.rmse_link_db);
    if (std::isfinite(r.brier)) std::snprintf(brier, sizeof brier, "%.5f", r.brier);
    std::snprintf(line, sizeof line, "%.1f,%.4f,%.4f,%.4f,%zu,%.3f,%.6f,%s,%s\n", r.t_s, r.rmse_db, r.mean_std_db, r.cover95,
                  r.readings, r.distance_m, r.fit_s, link, brier);
    out += line;
  }
  return out;
}

std::string json_string(const std::string& s) { return tools::dump(tools::Json(s), -1); }

namespace {

using tools::Json;
using tools::rounded;

Json counters_json(const firmware::NodeCounters& c) {
  return Json{{"polls_sent", c.polls_sent},
              {"replies_sent", c.replies_sent},
              {"readings_taken", c.readings_taken},
              {"readings_discarded", c.readings_discarded},
              {"readings_relayed_in", c.readings_relayed_in},
              {"readings_duplicate", c.readings_duplicate},
              {"readings_full", c.readings_full},
              {"censored_taken", c.censored_taken},
              {"censored_relayed_in", c.censored_relayed_in},
              {"censored_discarded", c.censored_discarded},
              {"censored_unplaced", c.censored_unplaced},
              {"replies_lost", c.replies_lost},
              {"plans", c.plans},
              {"destinations", c.destinations},
              {"configurations", c.configurations},
              {"replans_connected", c.replans_connected},
              {"backups_taken", c.backups_taken},
              {"deadlines_missed", c.deadlines_missed},
              {"directives_sent", c.directives_sent},
              {"directives_acked", c.directives_acked},
              {"directives_resent", c.directives_resent},
              {"directives_given_up", c.directives_given_up},
              {"acks_late", c.acks_late},
              {"directives_stale", c.directives_stale},
              {"probes_sent", c.probes_sent},
              {"acks_repeated", c.acks_repeated},
              {"partner_searches", c.partner_searches},
              {"backup_holds", c.backup_holds},
              {"leader_silences", c.leader_silences},
              {"follower_silences", c.follower_silences},
              {"safety_stops", c.safety_stops},
              {"jobs", c.jobs},
              {"datagrams_rejected", c.datagrams_rejected},
              {"send_failures", c.send_failures}};
}

// Six significant digits, as the settings were always written (a typed value, not its noise).
double six_digits(double v) {
  if (!std::isfinite(v) || v == 0.0) return v;
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return std::strtod(b, nullptr);
}

}  // namespace

std::string format_trajectories_csv(const std::vector<std::vector<Vec2>>& points,
                                    const std::vector<std::vector<double>>& headings, double period_s) {
  std::string out = std::string(kTrajectoriesHeader) + "\n";
  std::size_t longest = 0;
  for (const auto& p : points) longest = std::max(longest, p.size());
  char line[160];
  for (std::size_t k = 0; k < longest; ++k)
    for (std::size_t r = 0; r < points.size(); ++r) {
      if (k >= points[r].size()) continue;
      const double yaw = r < headings.size() && k < headings[r].size() ? headings[r][k] : 0.0;
      std::snprintf(line, sizeof line, "%.3f,%zu,%.4f,%.4f,%.5f\n", static_cast<double>(k) * period_s, r, points[r][k].x,
                    points[r][k].y, yaw);
      out += line;
    }
  return out;
}

std::string format_summary_json(const RunSummary& s) {
  const SimOptions& op = s.options;
  Json kills = Json::array();
  for (const auto& k : op.kills) kills.push_back(Json{{"robot", k.robot}, {"minute", six_digits(k.minute)}});
  Json settings = {{"env", op.env},
                   {"env_yaml", s.env_yaml},
                   {"robots", op.robots},
                   {"strategy", strategy_name(op.strategy)},
                   {"minutes", six_digits(op.minutes)},
                   {"seed", op.seed},
                   {"signal", op.signal_settings},
                   {"signal_file", op.signal_file},
                   {"loss", six_digits(op.loss)},
                   {"kill", kills},
                   {"pose_noise_m", six_digits(op.pose_noise_m)},
                   {"out", op.out_dir},
                   {"fit_evaluations", op.fit_evaluations},
                   {"first_fit_evaluations", op.first_fit_evaluations},
                   {"mean", estimation::to_string(op.mean)}};
  // Non-finite values (rmse_link_db and brier with no linked test pair) are written as null.
  Json final_ = {{"t_s", rounded(s.mission_s, 1)},
                 {"rmse_db", rounded(s.final_eval.rmse_db, 4)},
                 {"rmse_link_db", rounded(s.final_eval.rmse_link_db, 4)},
                 {"mean_std_db", rounded(s.final_eval.mean_std_db, 4)},
                 {"cover95", rounded(s.final_eval.cover95, 4)},
                 {"brier", rounded(s.final_eval.brier, 4)},
                 {"readings", static_cast<std::uint64_t>(s.final_readings)},
                 {"distance_m", rounded(s.mean_distance_m, 3)}};
  Json robots = Json::array();
  for (const RobotSummary& r : s.robots) {
    Json one = {{"id", r.id},
                {"role", r.role},
                {"mode", r.mode},
                {"distance_m", rounded(r.distance_m, 3)},
                {"readings", static_cast<std::uint64_t>(r.readings)},
                {"killed", r.killed}};
    if (r.killed) one["killed_at_min"] = six_digits(r.killed_at_min);
    one["jobs"] = r.jobs;
    one["jobs_modelled_s"] = rounded(r.jobs_modelled_s, 4);
    one["jobs_wall_s"] = rounded(r.jobs_wall_s, 4);
    one["off_free_space_s"] = rounded(r.off_free_space_s, 2);
    one["time"] = Json{{"driving_s", rounded(r.time.driving_s, 1)},
                       {"planning_s", rounded(r.time.planning_s, 1)},
                       {"waiting_partner_s", rounded(r.time.waiting_partner_s, 1)},
                       {"at_backup_s", rounded(r.time.at_backup_s, 1)},
                       {"safety_s", rounded(r.time.safety_s, 1)},
                       {"no_pose_s", rounded(r.time.no_pose_s, 1)}};
    one["counters"] = counters_json(r.counters);
    robots.push_back(std::move(one));
  }
  Json top = {{"settings", std::move(settings)},
              {"final", std::move(final_)},
              {"robots", std::move(robots)},
              {"medium", Json{{"transmissions", s.medium.transmissions},
                              {"queued", s.medium.queued},
                              {"no_link", s.medium.no_link},
                              {"lost", s.medium.lost},
                              {"queue_full", s.medium.queue_full}}},
              {"planning_jobs", s.jobs},
              {"team_map_fits", s.team_fits},
              {"team_map_fit_wall_s", rounded(s.team_fit_wall_s, 4)},
              {"last_fit_wall_s", rounded(s.last_fit_wall_s, 4)},
              {"steps", s.steps},
              {"wall_s", rounded(s.wall_s, 3)},
              {"speedup", rounded(s.wall_s > 0.0 ? s.mission_s / s.wall_s : 0.0, 2)}};
  return tools::dump(top) + "\n";
}

namespace {

// file_io's messages name the file already; say it once.
std::string write_error(const std::string& path, const std::string& message) {
  return message.find(path) != std::string::npos ? message : path + ": cannot write: " + message;
}

}  // namespace

tools::Rgb robot_colour(int i) {
  // Tableau's ten: distinct on the viridis heat map and on white.
  static constexpr tools::Rgb kColours[] = {{228, 26, 28},  {255, 127, 0},  {247, 129, 191}, {166, 86, 40},
                                            {152, 78, 163}, {0, 0, 0},      {255, 255, 51},  {77, 175, 74},
                                            {55, 126, 184}, {153, 153, 153}};
  return kColours[static_cast<std::size_t>(i) % (sizeof kColours / sizeof kColours[0])];
}

namespace {

void draw_line(tools::Image& img, int x0, int y0, int x1, int y1, tools::Rgb c, int thick = 1) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (int guard = 0; guard < 1 << 22; ++guard) {
    img.fill_rect(x0 - thick / 2, y0 - thick / 2, x0 - thick / 2 + thick, y0 - thick / 2 + thick, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) { err += dy; x0 += sx; }
    if (e2 <= dx) { err += dx; y0 += sy; }
  }
}

// A round step for an axis spanning `range` with about `ticks` ticks: 1, 2 or 5 times 10^k.
double nice_step(double range, int ticks) {
  const double raw = std::max(range, 1e-9) / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

// Each robot's trajectory in its colour, its start a filled square; `off` is the map's top-left pixel.
void draw_trajectories(tools::Image& img, const planning::OccupancyGrid& g, int scale, tools::Pixel off,
                       std::span<const std::vector<Vec2>> trajectories) {
  for (std::size_t r = 0; r < trajectories.size(); ++r) {
    const auto& tr = trajectories[r];
    const tools::Rgb c = robot_colour(static_cast<int>(r));
    for (std::size_t i = 1; i < tr.size(); ++i) {
      const tools::Pixel a = tools::pixel_of(g, tr[i - 1], scale), b = tools::pixel_of(g, tr[i], scale);
      draw_line(img, a.x + off.x, a.y + off.y, b.x + off.x, b.y + off.y, c, 2);
    }
    if (!tr.empty()) {
      const tools::Pixel s = tools::pixel_of(g, tr.front(), scale);
      img.fill_rect(s.x + off.x - 3, s.y + off.y - 3, s.x + off.x + 4, s.y + off.y + 4, c);
    }
  }
}

int map_scale(const planning::OccupancyGrid& g) { return std::clamp(1000 / std::max(1, std::max(g.width(), g.height())), 1, 8); }

Status write_png_atomic(const tools::Image& img, const std::string& path) {
  auto bytes = tools::encode_png(img);
  if (!bytes.ok()) return Error{path + ": " + bytes.error().message};
  const Status st = write_file_atomic(path, bytes.value());
  if (!st) return Error{write_error(path, st.error().message)};
  return Done{};
}

}  // namespace

Status write_metrics_png(const std::string& path, std::span<const MetricsRow> rows) {
  constexpr int W = 900, H = 520, L = 80, R = 30, T = 50, B = 70;
  tools::Image img(W, H);
  const tools::Rgb axis{60, 60, 60}, grid{225, 225, 225}, rmse{200, 30, 30}, sd{30, 90, 200};
  double tmax = 60.0, ymax = 1.0;
  for (const MetricsRow& r : rows) {
    tmax = std::max(tmax, r.t_s);
    if (std::isfinite(r.rmse_db)) ymax = std::max(ymax, r.rmse_db);
    if (std::isfinite(r.mean_std_db)) ymax = std::max(ymax, r.mean_std_db);
  }
  const double ystep = nice_step(ymax, 6);
  ymax = std::ceil(ymax / ystep) * ystep;
  const double tmin_max = tmax / 60.0;
  const double xstep = nice_step(tmin_max, 8);
  const double xmax = std::ceil(tmin_max / xstep) * xstep;
  auto px = [&](double t_s) { return L + static_cast<int>(std::lround((t_s / 60.0) / xmax * (W - L - R))); };
  auto py = [&](double v) { return H - B - static_cast<int>(std::lround(v / ymax * (H - T - B))); };
  char label[64];
  for (double v = 0.0; v <= ymax + 1e-9; v += ystep) {
    draw_line(img, L, py(v), W - R, py(v), grid);
    std::snprintf(label, sizeof label, "%g", v);
    img.draw_text(L - 8 - tools::Image::text_width(label, 2), py(v) - 7, label, axis, 2);
  }
  for (double m = 0.0; m <= xmax + 1e-9; m += xstep) {
    draw_line(img, px(m * 60.0), T, px(m * 60.0), H - B, grid);
    std::snprintf(label, sizeof label, "%g", m);
    img.draw_text(px(m * 60.0) - tools::Image::text_width(label, 2) / 2, H - B + 10, label, axis, 2);
  }
  draw_line(img, L, T, L, H - B, axis, 2);
  draw_line(img, L, H - B, W - R, H - B, axis, 2);
  img.draw_text(W / 2 - tools::Image::text_width("MISSION TIME (MIN)", 2) / 2, H - 30, "MISSION TIME (MIN)", axis, 2);
  img.draw_text(L, 12, "MERGED MAP ON THE TEST PAIRS (dB):", axis, 2);
  const int lx = L + tools::Image::text_width("MERGED MAP ON THE TEST PAIRS (dB): ", 2);
  img.fill_rect(lx, 16, lx + 20, 22, rmse);
  img.draw_text(lx + 26, 12, "RMSE", rmse, 2);
  const int lx2 = lx + 40 + tools::Image::text_width("RMSE", 2);
  img.fill_rect(lx2, 16, lx2 + 20, 22, sd);
  img.draw_text(lx2 + 26, 12, "MEAN STD", sd, 2);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const MetricsRow &a = rows[i - 1], &b = rows[i];
    if (std::isfinite(a.rmse_db) && std::isfinite(b.rmse_db))
      draw_line(img, px(a.t_s), py(a.rmse_db), px(b.t_s), py(b.rmse_db), rmse, 3);
    if (std::isfinite(a.mean_std_db) && std::isfinite(b.mean_std_db))
      draw_line(img, px(a.t_s), py(a.mean_std_db), px(b.t_s), py(b.mean_std_db), sd, 3);
  }
  for (const MetricsRow& r : rows) {
    if (std::isfinite(r.rmse_db)) img.fill_rect(px(r.t_s) - 3, py(r.rmse_db) - 3, px(r.t_s) + 4, py(r.rmse_db) + 4, rmse);
    if (std::isfinite(r.mean_std_db))
      img.fill_rect(px(r.t_s) - 3, py(r.mean_std_db) - 3, px(r.t_s) + 4, py(r.mean_std_db) + 4, sd);
  }
  return write_png_atomic(img, path);
}

Status write_map_png(const std::string& path, const SimWorld& world, const estimation::CommMap& map,
                     Vec2 source, std::span<const std::vector<Vec2>> trajectories) {
  const auto& g = world.grid();
  const int scale = map_scale(g);
  if (tools::render_pixels(g, scale) > tools::kMaxRenderPixels) return Error{path + ": the map is too large to draw"};
  std::vector<estimation::LocationPair> q;
  std::vector<std::size_t> cell;
  for (int row = 0; row < g.height(); ++row)
    for (int col = 0; col < g.width(); ++col) {
      if (!g.is_free({col, row})) continue;
      const Vec2 c = g.centre_of({col, row});
      q.push_back({source, c, world.walls(source, c)});
      cell.push_back(g.index({col, row}));
    }
  std::vector<double> mean(q.size()), var(q.size());
  map.predict(q, mean, var);
  std::vector<float> mv(g.cells().size(), NAN);
  double hi = -93.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    mv[cell[i]] = static_cast<float>(mean[i]);
    hi = std::max(hi, mean[i]);
  }
  tools::HeatStyle st;
  st.lo = world.params().cutoff_dbm;
  st.hi = std::max(st.lo + 10.0, std::ceil(hi / 10.0) * 10.0);
  st.scale = scale;
  char title[200];
  std::snprintf(title, sizeof title, "TEAM MAP: MEAN FROM (%.1f, %.1f), %zu READINGS", source.x, source.y,
                map.store().size());
  st.title = title;
  char below[40];
  std::snprintf(below, sizeof below, "BELOW %g", st.lo);
  st.below_label = below;
  tools::Image img = tools::render_heat_map(g, mv, st);
  const tools::Pixel off = tools::heat_map_offset(st);
  draw_trajectories(img, g, scale, off, trajectories);
  const tools::Pixel sp = tools::pixel_of(g, source, scale);
  tools::draw_marker(img, sp.x + off.x, sp.y + off.y, 6);
  return write_png_atomic(img, path);
}

Status write_trajectories_png(const std::string& path, const SimWorld& world,
                              std::span<const std::vector<Vec2>> trajectories) {
  const auto& g = world.grid();
  const int scale = map_scale(g);
  if (tools::render_pixels(g, scale) > tools::kMaxRenderPixels) return Error{path + ": the map is too large to draw"};
  tools::Image img = tools::render_map(g, scale);
  draw_trajectories(img, g, scale, {0, 0}, trajectories);
  return write_png_atomic(img, path);
}

}  // namespace commap::sim
