// The graphs a CML is built on: rings, linear chains, random connected graphs, and hop counts.
#include <deque>
#include <numeric>

#include "cmlarm/cml.hpp"

namespace cmlarm {

std::vector<Edge> ring_edges(Index m) {
  if (m < 2) fail("m", "is " + show(m) + "; a ring needs m >= 2 states");
  std::vector<Edge> e;
  for (Index k = 0; k < m; ++k) e.push_back({k, (k + 1) % m});
  for (Index k = 0; k < m; ++k) e.push_back({(k + 1) % m, k});
  return e;
}

std::vector<Edge> linear_edges(Index m) {
  if (m < 2) fail("m", "is " + show(m) + "; a linear graph needs m >= 2 states");
  std::vector<Edge> e;
  for (Index k = 0; k + 1 < m; ++k) e.push_back({k, k + 1});
  for (Index k = 0; k + 1 < m; ++k) e.push_back({k + 1, k});
  return e;
}

std::vector<Index> bfs_hops(Index n, const std::vector<Edge>& edges, Index start) {
  require_positive_count(n, "n");
  check_edges(edges, n);
  if (start < 0 || start >= n) fail("start", "is " + show(start) + "; nodes are 0.." + show(n - 1));
  std::vector<std::vector<Index>> out(static_cast<std::size_t>(n));
  for (const auto& e : edges) out[static_cast<std::size_t>(e.from)].push_back(e.to);
  std::vector<Index> hops(static_cast<std::size_t>(n), -1);
  std::deque<Index> q{start};
  hops[static_cast<std::size_t>(start)] = 0;
  while (!q.empty()) {
    const Index i = q.front();
    q.pop_front();
    for (Index j : out[static_cast<std::size_t>(i)])
      if (hops[static_cast<std::size_t>(j)] < 0) {
        hops[static_cast<std::size_t>(j)] = hops[static_cast<std::size_t>(i)] + 1;
        q.push_back(j);
      }
  }
  return hops;
}

std::vector<Edge> random_connected_graph(Index n, Index min_degree, Index max_degree, std::uint64_t seed) {
  if (n < 2) fail("n", "is " + show(n) + "; need >= 2 nodes");
  if (min_degree < 1) fail("min_degree", "is " + show(min_degree) + "; must be >= 1");
  if (max_degree < min_degree || max_degree < 2)
    fail("max_degree", "is " + show(max_degree) + "; must be >= max(min_degree, 2)");
  Rng rng(seed);
  std::vector<Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  for (Index i = n - 1; i > 0; --i) std::swap(order[static_cast<std::size_t>(i)], order[rng.below(static_cast<std::uint64_t>(i + 1))]);
  std::vector<std::vector<char>> adj(static_cast<std::size_t>(n), std::vector<char>(static_cast<std::size_t>(n), 0));
  std::vector<Index> deg(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<Index, Index>> links;
  auto link = [&](Index a, Index b) {
    adj[a][b] = adj[b][a] = 1;
    ++deg[a], ++deg[b];
    links.emplace_back(a, b);
  };
  // A random spanning tree: each node joins a random earlier node that still has room.
  for (Index k = 1; k < n; ++k) {
    const Index a = order[static_cast<std::size_t>(k)];
    std::vector<Index> room;
    for (Index j = 0; j < k; ++j)
      if (deg[order[j]] < max_degree) room.push_back(order[j]);
    if (room.empty()) room.push_back(order[0]);
    link(a, room[rng.below(room.size())]);
  }
  // Extra links until every node has min_degree, where a partner with room exists.
  for (Index a = 0; a < n; ++a)
    while (deg[a] < min_degree) {
      std::vector<Index> room;
      for (Index b = 0; b < n; ++b)
        if (b != a && !adj[a][b] && deg[b] < max_degree) room.push_back(b);
      if (room.empty()) break;
      link(a, room[rng.below(room.size())]);
    }
  std::vector<Edge> edges;
  for (auto [a, b] : links) edges.push_back({a, b});
  for (auto [a, b] : links) edges.push_back({b, a});
  return edges;
}

}  // namespace cmlarm
