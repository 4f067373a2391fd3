// commap-sim's outputs: CSV, JSON and the pictures.
#include "tools/commap-sim/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/file_io.hpp"
#include "planning/wall_count.hpp"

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

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"') o += "\\\"";
    else if (c == '\\') o += "\\\\";
    else if (c == '\n') o += "\\n";
    else if (c == '\t') o += "\\t";
    else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else o += ch;
  }
  return o + "\"";
}

namespace {

// A number as JSON (non-finite values have no JSON spelling: null).
// decimals < 0: six significant digits.
std::string num(double v, int decimals = -1) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  if (decimals < 0) std::snprintf(b, sizeof b, "%.6g", v);
  else std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}
std::string num(std::uint64_t v) { return std::to_string(v); }

// Appends `"key": value` entries with commas and indentation.
class Obj {
 public:
  Obj(std::string& out, int indent) : out_(out), indent_(indent) { out_ += "{"; }
  void raw(const char* key, const std::string& value) {
    out_ += first_ ? "\n" : ",\n";
    first_ = false;
    out_.append(static_cast<std::size_t>(indent_ + 2), ' ');
    out_ += json_string(key) + ": " + value;
  }
  void close() {
    out_ += "\n";
    out_.append(static_cast<std::size_t>(indent_), ' ');
    out_ += "}";
  }

 private:
  std::string& out_;
  int indent_;
  bool first_ = true;
};

std::string counters_json(const firmware::NodeCounters& c, int indent) {
  std::string s;
  Obj o(s, indent);
  o.raw("polls_sent", num(c.polls_sent));
  o.raw("replies_sent", num(c.replies_sent));
  o.raw("readings_taken", num(c.readings_taken));
  o.raw("readings_discarded", num(c.readings_discarded));
  o.raw("readings_relayed_in", num(c.readings_relayed_in));
  o.raw("readings_duplicate", num(c.readings_duplicate));
  o.raw("readings_full", num(c.readings_full));
  o.raw("censored_taken", num(c.censored_taken));
  o.raw("censored_relayed_in", num(c.censored_relayed_in));
  o.raw("censored_discarded", num(c.censored_discarded));
  o.raw("censored_unplaced", num(c.censored_unplaced));
  o.raw("replies_lost", num(c.replies_lost));
  o.raw("plans", num(c.plans));
  o.raw("destinations", num(c.destinations));
  o.raw("configurations", num(c.configurations));
  o.raw("replans_connected", num(c.replans_connected));
  o.raw("backups_taken", num(c.backups_taken));
  o.raw("deadlines_missed", num(c.deadlines_missed));
  o.raw("directives_sent", num(c.directives_sent));
  o.raw("directives_acked", num(c.directives_acked));
  o.raw("directives_resent", num(c.directives_resent));
  o.raw("directives_given_up", num(c.directives_given_up));
  o.raw("acks_late", num(c.acks_late));
  o.raw("directives_stale", num(c.directives_stale));
  o.raw("partner_searches", num(c.partner_searches));
  o.raw("backup_holds", num(c.backup_holds));
  o.raw("leader_silences", num(c.leader_silences));
  o.raw("follower_silences", num(c.follower_silences));
  o.raw("safety_stops", num(c.safety_stops));
  o.raw("jobs", num(c.jobs));
  o.raw("datagrams_rejected", num(c.datagrams_rejected));
  o.raw("send_failures", num(c.send_failures));
  o.close();
  return s;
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
  std::string out;
  Obj top(out, 0);
  {
    std::string set;
    Obj o(set, 2);
    o.raw("env", json_string(op.env));
    o.raw("env_yaml", json_string(s.env_yaml));
    o.raw("robots", std::to_string(op.robots));
    o.raw("strategy", json_string(strategy_name(op.strategy)));
    o.raw("minutes", num(op.minutes));
    o.raw("seed", num(op.seed));
    std::string sig = "[";
    for (std::size_t i = 0; i < op.signal_settings.size(); ++i)
      sig += (i ? ", " : "") + json_string(op.signal_settings[i]);
    o.raw("signal", sig + "]");
    o.raw("signal_file", json_string(op.signal_file));
    o.raw("loss", num(op.loss));
    std::string kills = "[";
    for (std::size_t i = 0; i < op.kills.size(); ++i)
      kills += std::string(i ? ", " : "") + "{\"robot\": " + std::to_string(op.kills[i].robot) +
               ", \"minute\": " + num(op.kills[i].minute) + "}";
    o.raw("kill", kills + "]");
    o.raw("pose_noise_m", num(op.pose_noise_m));
    o.raw("out", json_string(op.out_dir));
    o.raw("fit_evaluations", std::to_string(op.fit_evaluations));
    o.raw("first_fit_evaluations", std::to_string(op.first_fit_evaluations));
    o.raw("mean", json_string(estimation::to_string(op.mean)));
    o.close();
    top.raw("settings", set);
  }
  {
    std::string fin;
    Obj o(fin, 2);
    o.raw("t_s", num(s.mission_s, 1));
    o.raw("rmse_db", num(s.final_eval.rmse_db, 4));
    o.raw("rmse_link_db", std::isfinite(s.final_eval.rmse_link_db) ? num(s.final_eval.rmse_link_db, 4) : "null");
    o.raw("mean_std_db", num(s.final_eval.mean_std_db, 4));
    o.raw("cover95", num(s.final_eval.cover95, 4));
    o.raw("brier", std::isfinite(s.final_eval.brier) ? num(s.final_eval.brier, 4) : "null");
    o.raw("readings", num(static_cast<std::uint64_t>(s.final_readings)));
    o.raw("distance_m", num(s.mean_distance_m, 3));
    o.close();
    top.raw("final", fin);
  }
  std::string robots = "[";
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const RobotSummary& r = s.robots[i];
    std::string one;
    Obj o(one, 4);
    o.raw("id", std::to_string(r.id));
    o.raw("role", json_string(r.role));
    o.raw("mode", json_string(r.mode));
    o.raw("distance_m", num(r.distance_m, 3));
    o.raw("readings", num(static_cast<std::uint64_t>(r.readings)));
    o.raw("killed", r.killed ? "true" : "false");
    if (r.killed) o.raw("killed_at_min", num(r.killed_at_min));
    o.raw("jobs", num(r.jobs));
    o.raw("jobs_modelled_s", num(r.jobs_modelled_s, 4));
    o.raw("jobs_wall_s", num(r.jobs_wall_s, 4));
    o.raw("off_free_space_s", num(r.off_free_space_s, 2));
    {
      std::string ts;
      Obj t(ts, 6);
      t.raw("driving_s", num(r.time.driving_s, 1));
      t.raw("planning_s", num(r.time.planning_s, 1));
      t.raw("waiting_partner_s", num(r.time.waiting_partner_s, 1));
      t.raw("at_backup_s", num(r.time.at_backup_s, 1));
      t.raw("safety_s", num(r.time.safety_s, 1));
      t.raw("no_pose_s", num(r.time.no_pose_s, 1));
      t.close();
      o.raw("time", ts);
    }
    o.raw("counters", counters_json(r.counters, 6));
    o.close();
    robots += (i ? ",\n    " : "\n    ") + one;
  }
  robots += s.robots.empty() ? "]" : "\n  ]";
  top.raw("robots", robots);
  {
    std::string med;
    Obj o(med, 2);
    o.raw("transmissions", num(s.medium.transmissions));
    o.raw("queued", num(s.medium.queued));
    o.raw("no_link", num(s.medium.no_link));
    o.raw("lost", num(s.medium.lost));
    o.raw("queue_full", num(s.medium.queue_full));
    o.close();
    top.raw("medium", med);
  }
  top.raw("planning_jobs", num(s.jobs));
  top.raw("team_map_fits", std::to_string(s.team_fits));
  top.raw("team_map_fit_wall_s", num(s.team_fit_wall_s, 4));
  top.raw("last_fit_wall_s", num(s.last_fit_wall_s, 4));
  top.raw("steps", num(s.steps));
  top.raw("wall_s", num(s.wall_s, 3));
  top.raw("speedup", num(s.wall_s > 0.0 ? s.mission_s / s.wall_s : 0.0, 2));
  top.close();
  return out + "\n";
}

