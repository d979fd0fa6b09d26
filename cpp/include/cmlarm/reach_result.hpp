// What one reach did: the motion's fields (motion_result.hpp: how it ended, the aim, the configurations, the
// trajectory played, where the end effector ended), and the reach's own: the settings, the factorization and
// each segment's plan.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cmlarm/factorize_result.hpp"
#include "cmlarm/motion_result.hpp"
#include "cmlarm/reach_config.hpp"

namespace cmlarm {

/// What one reach did.
struct ReachResult : MotionResult {
  std::vector<double> lengths;                      ///< the arm's segment lengths
  ReachConfig config;                               ///< the settings used
  double threshold_start = 0, threshold_floor = 0;  ///< the acceptance thresholds derived from the tolerance
  FactorizeResult factorization;                    ///< the factorization used; inits and iterations count all attempts
  Index attempts = 0;                               ///< factorizations run (1 + retries used)
  std::vector<std::vector<Index>> segment_paths;    ///< each CML's node sequence
  Eigen::Matrix2Xd end_effector_path;               ///< 2 x trajectory.size()
};

}  // namespace cmlarm
