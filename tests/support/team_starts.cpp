// The tests' team placement (see team_starts.hpp).
#include "tests/support/team_starts.hpp"

#include <algorithm>

namespace commap::test {

std::vector<Vec2> corner_starts(const planning::FreeSpace& fs, int n) {
  int best = 0;
  for (int k = 1; k < fs.component_count(); ++k)
    if (fs.component_cells(k) > fs.component_cells(best)) best = k;
  std::vector<Vec2> lattice;
  const double step = 0.5;
  for (double y = fs.origin().y + step; y < fs.origin().y + fs.height() * fs.resolution(); y += step)
    for (double x = fs.origin().x + step; x < fs.origin().x + fs.width() * fs.resolution(); x += step)
      if (fs.component(Vec2{x, y}) == best && fs.clearance(fs.cell_of({x, y})) >= 0.5) lattice.push_back({x, y});
  std::stable_sort(lattice.begin(), lattice.end(), [](Vec2 a, Vec2 b) { return a.x + a.y < b.x + b.y; });
  std::vector<Vec2> out;
  for (Vec2 p : lattice) {
    if (static_cast<int>(out.size()) == n) break;
    bool far = true;
    for (Vec2 q : out) far = far && distance(p, q) >= 1.0;
    if (far) out.push_back(p);
  }
  return out;
}

}  // namespace commap::test
