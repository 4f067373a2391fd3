// Plans on the roadmap graph: the two-robot open path over G2 and the k-robot greedy
// (graph_plan.hpp).
#include "planning/graph_plan.hpp"

#include <algorithm>
#include <limits>

namespace commap::planning {

namespace {

Error fail(const std::string& what) { return Error{"graph plan: " + what}; }

// Links measured by a configuration that were not yet: marks them and lists them.
std::vector<int> newly_measured(const std::vector<Link>& links, const LinkSet& ls, const std::vector<std::vector<int>>& by_node,
                                const Configuration& c, int k, std::vector<char>& done) {
  std::vector<int> out;
  for (int i = 0; i < k; ++i)
    for (const int li : by_node[static_cast<std::size_t>(c[static_cast<std::size_t>(i)])]) {
      if (done[static_cast<std::size_t>(li)]) continue;
      const Link& l = links[static_cast<std::size_t>(li)];
      const int other = l.a == c[static_cast<std::size_t>(i)] ? l.b : l.a;
      for (int j = 0; j < k; ++j)
        if (j != i && c[static_cast<std::size_t>(j)] == other) {
          done[static_cast<std::size_t>(li)] = 1;
          out.push_back(li);
          break;
        }
    }
  (void)ls;
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

OpenPathInstance g2_instance(const MoveTable& d, const std::vector<Link>& links, int start_a, int start_b) {
  OpenPathInstance p;
  p.n = links.size();
  p.cost.resize(p.n * p.n);
  p.start.resize(p.n);
  const int s[2] = {start_a, start_b};
  for (std::size_t i = 0; i < p.n; ++i) {
    const int a[2] = {links[i].a, links[i].b};
    p.start[i] = configuration_moves(d, s, a, 2);
    for (std::size_t j = i; j < p.n; ++j) {
      const int b[2] = {links[j].a, links[j].b};
      p.cost[i * p.n + j] = p.cost[j * p.n + i] = configuration_moves(d, a, b, 2);
    }
  }
  return p;
}

Result<GraphPlan> plan_graph(const MoveTable& d, const std::vector<Link>& links, const std::vector<int>& start,
                             const GraphPlanOptions& o) {
  const int k = static_cast<int>(start.size());
  const std::size_t n = d.size();
  if (k < 2 || k > kMaxGraphRobots) return fail("a plan needs 2.." + std::to_string(kMaxGraphRobots) + " robots, got " + std::to_string(k));
  for (int i = 0; i < k; ++i) {
    const int v = start[static_cast<std::size_t>(i)];
    if (v < 0 || static_cast<std::size_t>(v) >= n)
      return fail("robot " + std::to_string(i) + " starts at node " + std::to_string(v) + ", not a node of G1 (0.." + std::to_string(n - 1) + ")");
    for (int j = 0; j < i; ++j)
      if (start[static_cast<std::size_t>(j)] == v) return fail("robots " + std::to_string(j) + " and " + std::to_string(i) + " start on the same node " + std::to_string(v));
  }
  std::vector<std::vector<int>> by_node(n);
  for (std::size_t li = 0; li < links.size(); ++li) {
    const Link& l = links[li];
    if (l.a < 0 || l.b < 0 || static_cast<std::size_t>(l.a) >= n || static_cast<std::size_t>(l.b) >= n || l.a == l.b)
      return fail("link " + std::to_string(l.a) + " " + std::to_string(l.b) + " does not join two nodes of G1");
    by_node[static_cast<std::size_t>(l.a)].push_back(static_cast<int>(li));
    by_node[static_cast<std::size_t>(l.b)].push_back(static_cast<int>(li));
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (d(static_cast<int>(i), static_cast<int>(j)) >= kUnreachable) return fail("G1 is not connected");
  const LinkSet ls(n, links);
  GraphPlan plan;
  plan.robots = k;
  Configuration cur{};
  std::copy(start.begin(), start.end(), cur.begin());
  std::vector<char> done(links.size(), 0);
  plan.steps.push_back(cur);
  plan.moves.push_back(0);
  plan.measured.push_back(newly_measured(links, ls, by_node, cur, k, done));
  const bool tsp = o.method == GraphPlanMethod::kTsp || (o.method == GraphPlanMethod::kAuto && k == 2);
  if (tsp) {
    if (k != 2) return fail("the open-path TSP plans for 2 robots; " + std::to_string(k) + " robots use the greedy");
    if (links.size() > kMaxOpenPathNodes)
      return fail(std::to_string(links.size()) + " links are more than the TSP's " + std::to_string(kMaxOpenPathNodes) + " nodes");
    const OpenPathInstance inst = g2_instance(d, links, start[0], start[1]);
    auto r = solve_open_path(inst, o.tsp);
    if (!r.ok()) return r.error();
    const OpenPathResult& res = r.value();
    for (const int li : res.order) {
      const Link& l = links[static_cast<std::size_t>(li)];
      Configuration next{};
      // The cheaper of the two ways the robots can take the link's places.
      const std::int32_t straight = d(cur[0], l.a) + d(cur[1], l.b), crossed = d(cur[0], l.b) + d(cur[1], l.a);
      next[0] = straight <= crossed ? l.a : l.b;
      next[1] = straight <= crossed ? l.b : l.a;
      plan.moves.push_back(std::min(straight, crossed));
      plan.total_moves += std::min(straight, crossed);
      plan.measured.push_back(newly_measured(links, ls, by_node, next, k, done));
      plan.steps.push_back(next);
      cur = next;
    }
    plan.lower_bound = res.lower_bound;
    plan.optimal = res.optimal;
    plan.method = res.method;
    plan.work = res.work;
    plan.complete = std::all_of(done.begin(), done.end(), [](char c) { return c != 0; });
    return plan;
  }
  // The seed's greedy (section III B): the next configuration measures a link not yet measured
  // and costs the fewest moves; such a configuration moves two robots (or one, when a robot is
  // already on an end) onto a link's ends and leaves the others where they are, since any other
  // move only adds cost. Among equal costs: the most new links, then the lowest link and robots.
  plan.method = "greedy";
  std::size_t remaining = static_cast<std::size_t>(std::count(done.begin(), done.end(), 0));
  while (remaining > 0) {
    if (plan.work >= o.max_greedy_work || (o.stop != nullptr && o.stop(o.stop_ctx))) break;
    std::int32_t best_cost = std::numeric_limits<std::int32_t>::max();
    std::size_t best_gain = 0;
    Configuration best{};
    for (std::size_t li = 0; li < links.size(); ++li) {
      if (done[li]) continue;
      const Link& l = links[li];
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          if (i == j) continue;
          ++plan.work;
          const std::int32_t c = d(cur[static_cast<std::size_t>(i)], l.a) + d(cur[static_cast<std::size_t>(j)], l.b);
          if (c > best_cost) continue;
          bool blocked = false;  // a robot that stays on one of the ends
          for (int m = 0; m < k; ++m)
            if (m != i && m != j && (cur[static_cast<std::size_t>(m)] == l.a || cur[static_cast<std::size_t>(m)] == l.b)) blocked = true;
          if (blocked) continue;
          Configuration next = cur;
          next[static_cast<std::size_t>(i)] = l.a;
          next[static_cast<std::size_t>(j)] = l.b;
          std::size_t gain = 0;
          for (int x = 0; x < k; ++x)
            for (int y = x + 1; y < k; ++y) {
              const int u = next[static_cast<std::size_t>(x)], v = next[static_cast<std::size_t>(y)];
              if (!ls.has(u, v)) continue;
              for (const int lj : by_node[static_cast<std::size_t>(u)])
                if (!done[static_cast<std::size_t>(lj)] &&
                    (links[static_cast<std::size_t>(lj)].a == v || links[static_cast<std::size_t>(lj)].b == v)) ++gain;
            }
          if (c < best_cost || gain > best_gain) best_cost = c, best_gain = gain, best = next;
        }
    }
    std::vector<int> got = newly_measured(links, ls, by_node, best, k, done);
    remaining -= got.size();
    plan.steps.push_back(best);
    plan.moves.push_back(best_cost);
    plan.total_moves += best_cost;
    plan.measured.push_back(std::move(got));
    cur = best;
  }
  plan.complete = remaining == 0;
  return plan;
}

Status check_graph_plan(const MoveTable& d, const std::vector<Link>& links, const GraphPlan& plan) {
  const int k = plan.robots;
  if (plan.steps.empty() || plan.moves.size() != plan.steps.size()) return Error{"the plan has no steps or its moves do not match them"};
  std::vector<char> done(links.size(), 0);
  std::int64_t total = 0;
  for (std::size_t s = 0; s < plan.steps.size(); ++s) {
    const Configuration& c = plan.steps[s];
    for (int i = 0; i < k; ++i) {
      const int v = c[static_cast<std::size_t>(i)];
      if (v < 0 || static_cast<std::size_t>(v) >= d.size()) return Error{"step " + std::to_string(s) + ": a node out of range"};
      for (int j = 0; j < i; ++j)
        if (c[static_cast<std::size_t>(j)] == v) return Error{"step " + std::to_string(s) + ": two robots on node " + std::to_string(v)};
    }
    if (s > 0) {
      std::int32_t m = 0;
      for (int i = 0; i < k; ++i) m += d(plan.steps[s - 1][static_cast<std::size_t>(i)], c[static_cast<std::size_t>(i)]);
      if (m != plan.moves[s]) return Error{"step " + std::to_string(s) + ": " + std::to_string(plan.moves[s]) + " moves given, the robots' own take " + std::to_string(m)};
      total += m;
    }
    for (std::size_t li = 0; li < links.size(); ++li) {
      bool a = false, b = false;
      for (int i = 0; i < k; ++i) {
        a = a || c[static_cast<std::size_t>(i)] == links[li].a;
        b = b || c[static_cast<std::size_t>(i)] == links[li].b;
      }
      if (a && b) done[li] = 1;
    }
  }
  if (total != plan.total_moves) return Error{"total moves " + std::to_string(plan.total_moves) + " is not the sum of the steps' " + std::to_string(total)};
  for (std::size_t li = 0; li < links.size(); ++li)
    if (!done[li] && plan.complete) return Error{"link " + std::to_string(links[li].a) + " " + std::to_string(links[li].b) + " is never measured"};
  return Done{};
}

}  // namespace commap::planning
