// What one tracking tick did (Controller::track): the motion's fields (motion_result.hpp), and the tick's own:
// how the configuration the minimum-change rule chose was found, what moved and how long the tick took.
#pragma once

#include <string>

#include "cmlarm/motion_result.hpp"

namespace cmlarm {

/// What one tick did. Its status: Reached (within the tolerance), BeyondTolerance, OutOfReach / BelowFloor (the
/// aim is the nearest point within the bounds), Blocked (nothing admissible: the arm stays).
struct TrackResult : MotionResult {
  Index tick = 0;               ///< the controller's ticks before this one
  double tolerance = 0.0;       ///< the distance from the aim a configuration had to be within
  double similarity = 0.0;      ///< of the chosen configuration's product with the encoded aim
  double threshold = 0.0;       ///< the similarity the local search accepted at
  /// How the configuration was found: "local" (near the current configuration), "global" (by the
  /// factorizer), "nearest" (nothing within the tolerance: the nearest admissible configuration seen),
  /// "none" (blocked: the arm stays).
  std::string search = "none";
  Index radius = -1;            ///< local: state steps of the neighbourhood it was found in
  Index candidates = 0;         ///< configurations the local search scored
  Index inits = 0;              ///< initializations of the global factorizer (0: it did not run)
  bool budget_exhausted = false;  ///< the deadline ended the search: the best found so far
  Index state_steps = 0;        ///< state steps from start to indices, summed over segments
  Index max_jump = 0;           ///< the largest of them
  double latency_s = 0.0;       ///< the tick's wall time, from the call to its return
  /// The CPU time the calling thread spent in the tick (the compute, without time the thread waited or was
  /// descheduled: on a shared machine wall times carry the scheduler's quanta); 0 where the platform has no
  /// per-thread clock.
  double cpu_s = 0.0;
};

}  // namespace cmlarm
