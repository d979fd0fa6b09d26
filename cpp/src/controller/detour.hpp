// The detour search (internal; motion.hpp's move_to calls it for a reach): the fewest single-state steps round
// the obstacles, by A* over the product of the segments' CML graphs.
#pragma once

#include <vector>

#include "controller/motion.hpp"

namespace cmlarm::detail {

/// With obstacles, when neither a schedule of the plans nor around() is free, or around()'s motion is more than
/// 1.2x the fewest steps (each segment's hops, the obstacles ignored): the fewest single-state steps (one segment
/// along one available edge of its CML's graph at a time) from the current configuration to goal through free
/// poses and free motions, by A* over the product of the segments' graphs (the heuristic: the sum of each
/// segment's hops to its goal state, so the path found is a shortest), within config.detour_seconds and
/// config.detour_nodes expansions; failure says why when there is none within them. A configuration that
/// `alternative` accepts (another within the tolerance) ends the search too, where the goal cannot be got to.
Motion detour(const MotionContext& at, const std::vector<Index>& goal, const Admissible& alternative = {});

}  // namespace cmlarm::detail
