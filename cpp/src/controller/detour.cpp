// The detour search (detour.hpp): A* over the product of the segments' CML graphs, through free poses and free
// motions.
#include "controller/detour.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <queue>
#include <tuple>
#include <unordered_map>

namespace cmlarm::detail {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_searching(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

Motion detour(const MotionContext& ctx, const std::vector<Index>& goal, const Admissible& alternative) {
  const auto began = Clock::now();
  const Index n = ctx.arm.num_segments();
  const bool limits = limited(ctx.arm.spec());
  Motion m;
  std::vector<Index> sizes(static_cast<std::size_t>(n));
  std::vector<std::vector<std::vector<Index>>> next(static_cast<std::size_t>(n));
  std::vector<std::vector<Index>> to_goal(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) {
    const auto& c = ctx.arm.cml(k);
    const auto uk = static_cast<std::size_t>(k);
    sizes[uk] = c.num_nodes();
    next[uk].assign(static_cast<std::size_t>(sizes[uk]), {});
    std::vector<Edge> back;
    for (Index e = 0; e < c.num_edges(); ++e) {
      const Edge& ed = c.edges()[static_cast<std::size_t>(e)];
      if (!c.edge_available(e) || c.node_blocked(ed.from)) continue;
      next[uk][static_cast<std::size_t>(ed.from)].push_back(ed.to);
      back.push_back(Edge{ed.to, ed.from});
    }
    to_goal[uk] = bfs_hops(sizes[uk], back, goal[uk]);
    if (to_goal[uk][static_cast<std::size_t>(ctx.current[uk])] < 0 && !alternative) {
      m.failure = "segment " + show(k) + " cannot get to state " + show(goal[uk]) + " along its CML's graph";
      return m;
    }
  }
  // configurations as mixed-radix keys (the product of 12 segments of 4,096 states would overflow: such arms
  // are refused below, which no preset is)
  double product = 1;
  for (Index s : sizes) product *= static_cast<double>(s);
  if (product > 9e18) {
    m.failure = "the product of the segments' graphs is too large to search (" + show(product) + " configurations)";
    return m;
  }
  const auto key = [&](const std::vector<Index>& c) {
    std::uint64_t h = 0;
    for (std::size_t k = 0; k < c.size(); ++k) h = h * static_cast<std::uint64_t>(sizes[k]) + static_cast<std::uint64_t>(c[k]);
    return h;
  };
  const auto decode = [&](std::uint64_t h) {
    std::vector<Index> c(static_cast<std::size_t>(n));
    for (Index k = n - 1; k >= 0; --k) {
      const auto size = static_cast<std::uint64_t>(sizes[static_cast<std::size_t>(k)]);
      c[static_cast<std::size_t>(k)] = static_cast<Index>(h % size);
      h /= size;
    }
    return c;
  };
  const Index far = 4 * kMaxNodes;  // a state that cannot get to its goal: searched last (for an alternative)
  const auto heuristic = [&](const std::vector<Index>& c) {
    Index total = 0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const Index h = to_goal[k][static_cast<std::size_t>(c[k])];
      total += h < 0 ? far : h;
    }
    return total;
  };
  struct Visit {
    Index g;
    std::uint64_t parent;
  };
  std::unordered_map<std::uint64_t, Visit> seen;
  using Entry = std::tuple<Index, Index, std::uint64_t>;  // f, g, key: the smallest f first
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const std::uint64_t start = key(ctx.current), target = key(goal);
  seen[start] = {0, start};
  open.emplace(heuristic(ctx.current), 0, start);
  Index expanded = 0;
  while (!open.empty()) {
    const auto [f, g, at] = open.top();
    open.pop();
    if (g > seen[at].g) continue;  // a stale entry
    if (at == target || (alternative && alternative(decode(at)))) {
      std::vector<std::vector<Index>> path;
      for (std::uint64_t h = at;; h = seen[h].parent) {
        path.push_back(decode(h));
        if (h == start) break;
      }
      std::reverse(path.begin(), path.end());
      m.segment_paths.assign(static_cast<std::size_t>(n), {});
      for (Index k = 0; k < n; ++k)
        for (const auto& c : path)
          if (m.segment_paths[static_cast<std::size_t>(k)].empty() || m.segment_paths[static_cast<std::size_t>(k)].back() != c[static_cast<std::size_t>(k)])
            m.segment_paths[static_cast<std::size_t>(k)].push_back(c[static_cast<std::size_t>(k)]);
      m.schedule = "detour (" + show(static_cast<Index>(path.size()) - 1) + " single-state steps through the product graph, " +
                   show(expanded) + " configurations expanded)";
      m.trajectory = std::move(path);
      return m;
    }
    ++expanded;
    const bool full = static_cast<Index>(seen.size()) >= ctx.config.detour_nodes;
    if (full || ((expanded & 63) == 0 && seconds_searching(began) > ctx.config.detour_seconds)) {
      m.failure = "no path clear of the obstacles found within the search's budget: " +
                  (full ? "it holds detour_nodes = " + show(ctx.config.detour_nodes) + " configurations"
                        : "it ran for detour_seconds = " + show(ctx.config.detour_seconds) + " s") +
                  " (" + show(expanded) + " expanded)";
      return m;
    }
    const std::vector<Index> c = decode(at);
    for (Index k = 0; k < n; ++k)
      for (Index to : next[static_cast<std::size_t>(k)][static_cast<std::size_t>(c[static_cast<std::size_t>(k)])]) {
        if (to_goal[static_cast<std::size_t>(k)][static_cast<std::size_t>(to)] < 0 && !alternative) continue;
        std::vector<Index> d = c;
        d[static_cast<std::size_t>(k)] = to;
        const std::uint64_t h = key(d);
        const auto it = seen.find(h);
        if (it != seen.end() && it->second.g <= g + 1) continue;
        if ((limits && !ctx.arm.valid(d)) || !ctx.scene.free(ctx.arm.joints(d)) || !motion_free(ctx, c, d)) continue;
        seen[h] = {g + 1, at};
        open.emplace(g + 1 + heuristic(d), g + 1, h);
      }
  }
  m.failure = "no path clear of the obstacles: the search through the product of the segments' graphs ran out of "
              "configurations (" + show(expanded) + " expanded)";
  return m;
}

}  // namespace cmlarm::detail
