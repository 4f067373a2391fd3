// commap-plan's run and its JSON (plan_tool.hpp).
#include "tools/commap-plan/plan_tool.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <vector>

#include "common/file_io.hpp"
#include "planning/environments.hpp"
#include "planning/free_space.hpp"
#include "tools/lib/cli.hpp"
#include "tools/lib/json.hpp"

namespace commap::plan_tool {

std::string plan_json(const planning::RoadmapPlan& p, const Settings& s) {
  using tools::Json;
  const planning::GraphPlan& plan = p.plan;
  Json nodes = Json::array();
  for (const Vec2& n : p.g1.nodes) nodes.push_back(Json::array({tools::rounded(n.x, 3), tools::rounded(n.y, 3)}));
  Json steps = Json::array();
  for (std::size_t st = 0; st < plan.steps.size(); ++st) {
    Json at = Json::array();
    for (int r = 0; r < plan.robots; ++r) at.push_back(plan.steps[st][static_cast<std::size_t>(r)]);
    Json measured = Json::array();
    for (const int m : plan.measured[st]) {
      const planning::Link& l = p.links[static_cast<std::size_t>(m)];
      measured.push_back(Json::array({l.a, l.b}));
    }
    steps.push_back(Json{{"at", std::move(at)}, {"moves", plan.moves[st]}, {"measured", std::move(measured)}});
  }
  Json o = {{"robots", plan.robots},
            {"source", s.roadmap.empty() ? "map" : "roadmap"},
            {"g1", Json{{"nodes", p.g1.nodes.size()}, {"edges", p.g1.edges.size()}}},
            {"links", p.links.size()}};
  o["gk"] = p.gk ? Json{{"nodes", p.gk->nodes.size()}, {"edges", p.gk->edges}, {"cap", p.gk->cap}} : Json(nullptr);
  o["method"] = plan.method;
  o["total_moves"] = plan.total_moves;
  o["lower_bound"] = plan.lower_bound;
  o["optimal"] = plan.optimal;
  o["complete"] = plan.complete;
  o["nodes"] = std::move(nodes);
  o["steps"] = std::move(steps);
  return tools::dump(o) + "\n";
}

int run(const Settings& s) {
  planning::RoadmapGraph g1;
  if (!s.roadmap.empty()) {
    auto r = planning::load_roadmap(s.roadmap);
    if (!r.ok()) {
      std::fprintf(stderr, "commap-plan: %s\n", r.error().message.c_str());
      return tools::kExitBadInput;
    }
    g1 = std::move(r.value());
    // A roadmap has no map's extent: its nodes' box, widened by R_c (a start farther out than a
    // link reaches is no place on this roadmap).
    if (!g1.nodes.empty())
      for (std::size_t i = 0; i < s.starts.size(); ++i) {
        Vec2 lo = g1.nodes[0], hi = g1.nodes[0];
        for (const Vec2& n : g1.nodes) lo = {std::min(lo.x, n.x), std::min(lo.y, n.y)}, hi = {std::max(hi.x, n.x), std::max(hi.y, n.y)};
        const Vec2 p = s.starts[i];
        if (!(p.x >= lo.x - s.range_m && p.x <= hi.x + s.range_m && p.y >= lo.y - s.range_m && p.y <= hi.y + s.range_m)) {
          std::fprintf(stderr,
                       "commap-plan: --start %g,%g (robot %zu): is more than --range %g m outside the roadmap's nodes (x %g..%g, "
                       "y %g..%g m)\n",
                       p.x, p.y, i, s.range_m, lo.x, hi.x, lo.y, hi.y);
          return tools::kExitUsage;  // a value out of its range (README.md, "Exit codes")
        }
      }
  } else {
    auto env = planning::load_environment(s.env);
    if (!env.ok()) {
      std::fprintf(stderr, "commap-plan: --env %s: %s\n", s.env.c_str(), env.error().message.c_str());
      return tools::kExitBadInput;
    }
    // A start off the map was snapped, silently, to whichever node was nearest (1e9,1e9 too).
    const planning::OccupancyGrid& grid = env.value().grid;
    for (std::size_t i = 0; i < s.starts.size(); ++i) {
      const Vec2 p = s.starts[i], o = grid.origin();
      if (!(p.x >= o.x && p.x <= o.x + grid.width_m() && p.y >= o.y && p.y <= o.y + grid.height_m())) {
        std::fprintf(stderr, "commap-plan: --start %g,%g (robot %zu): is outside the map %s (x %g..%g, y %g..%g m)\n", p.x, p.y,
                     i, s.env.c_str(), o.x, o.x + grid.width_m(), o.y, o.y + grid.height_m());
        return tools::kExitUsage;  // a value out of its range (README.md, "Exit codes")
      }
    }
    const planning::FreeSpace fs(grid);
    auto r = planning::roadmap_from_map(fs, {s.cell_m, 0});
    if (!r.ok()) {
      std::fprintf(stderr, "commap-plan: --env %s: %s\n", s.env.c_str(), r.error().message.c_str());
      return tools::kExitBadInput;
    }
    g1 = std::move(r.value());
  }
  planning::RoadmapPlanRequest req;
  req.robots = s.robots;
  req.range_m = s.range_m;
  req.cap = s.cap;
  req.starts = s.starts;
  req.plan.method = s.greedy ? planning::GraphPlanMethod::kGreedy : planning::GraphPlanMethod::kAuto;
  req.plan.tsp.exact_max_nodes = s.exact_max;
  req.plan.tsp.max_work = s.work;
  req.plan.max_greedy_work = s.work * 4;
  // Both outputs are opened (under temporary names) before the plan is made, so an output
  // that cannot be written (a missing folder, a directory) is said before the planning's whole
  // work budget is spent; they are written and flushed after it, and only then does either
  // replace its file: on a full disk the roadmap was replaced and then the plan failed, a new
  // roadmap beside the old plan.
  struct Output {
    const char* flag;
    const std::string& path;
    std::string text;
    AtomicFile file;
  };
  std::vector<Output*> outputs;
  Output roadmap_file{"--roadmap-out", s.roadmap_out, {}, {}}, plan_file{"--out", s.out, {}, {}};
  if (!s.roadmap_out.empty()) outputs.push_back(&roadmap_file);
  if (!s.out.empty()) outputs.push_back(&plan_file);
  const auto other_not_written = [&](const Output* o) {
    return outputs.size() == 2 ? std::string(" (") + (o == outputs[0] ? outputs[1] : outputs[0])->flag + " was not written either)"
                               : std::string();
  };
  for (Output* o : outputs)
    if (const Status st = o->file.open(o->path); !st.ok()) {
      std::fprintf(stderr, "commap-plan: %s: %s%s; nothing was planned\n", o->flag, st.error().message.c_str(),
                   other_not_written(o).c_str());
      return tools::kExitBadInput;
    }
  auto r = planning::plan_on_roadmap(std::move(g1), req);
  if (!r.ok()) {
    std::fprintf(stderr, "commap-plan: %s\n", r.error().message.c_str());
    return tools::kExitBadInput;
  }
  const planning::RoadmapPlan& p = r.value();
  // The summary goes to standard error when an output is standard output (it was the JSON's first lines).
  std::FILE* report = tools::report_stream({s.out, s.roadmap_out});
  std::fprintf(report, "G1: %zu nodes, %zu edges\nR: %zu links\n", p.g1.nodes.size(), p.g1.edges.size(), p.links.size());
  if (p.gk)
    std::fprintf(report, "G%d: %zu nodes, %llu edges (cap %d moves)\n", s.robots, p.gk->nodes.size(),
                 static_cast<unsigned long long>(p.gk->edges), p.gk->cap);
  else
    std::fprintf(report, "G%d: not counted (%s)\n", s.robots, p.gk_note.c_str());
  const planning::GraphPlan& plan = p.plan;
  std::fprintf(report, "plan: %s, %zu configurations, %lld total moves", plan.method.c_str(), plan.steps.size(),
               static_cast<long long>(plan.total_moves));
  if (plan.method != "greedy") {
    std::fprintf(report, ", lower bound %lld", static_cast<long long>(plan.lower_bound));
    if (plan.optimal) std::fprintf(report, " (proven optimal)");
    else std::fprintf(report, " (gap %.1f %%)", plan.gap_percent());
  }
  std::fprintf(report, "%s\n", plan.complete ? "" : "; INCOMPLETE: the budget ended before every link was measured");
  // Where each start went: the nearest free node, said rather than done silently.
  if (!s.starts.empty() && !plan.steps.empty())
    for (std::size_t i = 0; i < s.starts.size() && i < plan.steps[0].size(); ++i) {
      const Vec2 n = p.g1.nodes[static_cast<std::size_t>(plan.steps[0][i])];
      std::fprintf(report, "start %zu: %g,%g -> node %d at %.2f,%.2f (%.2f m away)\n", i, s.starts[i].x, s.starts[i].y, plan.steps[0][i], n.x,
                   n.y, distance(s.starts[i], n));
    }
  if (!s.roadmap_out.empty()) {
    planning::RoadmapGraph with_links = p.g1;
    with_links.links = p.links;
    roadmap_file.text = planning::format_roadmap(with_links);
  }
  if (!s.out.empty()) plan_file.text = plan_json(p, s);
  for (Output* o : outputs) {
    Status st = Done{};
    if (!o->file.write(o->text)) st = o->file.write_error();
    else if (st.ok() && o->path == "-") st = flush_stdout();  // standard output has no file to leave as it was
    else if (st.ok() && (std::fflush(o->file.stream()) != 0 || std::ferror(o->file.stream()) != 0))
      st = Error{o->path + ": write failed (" + errno_text(errno ? errno : EIO) + "); the file was left as it was"};
    if (!st.ok()) {
      std::fprintf(stderr, "commap-plan: %s: %s%s\n", o->flag, st.error().message.c_str(), other_not_written(o).c_str());
      return tools::kExitBadInput;
    }
  }
  for (Output* o : outputs)
    if (const Status st = o->file.commit(); !st.ok()) {
      std::fprintf(stderr, "commap-plan: %s: %s\n", o->flag, st.error().message.c_str());
      return tools::kExitBadInput;
    }
  return tools::kExitOk;
}

}  // namespace commap::plan_tool
