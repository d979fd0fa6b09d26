// Round the obstacles by the CMLs (around.hpp): each segment in turn planned in a copy of its CML blocked where
// the arm would collide, given where the others stand.
#include "controller/around.hpp"

#include <algorithm>
#include <chrono>

namespace cmlarm::detail {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

Motion around(const MotionContext& ctx, const std::vector<Index>& goal, AroundCache* cache) {
  const auto began = Clock::now();
  const Index n = ctx.arm.num_segments();
  const bool limits = limited(ctx.arm.spec());
  AroundCache local;
  AroundCache& w = cache ? *cache : local;
  if (w.cmls.empty()) {
    for (Index k = 0; k < n; ++k) w.cmls.push_back(ctx.arm.cml(k).snapshot());
    double product = static_cast<double>(n);
    for (Index k = 0; k < n; ++k) product *= static_cast<double>(w.cmls[static_cast<std::size_t>(k)].num_nodes());
    w.keyed = product < 9e18;
  }
  const auto clear = [&](const std::vector<Index>& c) {
    return (!limits || ctx.arm.valid(c)) && ctx.scene.free(ctx.arm.joints(c));
  };
  // The states and moves of segment k that collide with the others where they stand in `at`.
  std::uint64_t key = 0;  // blocks_of's last key
  const auto blocks_of = [&](Index k, const std::vector<Index>& at) -> const AroundCache::Blocks& {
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
    AroundCache::Blocks b;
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
        free_move[static_cast<std::size_t>(e)] = motion_free(ctx, from, to) ? 1 : 0;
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
    std::vector<Index> cur = ctx.current;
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
        if (seconds_since(began) > ctx.config.detour_seconds) {  // the first order's motion, if it found one
          if (m.trajectory.empty()) m.failure = "it ran for detour_seconds = " + show(ctx.config.detour_seconds) + " s";
          return m;
        }
        const AroundCache::Blocks& b = blocks_of(k, cur);
        if (w.cmls[uk].node_blocked(goal[uk]) || std::binary_search(b.nodes.begin(), b.nodes.end(), goal[uk])) {
          why = "segment " + show(k) + "'s goal collides where the others stand";
          continue;
        }
        const std::vector<Index> nodes = b.nodes, edges = b.edges;
        const auto planned = w.plans.find({key, cur[uk], goal[uk]});
        const AroundCache::Planned& plan = planned != w.plans.end() ? planned->second : [&]() -> const AroundCache::Planned& {
          struct Blocked {  // the copy's blocks, lifted however the plan ends
            Cml<c64>& cml;
            const std::vector<Index>&nodes, &edges;
            ~Blocked() { cml.set_blocked(nodes, edges, false); }
          } blocked{w.cmls[uk], nodes, edges};
          blocked.cml.set_blocked(nodes, edges, true);
          const Plan<c64> p = blocked.cml.plan(cur[uk], goal[uk], ctx.config.plan);
          return w.plans[{key, cur[uk], goal[uk]}] = p.arrived() ? AroundCache::Planned{p.nodes, ""} : AroundCache::Planned{{}, p.reason};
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

}  // namespace cmlarm::detail
