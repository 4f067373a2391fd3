// Mean-and-band line plots (plot.hpp).
#include "tools/commap-experiment/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace commap::experiment {

using tools::Image;
using tools::Rgb;

namespace {

constexpr Rgb kInk{0, 0, 0};
constexpr Rgb kGrid{225, 225, 225};

Rgb blend(Rgb under, Rgb over, double alpha) {
  auto mix = [&](std::uint8_t u, std::uint8_t o) { return static_cast<std::uint8_t>(std::lround(u * (1 - alpha) + o * alpha)); };
  return {mix(under.r, over.r), mix(under.g, over.g), mix(under.b, over.b)};
}

// A tick step of 1, 2 or 5 times a power of ten giving about `n` ticks over `span`.
double nice_step(double span, int n) {
  if (!(span > 0)) return 1.0;
  const double raw = span / n, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

std::string number(double v) {
  char buf[32];
  if (v != 0 && (std::fabs(v) < 0.01 || std::fabs(v) >= 1e5)) std::snprintf(buf, sizeof buf, "%.0e", v);
  else std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void thick_line(Image& img, int x0, int y0, int x1, int y1, Rgb c) {
  const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  for (int i = 0; i <= n; ++i) {
    const double t = n == 0 ? 0.0 : static_cast<double>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))), y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    img.fill_rect(x - 1, y - 1, x + 1, y + 1, c);
  }
}

}  // namespace

