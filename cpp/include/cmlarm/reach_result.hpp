// What one reach did: how it ended (ReachStatus), the aim, the factorization, the plans, the
// trajectory played and where the end effector ended.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmlarm/factorize_result.hpp"
#include "cmlarm/reach_config.hpp"

namespace cmlarm {

/// How a reach ended.
enum class ReachStatus {
  Reached,          ///< within the tolerance of the target
  BeyondTolerance,  ///< the target is within the bounds, but the best configuration found ends farther (a hole, or the rim)
  OutOfReach,       ///< beyond the bounds (or inside the inner radius): aimed at the nearest point within them
  BelowFloor,       ///< a constrained arm's target below the floor: aimed at the nearest point above it
  Blocked           ///< no admissible configuration, no plan or no valid schedule: the arm stays
};
const char* to_string(ReachStatus s);

/// What one reach did. The trajectory is the played-together sequence of configurations, one per
/// step, from the start to the final configuration (segments that arrived earlier hold still).
struct ReachResult {
  bool success = false;
  ReachStatus status = ReachStatus::Blocked;
  std::string reason;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();  ///< the point factorized: the target, or the nearest point within the bounds
  bool used_nearest = false;                      ///< aim is not the target
  std::vector<double> lengths;                    ///< the arm's segment lengths
  ReachConfig config;                             ///< the settings used
  double threshold_start = 0, threshold_floor = 0;  ///< the acceptance thresholds derived from the tolerance
  std::vector<Index> start;
  std::vector<Index> indices;      ///< the final configuration
  FactorizeResult factorization;   ///< the factorization used; inits and iterations count all attempts
  Index attempts = 0;              ///< factorizations run (1 + retries used)
  std::vector<std::vector<Index>> segment_paths;  ///< each CML's node sequence
  std::vector<std::vector<Index>> trajectory;     ///< configurations played together
  /// "parallel", "sequential 2 0 1" (the order kept the limits or missed the obstacles), "round the obstacles
  /// (...)" (the CMLs blocked where the arm would collide) or "detour (...)" (the search's path)
  std::string schedule;
  Eigen::Matrix2Xd end_effector_path;             ///< 2 x trajectory.size()
  Eigen::Vector2d end_effector = Eigen::Vector2d::Zero();
  double displacement = 0.0;       ///< from the target (not the aim)
};

}  // namespace cmlarm
