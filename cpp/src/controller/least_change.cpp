// The minimum-change rule (least_change.hpp).
#include "controller/least_change.hpp"

#include <limits>

#include "cmlarm/local_search.hpp"

namespace cmlarm::detail {

std::vector<Index> least_change(const Arm& arm, const std::vector<Index>& current,
                                const std::vector<std::vector<Index>>& candidates, const Admissible& within,
                                const Eigen::Vector2d& goal, const std::vector<Index>& otherwise) {
  std::vector<bool> ring;
  for (const auto& s : arm.spec().segments) ring.push_back(s.ring);
  const auto sizes = arm.sizes();
  std::vector<Index> best = otherwise;
  Index fewest = std::numeric_limits<Index>::max();
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates) {
    if (!within(c)) continue;
    const double dist = (arm.end_effector(c) - goal).norm();
    const Index steps = state_steps(c, current, sizes, ring);
    if (steps < fewest || (steps == fewest && dist < nearest)) best = c, fewest = steps, nearest = dist;
  }
  return best;
}

}  // namespace cmlarm::detail
