// The controller's motions (motion.hpp): the admissibility rule, the motion check, the schedule of the plans and
// move_to.
#include "controller/motion.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cmlarm/interrupt.hpp"
#include "controller/around.hpp"
#include "controller/detour.hpp"

namespace cmlarm::detail {

namespace {

/// The configurations of playing the plans: in parallel (step t moves every segment that still has a
/// step t) when order is null, else one segment after another in that order.
std::vector<std::vector<Index>> play_plans(const std::vector<std::vector<Index>>& paths, const std::vector<std::size_t>* order) {
  const std::size_t n = paths.size();
  std::vector<std::vector<Index>> traj;
  std::vector<Index> cfg(n);
  for (std::size_t k = 0; k < n; ++k) cfg[k] = paths[k].front();
  traj.push_back(cfg);
  if (!order) {
    std::size_t longest = 0;
    for (const auto& p : paths) longest = std::max(longest, p.size());
    for (std::size_t t = 1; t < longest; ++t) {
      for (std::size_t k = 0; k < n; ++k) cfg[k] = paths[k][std::min(t, paths[k].size() - 1)];
      traj.push_back(cfg);
    }
  } else {
    for (std::size_t k : *order)
      for (std::size_t t = 1; t < paths[k].size(); ++t) {
        cfg[k] = paths[k][t];
        traj.push_back(cfg);
      }
  }
  return traj;
}

}  // namespace

Admissible admissible(const MotionContext& at) {
  const bool limits = limited(at.arm.spec()), blocks = at.arm.any_blocked(), obstacles = !at.scene.empty();
  if (!limits && !blocks && !obstacles) return {};
  // Per segment, the states its CML can get to from where it stands now (O(n + e) each); a blocked state is
  // never admissible, not even the one a segment stands on.
  std::vector<std::vector<Index>> hops;
  if (blocks)
    for (Index k = 0; k < at.arm.num_segments(); ++k) hops.push_back(at.arm.cml(k).hops_from(at.current[static_cast<std::size_t>(k)]));
  // the controller's arm and scene, which stay as they are while the reach or tick that asks runs (its lock held)
  const Arm* arm = &at.arm;
  const Scene* scene = &at.scene;
  return [arm, scene, limits, obstacles, hops = std::move(hops)](const std::vector<Index>& idx) {
    for (std::size_t k = 0; k < hops.size(); ++k)
      if (hops[k][static_cast<std::size_t>(idx[k])] < 0 || arm->cml(static_cast<Index>(k)).node_blocked(idx[k])) return false;
    if (limits && !arm->valid(idx)) return false;
    return !obstacles || scene->free(arm->joints(idx));  // the pose clear of every obstacle
  };
}

bool motion_free(const MotionContext& at, const std::vector<Index>& a, const std::vector<Index>& b) {
  const Eigen::VectorXd qa = at.arm.angles(a), qb = at.arm.angles(b);
  const auto& segs = at.arm.spec().segments;
  Eigen::VectorXd turn = qb - qa;
  double sweep = 0;  // the farthest any point of the arm moves: each link's vector turns by |turn_k|
  for (Index k = 0; k < turn.size(); ++k) {
    if (segs[static_cast<std::size_t>(k)].ring) turn(k) = std::remainder(turn(k), 2 * M_PI);  // the way a ring steps
    sweep += segs[static_cast<std::size_t>(k)].length * std::abs(turn(k));
  }
  const Index samples = std::max<Index>(1, static_cast<Index>(std::ceil(sweep / sample_step(at.scene.link_radius(), at.arm.reach()))));
  poll_interrupt();
  Eigen::Matrix2Xd joints = Eigen::Matrix2Xd::Zero(2, turn.size() + 1);
  for (Index s = 1; s <= samples; ++s) {
    const Eigen::VectorXd q = qa + turn * (static_cast<double>(s) / static_cast<double>(samples));
    for (Index k = 0; k < q.size(); ++k)
      joints.col(k + 1) = joints.col(k) + segs[static_cast<std::size_t>(k)].length * Eigen::Vector2d(std::cos(q(k)), std::sin(q(k)));
    if (!at.scene.free(joints)) return false;
  }
  return true;
}

Schedule schedule(const MotionContext& at, const std::vector<std::vector<Index>>& paths) {
  const std::size_t n = paths.size();
  auto all_valid = [&](const std::vector<std::vector<Index>>& traj) {
    if (!std::all_of(traj.begin(), traj.end(), [&](const auto& c) { return at.arm.valid(c); })) return false;
    if (at.scene.empty()) return true;
    for (std::size_t t = 1; t < traj.size(); ++t)
      if (!motion_free(at, traj[t - 1], traj[t])) return false;
    return true;
  };
  auto traj = play_plans(paths, nullptr);
  if (all_valid(traj)) return {std::move(traj), "parallel"};
  if (n <= 6) {  // every sequential order (n! <= 720)
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    do {
      traj = play_plans(paths, &order);
      if (all_valid(traj)) {
        std::string name = "sequential";
        for (std::size_t k : order) name += " " + show(k);
        return {std::move(traj), name};
      }
    } while (std::next_permutation(order.begin(), order.end()));
  }
  return {{}, "none"};
}

Motion move_to(const MotionContext& at, const std::vector<Index>& goal, Round round, const Admissible& alternative,
               AroundCache* cache) {
  Motion m;
  // Each segment's CML plans from its current state to the desired one; all of them in parallel.
  for (Index k = 0; k < at.arm.num_segments(); ++k) {
    const auto plan = at.arm.cml(k).plan(at.current[static_cast<std::size_t>(k)], goal[static_cast<std::size_t>(k)], at.config.plan);
    if (!plan.arrived()) {
      m.failure = "segment " + show(k) + " cannot get there: " + plan.reason;
      m.segment_paths.clear();
      return m;
    }
    m.segment_paths.push_back(plan.nodes);
  }
  Schedule s = schedule(at, m.segment_paths);
  m.trajectory = std::move(s.trajectory);
  m.schedule = std::move(s.name);
  const auto steps = [](const Motion& x) { return static_cast<Index>(x.trajectory.size()) - 1; };
  // Is the CMLs' motion within 1.2x of the fewest steps any motion could take (each segment's hops to its goal
  // along its CML's graph, the obstacles ignored)? (Every hop is there: it got to the goal with more blocks.)
  const auto short_enough = [&](const Motion& x) {
    Index fewest = 0;
    for (Index k = 0; k < at.arm.num_segments(); ++k)
      fewest += at.arm.cml(k).hops_from(at.current[static_cast<std::size_t>(k)])[static_cast<std::size_t>(goal[static_cast<std::size_t>(k)])];
    return steps(x) * 5 <= fewest * 6;
  };
  if (m.trajectory.empty() && !at.scene.empty() && round == Round::Cmls) {  // a tick's: however long
    Motion d = around(at, goal, cache);
    if (d.failure.empty()) return d;
    m.failure = "no schedule of the segment plans keeps the arm clear of the obstacles, nor do the CMLs with the "
                "colliding states blocked (" + d.failure + ")";
  } else if (m.trajectory.empty() && !at.scene.empty() && round == Round::CmlsAndSearch) {
    Motion d = around(at, goal, cache);  // the CMLs with the colliding states blocked, one segment after another
    // Taken when short enough; otherwise the shorter of it and the shortest path, if the search finds that
    // within its budget.
    if (d.failure.empty() && short_enough(d)) return d;
    const Motion cml_motion = d;
    d = detour(at, goal);  // to the factorizer's configuration first: the shortest path there
    if (cml_motion.failure.empty()) return d.failure.empty() && steps(d) < steps(cml_motion) ? d : cml_motion;
    const std::string cmls = cml_motion.failure;
    if (d.failure.empty()) return d;
    if (alternative && d.failure.find("ran out") != std::string::npos) {  // walled off: any other within the tolerance
      d = detour(at, goal, alternative);
      if (d.failure.empty()) return d;
    }
    m.failure = "no schedule of the segment plans keeps the arm clear of the obstacles, nor do the CMLs with the "
                "colliding states blocked (" + cmls + "), and " + d.failure;
  } else if (m.trajectory.empty() && !at.scene.empty())
    m.failure = "no schedule of the segment plans (in parallel, or one segment after another) keeps every pose of the "
                "motion clear of the obstacles" + std::string(limited(at.arm.spec()) ? " and within the arm's limits" : "");
  else if (m.trajectory.empty())
    m.failure = at.arm.spec().constrained
                    ? "no schedule of the segment plans keeps the arm off the floor and uncrossed"
                    : "no schedule of the segment plans keeps every joint within its range (the states are the links' "
                      "own angles: moving one link turns the next joint)";
  return m;
}

}  // namespace cmlarm::detail