Rgb strategy_colour(const std::string& strategy, std::size_t index) {
  if (strategy == "pm") return {31, 119, 180};
  if (strategy == "rm") return {44, 160, 44};
  if (strategy == "rand") return {255, 127, 14};
  if (strategy == "graph") return {148, 103, 189};
  constexpr Rgb others[] = {{214, 39, 40}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return others[index % std::size(others)];
}

Image plot_panel(const std::vector<Curve>& curves, const PanelStyle& style) {
  Image img(style.width, style.height);
  const int ts = 2, th = 7 * ts;
  const int left = 80, right = 20, top = 28 + 2 * th, bottom = 30 + 2 * th;
  const int pw = style.width - left - right, ph = style.height - top - bottom;
  img.draw_text(left, 8, style.title, kInk, ts);

  double x_max = 0, y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const Curve& c : curves)
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      x_max = std::max(x_max, c.x[i]);
      for (double v : {c.lo[i], c.mean[i], c.hi[i]})
        if (std::isfinite(v)) {
          y_min = std::min(y_min, v);
          y_max = std::max(y_max, v);
        }
    }
  if (!(x_max > 0)) x_max = 1;
  if (!std::isfinite(y_min)) y_min = 0, y_max = 1;
  // The axis follows the mean curves; a band reaches at most twice their top, and below 0 only
  // when a mean does: one early mission's wild fit makes a band of hundreds of dB (t with 4
  // degrees of freedom), which would flatten every curve, and an RMSE or std is never negative.
  double mean_min = std::numeric_limits<double>::infinity(), mean_max = -mean_min, mean_pos_min = mean_min;
  for (const Curve& c : curves)
    for (double v : c.mean)
      if (std::isfinite(v)) {
        mean_min = std::min(mean_min, v);
        mean_max = std::max(mean_max, v);
        if (v > 0) mean_pos_min = std::min(mean_pos_min, v);
      }
  if (std::isfinite(mean_max)) {
    y_max = std::min(y_max, mean_max > 0 ? 2.0 * mean_max : mean_max);
    if (mean_min >= 0) y_min = std::max(y_min, 0.0);
  }
  // Logarithmic when the means are positive and span more than a decade (RMSE falls from tens
  // of dB to below 0.1 dB in a mission with the map-aware mean, and a constant-mean map's first
  // minute can be hundreds of dB off: a linear axis would flatten the rest).
  const bool log_y = std::isfinite(mean_pos_min) && mean_min > 0 && mean_max / mean_pos_min > 10.0;
  double y0, y1;
  if (log_y) {
    y0 = std::floor(std::log10(mean_pos_min));
    y1 = std::ceil(std::log10(y_max));
    if (y1 <= y0) y1 = y0 + 1;
  } else {
    y0 = std::min(0.0, y_min);
    y1 = y_max > y0 ? y_max * 1.05 : y0 + 1;
  }
  auto px = [&](double x) { return left + static_cast<int>(std::lround(x / x_max * pw)); };
  auto py = [&](double y) {
    double v = log_y ? std::log10(std::max(y, std::pow(10.0, y0))) : y;
    v = std::clamp(v, y0, y1);
    return top + ph - static_cast<int>(std::lround((v - y0) / (y1 - y0) * ph));
  };

  // Grid and ticks.
  const double xs = nice_step(x_max, 6);
  for (double x = 0; x <= x_max + 1e-9; x += xs) {
    img.fill_rect(px(x), top, px(x) + 1, top + ph, kGrid);
    const std::string l = number(x);
    img.draw_text(px(x) - Image::text_width(l, ts) / 2, top + ph + 6, l, kInk, ts);
  }
  if (log_y) {
    for (double e = y0; e <= y1 + 1e-9; e += 1) {
      img.fill_rect(left, py(std::pow(10.0, e)), left + pw, py(std::pow(10.0, e)) + 1, kGrid);
      const std::string l = number(std::pow(10.0, e));
      img.draw_text(left - 8 - Image::text_width(l, ts), py(std::pow(10.0, e)) - th / 2, l, kInk, ts);
    }
  } else {
    const double ys = nice_step(y1 - y0, 5);
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-12; y += ys) {
      img.fill_rect(left, py(y), left + pw, py(y) + 1, kGrid);
      const std::string l = number(std::fabs(y) < ys * 1e-6 ? 0.0 : y);
      img.draw_text(left - 8 - Image::text_width(l, ts), py(y) - th / 2, l, kInk, ts);
    }
  }
  img.draw_text(left + pw / 2 - Image::text_width(style.x_label, ts) / 2, top + ph + 12 + th, style.x_label, kInk, ts);
  const std::string yl = style.y_label + (log_y ? " (LOG)" : "");
  img.draw_text(8, top - th - 8, yl, kInk, ts);

  // Bands first (each blended over what is there, so overlaps stay visible), then the means.
  for (const Curve& c : curves) {
    for (std::size_t i = 0; i + 1 < c.x.size(); ++i) {
      const int xa = px(c.x[i]), xb = px(c.x[i + 1]);
      // Each column once (a segment's last column is the next one's first): blended twice it would stripe.
      const int x_end = i + 2 == c.x.size() ? xb : xb - 1;
      for (int x = xa; x <= x_end; ++x) {
        const double t = xb == xa ? 0.0 : static_cast<double>(x - xa) / (xb - xa);
        const double lo = c.lo[i] + t * (c.lo[i + 1] - c.lo[i]), hi = c.hi[i] + t * (c.hi[i + 1] - c.hi[i]);
        for (int y = py(hi); y <= py(lo); ++y) img.set(x, y, blend(img.at(std::clamp(x, 0, img.width() - 1), std::clamp(y, 0, img.height() - 1)), c.colour, 0.22));
      }
    }
  }
  for (const Curve& c : curves)
    for (std::size_t i = 0; i + 1 < c.x.size(); ++i) thick_line(img, px(c.x[i]), py(c.mean[i]), px(c.x[i + 1]), py(c.mean[i + 1]), c.colour);
  // Axes and the legend (top right).
  img.fill_rect(left, top, left + 1, top + ph + 1, kInk);
  img.fill_rect(left, top + ph, left + pw + 1, top + ph + 1, kInk);
  int ly = top + 8;
  for (const Curve& c : curves) {
    const int w = Image::text_width(c.label, ts);
    const int lx = left + pw - w - 40;
    img.fill_rect(lx, ly + th / 2 - 2, lx + 24, ly + th / 2 + 2, c.colour);
    img.draw_text(lx + 30, ly, c.label, kInk, ts);
    ly += th + 8;
  }
  return img;
}

Image side_by_side(const std::vector<Image>& panels) {
  int w = 0, h = 0;
  for (const Image& p : panels) {
    w += p.width();
    h = std::max(h, p.height());
  }
  Image out(std::max(w, 1), std::max(h, 1));
  int x0 = 0;
  for (const Image& p : panels) {
    for (int y = 0; y < p.height(); ++y)
      for (int x = 0; x < p.width(); ++x) out.set(x0 + x, y, p.at(x, y));
    x0 += p.width();
  }
  return out;
}

}  // namespace commap::experiment
