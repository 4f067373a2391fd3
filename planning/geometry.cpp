// FCL collision geometry of a map (see geometry.hpp). The tree holds one axis-aligned FCL box
// per merged rectangle plus four around the map; queries hand the tree an axis-aligned query
// box and test the candidates it returns exactly (segment-rectangle slab test, point-rectangle
// distance), which for axis-aligned boxes is what FCL's narrowphase would compute, without its
// contact bookkeeping (which allocates).
#include "planning/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

namespace commap::planning {

std::vector<Rect> merge_occupied_cells(const OccupancyGrid& grid) {
  struct Run {
    int c0, c1;  // columns [c0, c1)
    int row0;    // first row of the rectangle this run extends
  };
  std::vector<Rect> out;
  std::vector<Run> open, next;
  const double res = grid.resolution();
  const Vec2 o = grid.origin();
  auto close = [&](const Run& r, int row_end) {
    out.push_back({o.x + r.c0 * res, o.y + r.row0 * res, o.x + r.c1 * res, o.y + row_end * res});
  };
  for (int row = 0; row <= grid.height(); ++row) {
    next.clear();
    std::size_t k = 0;  // runs of `open` are sorted by c0, as are this row's
    int col = 0;
    while (row < grid.height() && col < grid.width()) {
      if (grid.at({col, row}) != Cell::kOccupied) {
        ++col;
        continue;
      }
      const int c0 = col;
      while (col < grid.width() && grid.at({col, row}) == Cell::kOccupied) ++col;
      Run run{c0, col, row};
      while (k < open.size() && open[k].c0 < c0) close(open[k++], row);
      if (k < open.size() && open[k].c0 == c0) {
        if (open[k].c1 == col) {
          run.row0 = open[k].row0;  // the same run as the row below: extend its rectangle
        } else {
          close(open[k], row);
        }
        ++k;
      }
      next.push_back(run);
    }
    while (k < open.size()) close(open[k++], row);
    std::swap(open, next);
  }
  return out;
}

namespace {

using Object = fcl::CollisionObject<double>;

// Distance from p to the closed rectangle (0 inside).
double rect_distance(Vec2 p, const Rect& r) {
  const double dx = std::max({r.x0 - p.x, 0.0, p.x - r.x1});
  const double dy = std::max({r.y0 - p.y, 0.0, p.y - r.y1});
  return std::hypot(dx, dy);
}

// The parameter interval [t0, t1] of a + t (b - a), t in [0, 1], inside the closed rectangle.
bool clip_segment(Vec2 a, Vec2 d, const Rect& r, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const double p[2] = {a.x, a.y}, dir[2] = {d.x, d.y};
  const double lo[2] = {r.x0, r.y0}, hi[2] = {r.x1, r.y1};
  for (int k = 0; k < 2; ++k) {
    if (dir[k] == 0.0) {
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - p[k]) / dir[k], tb = (hi[k] - p[k]) / dir[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// The object handed to the tree as a query. The tree reads nothing but its world AABB, which we
// set directly (exactly the query's extent) instead of deriving it from a shape and a pose.
class QueryObject : public Object {
 public:
  QueryObject() : Object(std::make_shared<fcl::Sphered>(0.0)) {}
  void set_aabb(double x0, double y0, double x1, double y1) {
    aabb.min_ = fcl::Vector3d(x0, y0, 0.0);
    aabb.max_ = fcl::Vector3d(x1, y1, 0.0);
  }
};

}  // namespace

struct Geometry::Impl {
  std::vector<Rect> occupied;   // merged occupied cells
  std::vector<Rect> rects;      // the same, then the four frame rectangles (index = user data - 1)
  Rect bounds;
  GeometryOptions options;
  std::vector<std::unique_ptr<Object>> objects;
  fcl::DynamicAABBTreeCollisionManager<double> tree;
  std::unique_ptr<QueryObject> query;

  // Per-query scratch, sized at construction (a segment meets each rectangle at most once).
  struct Interval {
    double t0, t1;
  };
  mutable std::vector<Interval> intervals;
  mutable std::vector<std::uint32_t> seen;  // query stamp per rectangle: chunks overlap
  mutable std::uint32_t stamp = 0;

  // State of the query in flight, read by the callbacks.
  mutable Vec2 qa, qd;
  mutable double qradius = 0.0;
  mutable bool first_hit_only = false;
  mutable bool hit = false;
  mutable std::size_t count = 0;

  static std::size_t index_of(Object* o1, Object* o2) {
    void* data = o1->getUserData() != nullptr ? o1->getUserData() : o2->getUserData();
    return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(data) - 1);
  }

  static bool on_segment_candidate(Object* o1, Object* o2, void* cdata) {
    const Impl& g = *static_cast<const Impl*>(cdata);
    const std::size_t i = index_of(o1, o2);
    if (g.seen[i] == g.stamp) return false;
    g.seen[i] = g.stamp;
    double t0, t1;
    if (!clip_segment(g.qa, g.qd, g.rects[i], t0, t1)) return false;
    g.hit = true;
    if (g.first_hit_only) return true;  // stop the traversal
    g.intervals[g.count++] = {t0, t1};
    return false;
  }

  static bool on_footprint_candidate(Object* o1, Object* o2, void* cdata) {
    const Impl& g = *static_cast<const Impl*>(cdata);
    if (rect_distance(g.qa, g.rects[index_of(o1, o2)]) < g.qradius) {
      g.hit = true;
      return true;
    }
    return false;
  }

  using Node = fcl::detail::NodeBase<fcl::AABBd>;

  // Does the segment qa + t qd, t in [0, 1], meet the node's box (grown by a nanometre: FCL
  // computes leaf boxes as centre +- half side, which may round inwards)?
  bool segment_meets(const fcl::AABBd& box) const {
    double t0 = 0.0, t1 = 1.0;
    const double p[2] = {qa.x, qa.y}, d[2] = {qd.x, qd.y};
    for (int k = 0; k < 2; ++k) {
      const double lo = box.min_[k] - 1e-9, hi = box.max_[k] + 1e-9;
      if (d[k] == 0.0) {
        if (p[k] < lo || p[k] > hi) return false;
        continue;
      }
      double ta = (lo - p[k]) / d[k], tb = (hi - p[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  }

  // Returns true to stop (first hit found when only that is asked).
  bool ray_recurse(const Node* node) const {
    if (!segment_meets(node->bv)) return false;
    if (node->isLeaf()) {
      Object* o = static_cast<Object*>(node->data);
      return on_segment_candidate(o, o, const_cast<Impl*>(this));
    }
    return ray_recurse(node->children[0]) || ray_recurse(node->children[1]);
  }

  // Runs the tree over the segment; the callbacks fill `intervals` (or set `hit`).
  void walk(Vec2 a, Vec2 b, bool first_only) const {
    qa = a;
    qd = b - a;
    first_hit_only = first_only;
    hit = false;
    count = 0;
    if (++stamp == 0) {  // wrapped: forget every old stamp
      std::fill(seen.begin(), seen.end(), 0u);
      stamp = 1;
    }
    if (options.segments == GeometryOptions::Segments::kRayThroughTree) {
      if (const Node* root = tree.getTree().getRoot()) ray_recurse(root);
      return;
    }
    const double length = norm(qd);
    const int chunks = std::max(1, static_cast<int>(std::ceil(length / options.chunk_length_m)));
    for (int k = 0; k < chunks && !(first_only && hit); ++k) {
      const Vec2 p = a + (static_cast<double>(k) / chunks) * qd;
      const Vec2 q = k + 1 == chunks ? b : a + (static_cast<double>(k + 1) / chunks) * qd;
      query->set_aabb(std::min(p.x, q.x), std::min(p.y, q.y), std::max(p.x, q.x),
                     std::max(p.y, q.y));
      tree.collide(query.get(), const_cast<Impl*>(this), &Impl::on_segment_candidate);
    }
  }
};

Geometry::Geometry(const OccupancyGrid& grid, GeometryOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& g = *impl_;
  g.options = options;
  if (!(g.options.chunk_length_m > 0.0)) g.options.chunk_length_m = 2.0;
  g.occupied = merge_occupied_cells(grid);
  g.rects = g.occupied;
  const Vec2 o = grid.origin();
  g.bounds = {o.x, o.y, o.x + grid.width_m(), o.y + grid.height_m()};
  // The outside of the map is an obstacle (as OccupancyGrid::at says): four thick rectangles
  // around it; the left and right ones cover the corners.
  const double t = 1000.0 + std::max(grid.width_m(), grid.height_m());
  const Rect& m = g.bounds;
  g.rects.push_back({m.x0 - t, m.y0 - t, m.x0, m.y1 + t});
  g.rects.push_back({m.x1, m.y0 - t, m.x1 + t, m.y1 + t});
  g.rects.push_back({m.x0, m.y0 - t, m.x1, m.y0});
  g.rects.push_back({m.x0, m.y1, m.x1, m.y1 + t});

  std::vector<Object*> raw;
  for (std::size_t i = 0; i < g.rects.size(); ++i) {
    const Rect& r = g.rects[i];
    auto box = std::make_shared<fcl::Boxd>(r.x1 - r.x0, r.y1 - r.y0, 1.0);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = fcl::Vector3d(0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1), 0.0);
    auto obj = std::make_unique<Object>(box, tf);
    obj->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i + 1)));
    raw.push_back(obj.get());
    g.objects.push_back(std::move(obj));
  }
  g.tree.registerObjects(raw);
  g.tree.setup();
  g.query = std::make_unique<QueryObject>();
  g.query->setUserData(nullptr);
  g.intervals.resize(g.rects.size());
  g.seen.assign(g.rects.size(), 0u);
}

Geometry::~Geometry() = default;
Geometry::Geometry(Geometry&&) noexcept = default;
Geometry& Geometry::operator=(Geometry&&) noexcept = default;

const std::vector<Rect>& Geometry::rects() const { return impl_->occupied; }
Rect Geometry::map_bounds() const { return impl_->bounds; }

namespace {
constexpr double kLimit = 1e9;  // metres: beyond this a point is not a location on any map
bool usable(Vec2 p) { return std::fabs(p.x) < kLimit && std::fabs(p.y) < kLimit; }
}  // namespace

SegmentCrossing Geometry::segment_crossing(Vec2 a, Vec2 b) const {
  if (!usable(a) || !usable(b)) return SegmentCrossing{};
  if (b.x < a.x || (b.x == a.x && b.y < a.y)) std::swap(a, b);
  const Impl& g = *impl_;
  g.walk(a, b, false);
  SegmentCrossing out;
  out.valid = true;
  out.line_of_sight = !g.hit;
  // Intervals of zero length are single-point contacts (a corner): they block sight but are no
  // wall. The rest are merged where they overlap or touch (within a nanometre).
  const double length = norm(b - a);
  const double eps = length > 0.0 ? 1e-9 / length : 0.0;
  auto* first = g.intervals.data();
  auto* last = first + g.count;
  last = std::remove_if(first, last, [&](const Impl::Interval& iv) { return iv.t1 - iv.t0 <= eps; });
  std::sort(first, last, [](const Impl::Interval& x, const Impl::Interval& y) { return x.t0 < y.t0; });
  double end = -1.0;
  for (auto* it = first; it != last; ++it) {
    if (it->t0 > end + eps) ++out.walls;
    end = std::max(end, it->t1);
  }
  if (length == 0.0) {
    // A point: zero-length intervals are all there is; inside an obstacle is one wall.
    out.walls = g.hit ? 1 : 0;
  }
  return out;
}

bool Geometry::line_of_sight(Vec2 a, Vec2 b) const {
  if (!usable(a) || !usable(b)) return false;
  if (b.x < a.x || (b.x == a.x && b.y < a.y)) std::swap(a, b);
  impl_->walk(a, b, true);
  return !impl_->hit;
}

double Geometry::clearance(Vec2 p) const {
  if (!usable(p)) return 0.0;
  const Impl& g = *impl_;
  g.qa = p;
  g.query->set_aabb(p.x, p.y, p.x, p.y);
  // FCL's distance() prunes subtrees farther than the min_dist the callback lowers, but does not
  // return it: the callback keeps its own copy.
  struct Best {
    const Impl* g;
    double d;
  } best{&g, std::numeric_limits<double>::max()};
  g.tree.distance(g.query.get(), &best, [](Object* o1, Object* o2, void* cdata, double& min_dist) {
    auto& bst = *static_cast<Best*>(cdata);
    const double d = rect_distance(bst.g->qa, bst.g->rects[Impl::index_of(o1, o2)]);
    if (d < min_dist) min_dist = d;
    if (d < bst.d) bst.d = d;
    return bst.d <= 0.0;
  });
  return best.d;
}

bool Geometry::footprint_free(Vec2 p, double radius) const {
  if (!usable(p) || !(radius >= 0.0)) return false;
  const Impl& g = *impl_;
  g.qa = p;
  g.qradius = radius;
  g.hit = false;
  g.query->set_aabb(p.x - radius, p.y - radius, p.x + radius, p.y + radius);
  g.tree.collide(g.query.get(), const_cast<Impl*>(&g), &Impl::on_footprint_candidate);
  return !g.hit;
}

}  // namespace commap::planning
