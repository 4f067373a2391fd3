// Free space construction: Felzenszwalb-Huttenlocher exact squared Euclidean distance transform
// (two 1-D passes over a grid padded with a blocked border), then component labelling by BFS.
#include "planning/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planning/grid_ray.hpp"

namespace commap::planning {
namespace {

// 1-D squared distance transform of f (0 at blocked samples, kFar elsewhere) into d: the lower
// envelope of the parabolas (q - v)^2 + f(v). v and z are scratch of n and n + 1 entries.
constexpr double kFar = 1e20;
void edt_1d(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    // Where parabola q starts to be below the envelope's last one; pop those it hides. z[0] is
    // -inf, so the loop stops at k = 0 (every value is finite).
    auto cross = [&](int p) { return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p)); };
    double s = cross(v[k]);
    while (s <= z[k]) s = cross(v[--k]);
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

FreeSpace::FreeSpace(const OccupancyGrid& grid, double robot_radius)
    : width_(grid.width()), height_(grid.height()), resolution_(grid.resolution()), origin_(grid.origin()),
      robot_radius_(robot_radius) {
  compute_clearance(grid);
  label_components();
}

CellIndex FreeSpace::cell_of(Vec2 p) const {
  return {grid_coordinate(std::floor((p.x - origin_.x) / resolution_)),
          grid_coordinate(std::floor((p.y - origin_.y) / resolution_))};
}

void FreeSpace::compute_clearance(const OccupancyGrid& grid) {
  // Padded by one blocked cell on every side: the map's edge counts as an obstacle.
  const int pw = width_ + 2, ph = height_ + 2;
  std::vector<double> d2(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph), kFar);
  auto at = [&](int pc, int pr) -> double& { return d2[static_cast<std::size_t>(pr) * static_cast<std::size_t>(pw) + static_cast<std::size_t>(pc)]; };
  for (int pr = 0; pr < ph; ++pr) {
    for (int pc = 0; pc < pw; ++pc) {
      const bool border = pr == 0 || pc == 0 || pr == ph - 1 || pc == pw - 1;
      if (border || !grid.is_free({pc - 1, pr - 1})) at(pc, pr) = 0.0;
    }
  }
  const int n = std::max(pw, ph);
  std::vector<double> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n) + 1);
  std::vector<int> v(static_cast<std::size_t>(n));
  for (int pc = 0; pc < pw; ++pc) {  // columns
    for (int pr = 0; pr < ph; ++pr) f[static_cast<std::size_t>(pr)] = at(pc, pr);
    edt_1d(f.data(), ph, d.data(), v.data(), z.data());
    for (int pr = 0; pr < ph; ++pr) at(pc, pr) = d[static_cast<std::size_t>(pr)];
  }
  for (int pr = 0; pr < ph; ++pr) {  // rows
    for (int pc = 0; pc < pw; ++pc) f[static_cast<std::size_t>(pc)] = at(pc, pr);
    edt_1d(f.data(), pw, d.data(), v.data(), z.data());
    for (int pc = 0; pc < pw; ++pc) at(pc, pr) = d[static_cast<std::size_t>(pc)];
  }

  const std::size_t cells = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  clearance_.assign(cells, 0.0);
  component_.assign(cells, -1);
  const double half_diagonal = std::sqrt(0.5);  // in cells
  for (int r = 0; r < height_; ++r) {
    for (int c = 0; c < width_; ++c) {
      const double dist2 = at(c + 1, r + 1);
      if (dist2 == 0.0) continue;
      const double clear = std::max(0.0, std::sqrt(dist2) - half_diagonal) * resolution_;
      const std::size_t i = index({c, r});
      clearance_[i] = clear;
      // Marked as free space here; label_components() numbers it.
      if (clear >= robot_radius_) component_[i] = 0;
    }
  }
}

void FreeSpace::label_components() {
  const std::size_t cells = component_.size();
  std::vector<std::int32_t> label(cells, -1);
  std::vector<std::uint32_t> queue;
  queue.reserve(cells);
  std::vector<std::size_t> sizes;
  auto free_at = [&](int c, int r) { return c >= 0 && r >= 0 && c < width_ && r < height_ && component_[index({c, r})] >= 0; };
  for (std::size_t start = 0; start < cells; ++start) {
    if (component_[start] < 0 || label[start] >= 0) continue;
    const auto id = static_cast<std::int32_t>(sizes.size());
    const std::size_t first = queue.size();
    queue.push_back(static_cast<std::uint32_t>(start));
    label[start] = id;
    for (std::size_t head = first; head < queue.size(); ++head) {
      const int c = static_cast<int>(queue[head] % static_cast<std::uint32_t>(width_));
      const int r = static_cast<int>(queue[head] / static_cast<std::uint32_t>(width_));
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if ((dr == 0 && dc == 0) || !free_at(c + dc, r + dr)) continue;
          if (dr != 0 && dc != 0 && !(free_at(c + dc, r) && free_at(c, r + dr))) continue;  // no corner cutting
          const std::size_t n = index({c + dc, r + dr});
          if (label[n] >= 0) continue;
          label[n] = id;
          queue.push_back(static_cast<std::uint32_t>(n));
        }
      }
    }
    sizes.push_back(queue.size() - first);
  }
  // Renumber by decreasing size (component 0 is the largest) and group the cells for sampling.
  std::vector<std::int32_t> order(sizes.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::int32_t>(k);
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return sizes[static_cast<std::size_t>(a)] > sizes[static_cast<std::size_t>(b)]; });
  std::vector<std::int32_t> rank(sizes.size());
  for (std::size_t k = 0; k < order.size(); ++k) rank[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
  component_start_.assign(sizes.size() + 1, 0);
  for (std::size_t k = 0; k < order.size(); ++k) component_start_[k + 1] = component_start_[k] + sizes[static_cast<std::size_t>(order[k])];
  free_cells_.assign(queue.size(), 0);
  std::vector<std::size_t> fill(component_start_.begin(), component_start_.end() - 1);
  for (std::size_t i = 0; i < cells; ++i) {
    if (label[i] < 0) continue;
    const std::int32_t k = rank[static_cast<std::size_t>(label[i])];
    component_[i] = k;
    free_cells_[fill[static_cast<std::size_t>(k)]++] = static_cast<std::uint32_t>(i);
  }
}

std::optional<Vec2> FreeSpace::sample(SplitMix64& rng, int component_id) const {
  std::size_t begin = 0, end = free_cells_.size();
  if (component_id >= 0) {
    if (component_id >= component_count()) return std::nullopt;
    begin = component_start_[static_cast<std::size_t>(component_id)];
    end = component_start_[static_cast<std::size_t>(component_id) + 1];
  }
  if (begin == end) return std::nullopt;
  // A uniform index from the top 53 bits (exact in a double); the bias is below 2^-26 for any
  // free space that fits in memory, and the clamp guards the rounding of the product.
  const std::size_t n = end - begin;
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)));
  const std::uint32_t i = free_cells_[begin + k];
  const CellIndex cell{static_cast<int>(i % static_cast<std::uint32_t>(width_)),
                       static_cast<int>(i / static_cast<std::uint32_t>(width_))};
  const double u = rng.uniform(), v = rng.uniform();
  const Vec2 p{origin_.x + (cell.col + u) * resolution_, origin_.y + (cell.row + v) * resolution_};
  return cell_of(p) == cell ? p : centre_of(cell);
}

bool FreeSpace::line_of_sight(Vec2 a, Vec2 b) const {
  return traverse_segment(origin_, resolution_, a, b, [this](CellIndex c) { return is_free(c); });
}

}  // namespace commap::planning