namespace {

// file_io's messages name the file already; say it once.
std::string write_error(const std::string& path, const std::string& message) {
  return message.find(path) != std::string::npos ? message : path + ": cannot write: " + message;
}

}  // namespace

std::string write_text(const std::string& path, const std::string& text) {
  const Status st = write_file_atomic(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  if (!st) return write_error(path, st.error().message);
  return "";
}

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

std::string write_png_atomic(const tools::Image& img, const std::string& path) {
  auto bytes = tools::encode_png(img);
  if (!bytes.ok()) return path + ": " + bytes.error().message;
  const Status st = write_file_atomic(path, bytes.value());
  if (!st) return write_error(path, st.error().message);
  return "";
}

}  // namespace

std::string write_metrics_png(const std::string& path, std::span<const MetricsRow> rows) {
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

std::string write_map_png(const std::string& path, const SimWorld& world, const estimation::CommMap& map,
                          Vec2 source, std::span<const std::vector<Vec2>> trajectories) {
  const auto& g = world.grid();
  const int scale = map_scale(g);
  if (tools::render_pixels(g, scale) > tools::kMaxRenderPixels) return path + ": the map is too large to draw";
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

std::string write_trajectories_png(const std::string& path, const SimWorld& world,
                                   std::span<const std::vector<Vec2>> trajectories) {
  const auto& g = world.grid();
  const int scale = map_scale(g);
  if (tools::render_pixels(g, scale) > tools::kMaxRenderPixels) return path + ": the map is too large to draw";
  tools::Image img = tools::render_map(g, scale);
  draw_trajectories(img, g, scale, {0, 0}, trajectories);
  return write_png_atomic(img, path);
}

}  // namespace commap::sim
