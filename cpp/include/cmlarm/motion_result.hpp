// What a motion of the controller did, the part a reach (ReachResult) and a tracking tick (TrackResult) share:
// how it ended (ReachStatus) and why, the target and the point aimed at, the configurations before and after,
// the trajectory played and its schedule, and where the end effector ended.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

/// How a reach or a tick ended.
enum class ReachStatus {
  Reached,          ///< within the tolerance of the target
  BeyondTolerance,  ///< the target is within the bounds, but the best configuration found ends farther (a hole, or the rim)
  OutOfReach,       ///< beyond the bounds (or inside the inner radius): aimed at the nearest point within them
  BelowFloor,       ///< a constrained arm's target below the floor: aimed at the nearest point above it
  Blocked           ///< no admissible configuration, no plan or no valid schedule: the arm stays
};
const char* to_string(ReachStatus s);

/// The fields of a reach's and a tick's result. The trajectory is the played-together sequence of
/// configurations, one per step, from start to indices (segments that arrived earlier hold still).
struct MotionResult {
  bool success = false;  ///< status is Reached
  ReachStatus status = ReachStatus::Blocked;
  std::string reason;    ///< what happened, in words
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  /// the point factorized (a reach) or tracked (a tick): the target, or the nearest point within the bounds
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();
  bool used_nearest = false;                   ///< aim is not the target
  std::vector<Index> start;                    ///< the configuration before the motion
  std::vector<Index> indices;                  ///< the final configuration
  std::vector<std::vector<Index>> trajectory;  ///< configurations played together, from start to indices
  /// "parallel", "sequential 2 0 1" (the order kept the limits or missed the obstacles), "round the obstacles
  /// (...)" (the CMLs blocked where the arm would collide) or "detour (...)" (the search's path); "none" or ""
  /// when the arm stayed
  std::string schedule;
  Eigen::Vector2d end_effector = Eigen::Vector2d::Zero();
  double displacement = 0.0;  ///< of the end effector from the target (not the aim)
};

}  // namespace cmlarm
