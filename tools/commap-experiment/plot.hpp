// Line plots for experiment reports: per series a mean curve and a shaded band (the 95 %
// confidence interval) over time, axes with ticks, a legend; a linear or, when the values span
// more than two decades, a logarithmic y axis. Drawn with tools/lib/render's Image and font.
#pragma once

#include <string>
#include <vector>

#include "tools/lib/render.hpp"

namespace commap::experiment {

struct Curve {
  std::string label;
  tools::Rgb colour;
  std::vector<double> x, mean, lo, hi;  // the same length; lo <= mean <= hi
};

struct PanelStyle {
  std::string title, x_label, y_label;
  int width = 640, height = 440;
};

tools::Image plot_panel(const std::vector<Curve>& curves, const PanelStyle& style);
// Panels side by side on one white image.
tools::Image side_by_side(const std::vector<tools::Image>& panels);
// A colour per strategy: pm, rm, rand, graph fixed, others from a list.
tools::Rgb strategy_colour(const std::string& strategy, std::size_t index);

}  // namespace commap::experiment
