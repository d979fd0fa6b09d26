// The minimum-change rule (internal), the reach's (ReachConfig::min_change) and the tracking tick's: among the
// configurations within the tolerance, the one that changes the arm least.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cmlarm/arm.hpp"
#include "cmlarm/factorize.hpp"

namespace cmlarm::detail {

/// Of the candidates `within` accepts, the one fewest state steps from `current` (state_steps, summed over the
/// segments; ties: the nearest to `goal`); `otherwise` when there is none.
std::vector<Index> least_change(const Arm& arm, const std::vector<Index>& current,
                                const std::vector<std::vector<Index>>& candidates, const Admissible& within,
                                const Eigen::Vector2d& goal, const std::vector<Index>& otherwise);

}  // namespace cmlarm::detail
