// The tracking tick's settings: its budget and how far it searches near the current configuration
// before it goes global (Controller::track).
#pragma once

#include <limits>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

struct TrackConfig {
  /// Wall-clock budget of one tick in seconds (inf: none). When it runs out the tick takes the best
  /// admissible configuration found so far and says so (TrackResult::budget_exhausted); the tick returns
  /// within the budget plus one factorizer iteration, one plan and one schedule.
  double deadline = std::numeric_limits<double>::infinity();
  /// The local search scores at most this many configurations (about 1 us each at d = 1024: radius 3 around
  /// 12 segments holds 2,312; radius 14 around 3 segments, 3,800), ...
  Index max_candidates = 4096;
  /// ... and looks at most this many state steps away. 16: on the tuning paths the paper's arm sometimes
  /// needs 9-11 steps, which a radius of 8 left to the global factorizer (more steps, 3-20 ms a tick).
  Index max_radius = 16;
  /// When nothing near the current configuration is within the tolerance, run the global factorizer
  /// (warm: from the current configuration) and move its answer towards the current configuration
  /// while it stays within the tolerance.
  bool global_search = true;
};

/// Throws unless deadline > 0 (inf allowed), max_candidates in 1..10^6, max_radius in 0..64.
void check_config(const TrackConfig& c);

}  // namespace cmlarm
