// The controller's motions round obstacles, when no schedule of the segments' plans is free: the segments'
// CMLs with the states and moves that collide blocked, one segment after another (around), and the A* search
// over the product of the segments' graphs (detour).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "cmlarm/controller.hpp"

namespace cmlarm {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

struct Controller::Rounds {
  std::vector<Cml<c64>> cmls;  // copies: the blocks are the motion's own, the arm's CMLs stay as they are
  /// Per segment and configuration of the others (a mixed-radix key, the segment's own digit 0): the states
  /// (nodes) and moves (edges) that collide there, not blocked already. Not kept when keys would overflow.
  struct Blocks {
    std::vector<Index> nodes, edges;  // ascending
  };
  std::unordered_map<std::uint64_t, Blocks> blocks;
  bool keyed = true;
  /// The blocked plans made: (the blocks' key, start, goal) -> the plan's nodes, or its reason when it failed.
  struct Planned {
    std::vector<Index> nodes;
    std::string failure;
  };
  std::map<std::tuple<std::uint64_t, Index, Index>, Planned> plans;
};

std::shared_ptr<Controller::Rounds> Controller::make_rounds() { return std::make_shared<Rounds>(); }

Controller::Motion Controller::around(const std::vector<Index>& goal, Rounds* rounds) const {
  const auto began = Clock::now();
  const Index n = arm_->num_segments();
  const bool limits = limited(arm_->spec());
  Rounds local;
  Rounds& w = rounds ? *rounds : local;
  if (w.cmls.empty()) {
    for (Index k = 0; k < n; ++k) w.cmls.push_back(arm_->cml(k).snapshot());
    double product = static_cast<double>(n);
    for (Index k = 0; k < n; ++k) product *= static_cast<double>(w.cmls[static_cast<std::size_t>(k)].num_nodes());
    w.keyed = product < 9e18;
  }
  const auto clear = [&](const std::vector<Index>& c) {
    return (!limits || arm_->valid(c)) && scene_.free(arm_->joints(c));
  };
  // The states and moves of segment k that collide with the others where they stand in `at`.
  std::uint64_t key = 0;  // blocks_of's last key
  const auto blocks_of = [&](Index k, const std::vector<Index>& at) -> const Rounds::Blocks& {
    const auto uk = static_cast<std::size_t>(k);
    key = 0;
    for (Index j = 0; j < n; ++j)
      key = key * static_cast<std::uint64_t>(w.cmls[static_cast<std::size_t>(j)].num_nodes()) +
            static_cast<std::uint64_t>(j == k ? 0 : at[static_cast<std::size_t>(j)]);
    key = key * static_cast<std::uint64_t>(n) + static_cast<std::uint64_t>(k);
    if (w.keyed) {
      const auto it = w.blocks.find(key);
      if (it != w.blocks.end()) return it->second;
    }
    const Cml<c64>& cml = w.cmls[uk];
    Rounds::Blocks b;
    std::vector<Index> c = at;
    std::vector<char> shut(static_cast<std::size_t>(cml.num_nodes()), 0);
    for (Index j = 0; j < cml.num_nodes(); ++j) {  // (where k stands is clear: the motion got there)
      c[uk] = j;
      shut[static_cast<std::size_t>(j)] = cml.node_blocked(j) || !clear(c);
      if (shut[static_cast<std::size_t>(j)] && !cml.node_blocked(j)) b.nodes.push_back(j);
    }
    // A move between two clear poses is clear one way when it is the other (the same poses are sampled, its
    // ends aside): each link checked once.
    std::vector<Index> from = at, to = at;
    std::vector<signed char> free_move(static_cast<std::size_t>(cml.num_edges()), -1);
    for (Index e = 0; e < cml.num_edges(); ++e) {
      const Edge& ed = cml.edges()[static_cast<std::size_t>(e)];
      if (cml.edge_blocked(e) || shut[static_cast<std::size_t>(ed.from)] || shut[static_cast<std::size_t>(ed.to)]) continue;
      const Index r = cml.reverse_edge(e);
      if (r >= 0 && free_move[static_cast<std::size_t>(r)] >= 0) {
        free_move[static_cast<std::size_t>(e)] = free_move[static_cast<std::size_t>(r)];
      } else {
        from[uk] = ed.from, to[uk] = ed.to;
        free_move[static_cast<std::size_t>(e)] = motion_free(from, to) ? 1 : 0;
      }
      if (!free_move[static_cast<std::size_t>(e)]) b.edges.push_back(e);
    }
    if (!w.keyed) {
      w.plans.clear();  // one entry, replaced: its plans go with it
      return w.blocks[key = 0] = std::move(b);
    }
    return w.blocks[key] = std::move(b);
  };
  Motion m;
  std::string why;
  // Two orders of trying the segments (from the base out, and from the tip in): in each round the first
  // segment whose CML, blocked where the pose or the move collides given where the others stand, plans to
  // its goal moves there; until every segment is there, or none can move. The shorter motion of the two.
  for (const bool from_tip : {false, true}) {
    std::vector<Index> cur = current_;
    std::vector<std::vector<Index>> traj{cur}, paths(static_cast<std::size_t>(n));
    for (Index k = 0; k < n; ++k) paths[static_cast<std::size_t>(k)] = {cur[static_cast<std::size_t>(k)]};
    std::string order;
    Index nodes_blocked = 0, edges_blocked = 0;
    bool stuck = false;
    while (cur != goal && !stuck) {
      stuck = true;
      for (Index i = 0; i < n && stuck; ++i) {
        const Index k = from_tip ? n - 1 - i : i;
        const auto uk = static_cast<std::size_t>(k);
        if (cur[uk] == goal[uk]) continue;
        if (since(began) > config_.detour_seconds) {  // the first order's motion, if it found one
          if (m.trajectory.empty()) m.failure = "it ran for detour_seconds = " + show(config_.detour_seconds) + " s";
          return m;
        }
        const Rounds::Blocks& b = blocks_of(k, cur);
        if (w.cmls[uk].node_blocked(goal[uk]) || std::binary_search(b.nodes.begin(), b.nodes.end(), goal[uk])) {
          why = "segment " + show(k) + "'s goal collides where the others stand";
          continue;
        }
        const std::vector<Index> nodes = b.nodes, edges = b.edges;
        const auto planned = w.plans.find({key, cur[uk], goal[uk]});
        const Rounds::Planned& plan = planned != w.plans.end() ? planned->second : [&]() -> const Rounds::Planned& {
          struct Blocked {  // the copy's blocks, lifted however the plan ends
            Cml<c64>& cml;
            const std::vector<Index>&nodes, &edges;
            ~Blocked() { cml.set_blocked(nodes, edges, false); }
          } blocked{w.cmls[uk], nodes, edges};
          blocked.cml.set_blocked(nodes, edges, true);
          const Plan<c64> p = blocked.cml.plan(cur[uk], goal[uk], config_.plan);
          return w.plans[{key, cur[uk], goal[uk]}] = p.arrived() ? Rounds::Planned{p.nodes, ""} : Rounds::Planned{{}, p.reason};
        }();
        if (!plan.failure.empty()) {
          why = "segment " + show(k) + "'s CML: " + plan.failure;
          continue;
        }
        for (std::size_t t = 1; t < plan.nodes.size(); ++t) {  // each step a free pose reached by a free move
          cur[uk] = plan.nodes[t];
          traj.push_back(cur);
          paths[uk].push_back(cur[uk]);
        }
        order += (order.empty() ? "" : ", ") + show(k);
        nodes_blocked += static_cast<Index>(nodes.size());
        edges_blocked += static_cast<Index>(edges.size());
        stuck = false;
      }
    }
    if (!stuck && (m.trajectory.empty() || traj.size() < m.trajectory.size())) {  // the shorter of the two
      m.trajectory = std::move(traj);
      m.segment_paths = std::move(paths);
      m.schedule = "round the obstacles (the CMLs blocked where the arm would collide, one segment after another: " +
                   order + "; " + show(nodes_blocked) + (nodes_blocked == 1 ? " state and " : " states and ") +
                   show(edges_blocked) + (edges_blocked == 1 ? " move" : " moves") + " blocked, " +
                   show(static_cast<Index>(m.trajectory.size()) - 1) + " steps)";
    }
  }
  if (m.trajectory.empty()) m.failure = "none could move on: " + why;
  return m;
}

Controller::Motion Controller::detour(const std::vector<Index>& goal, const Admissible& alternative) const {
  const auto began = Clock::now();
  const Index n = arm_->num_segments();
  const bool limits = limited(arm_->spec());
  Motion m;
  std::vector<Index> sizes(static_cast<std::size_t>(n));
  std::vector<std::vector<std::vector<Index>>> next(static_cast<std::size_t>(n));
  std::vector<std::vector<Index>> to_goal(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) {
    const auto& c = arm_->cml(k);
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
    if (to_goal[uk][static_cast<std::size_t>(current_[uk])] < 0 && !alternative) {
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
  const std::uint64_t start = key(current_), target = key(goal);
  seen[start] = {0, start};
  open.emplace(heuristic(current_), 0, start);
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
    const bool full = static_cast<Index>(seen.size()) >= config_.detour_nodes;
    if (full || ((expanded & 63) == 0 && since(began) > config_.detour_seconds)) {
      m.failure = "no path clear of the obstacles found within the search's budget: " +
                  (full ? "it holds detour_nodes = " + show(config_.detour_nodes) + " configurations"
                        : "it ran for detour_seconds = " + show(config_.detour_seconds) + " s") +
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
        if ((limits && !arm_->valid(d)) || !scene_.free(arm_->joints(d)) || !motion_free(c, d)) continue;
        seen[h] = {g + 1, at};
        open.emplace(g + 1 + heuristic(d), g + 1, h);
      }
  }
  m.failure = "no path clear of the obstacles: the search through the product of the segments' graphs ran out of "
              "configurations (" + show(expanded) + " expanded)";
  return m;
}

}  // namespace cmlarm
