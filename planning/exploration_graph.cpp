// G_k: its vertex set and its edge count under a cap (exploration_graph.hpp).
#include "planning/exploration_graph.hpp"

#include <algorithm>
#include <numeric>
#include <string>

namespace commap::planning {

std::int32_t configuration_moves(const MoveTable& d, const int* a, const int* b, int k, int* assign) {
  std::array<int, kMaxExplicitRobots> perm{};
  std::iota(perm.begin(), perm.begin() + k, 0);
  std::int32_t best = kUnreachable;
  do {
    std::int32_t c = 0;
    for (int i = 0; i < k && c < best; ++i) c += d(a[i], b[perm[static_cast<std::size_t>(i)]]);
    if (c < best) {
      best = c;
      if (assign != nullptr) std::copy(perm.begin(), perm.begin() + k, assign);
    }
  } while (std::next_permutation(perm.begin(), perm.begin() + k));
  return best;
}

LinkSet::LinkSet(std::size_t nodes, const std::vector<Link>& links) : n_(nodes), bits_(nodes * nodes, 0) {
  for (const Link& l : links) {
    if (l.a < 0 || l.b < 0 || static_cast<std::size_t>(l.a) >= n_ || static_cast<std::size_t>(l.b) >= n_) continue;
    bits_[static_cast<std::size_t>(l.a) * n_ + static_cast<std::size_t>(l.b)] = 1;
    bits_[static_cast<std::size_t>(l.b) * n_ + static_cast<std::size_t>(l.a)] = 1;
  }
}

namespace {

Error fail(const std::string& what) { return Error{"exploration graph: " + what}; }

// C(n, k) saturating at `limit`.
std::uint64_t choose(std::uint64_t n, int k, std::uint64_t limit) {
  std::uint64_t c = 1;
  for (int i = 1; i <= k; ++i) {
    c = c * (n - static_cast<std::uint64_t>(k) + static_cast<std::uint64_t>(i)) / static_cast<std::uint64_t>(i);
    if (c > limit) return limit + 1;
  }
  return c;
}

}  // namespace

Result<ExplorationGraph> build_exploration_graph(const MoveTable& d, const std::vector<Link>& links,
                                                 const ExplorationOptions& o) {
  const int k = o.robots;
  if (k < 2 || k > kMaxExplicitRobots)
    return fail("robots must be 2.." + std::to_string(kMaxExplicitRobots) + " for an explicit G_k, got " + std::to_string(k));
  const std::size_t n = d.size();
  if (static_cast<std::size_t>(k) > n)
    return fail(std::to_string(k) + " robots need " + std::to_string(k) + " distinct nodes; G1 has " + std::to_string(n));
  for (const Link& l : links)
    if (l.a < 0 || l.b < 0 || static_cast<std::size_t>(l.a) >= n || static_cast<std::size_t>(l.b) >= n || l.a == l.b)
      return fail("link " + std::to_string(l.a) + " " + std::to_string(l.b) + " does not join two nodes of G1");
  ExplorationGraph g;
  g.robots = k;
  g.cap = o.cap;
  if (k == 2) {
    // Algorithm 1: one node per link.
    if (links.size() > o.max_nodes) return fail(std::to_string(links.size()) + " links exceed " + std::to_string(o.max_nodes) + " nodes");
    for (const Link& l : links) {
      Configuration c{};
      c[0] = l.a;
      c[1] = l.b;
      g.nodes.push_back(c);
    }
  } else {
    // Algorithm 2, generalised: every k-subset with a link among its pairs.
    const std::uint64_t subsets = choose(n, k, 50000000);
    if (subsets > 50000000)
      return fail("C(" + std::to_string(n) + ", " + std::to_string(k) + ") configurations are too many to enumerate");
    const LinkSet ls(n, links);
    std::array<int, kMaxGraphRobots> c{};
    std::iota(c.begin(), c.begin() + k, 0);
    while (true) {
      bool measures = false;
      for (int i = 0; i < k && !measures; ++i)
        for (int j = i + 1; j < k && !measures; ++j) measures = ls.has(c[static_cast<std::size_t>(i)], c[static_cast<std::size_t>(j)]);
      if (measures) {
        if (g.nodes.size() >= o.max_nodes) return fail("more than " + std::to_string(o.max_nodes) + " configurations measure a link");
        g.nodes.push_back(c);
      }
      // next k-subset in lexicographic order
      int i = k - 1;
      while (i >= 0 && c[static_cast<std::size_t>(i)] == static_cast<int>(n) - k + i) --i;
      if (i < 0) break;
      ++c[static_cast<std::size_t>(i)];
      for (int j = i + 1; j < k; ++j) c[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j) - 1] + 1;
    }
  }
  const std::uint64_t m = g.nodes.size();
  const std::uint64_t pairs = m * (m - (m > 0 ? 1 : 0)) / 2;
  if (o.cap <= 0) {
    g.edges = pairs;
    return g;
  }
  std::uint64_t fact = 1;
  for (int i = 2; i <= k; ++i) fact *= static_cast<std::uint64_t>(i);
  if (pairs * fact > o.max_work)
    return fail("counting the edges of " + std::to_string(m) + " configurations would take " + std::to_string(pairs * fact) +
                " steps, more than " + std::to_string(o.max_work));
  for (std::size_t i = 0; i < g.nodes.size(); ++i)
    for (std::size_t j = i + 1; j < g.nodes.size(); ++j)
      if (configuration_moves(d, g.nodes[i].data(), g.nodes[j].data(), k) <= o.cap) ++g.edges;
  return g;
}

}  // namespace commap::planning
