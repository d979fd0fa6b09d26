// Where a target leads (internal), the first step of a reach and of a tick: the target checked, then classified
// against the arm's bounds: the point to factorize (the target, or the nearest point within the bounds) and the
// status that follows from the bounds alone.
#pragma once

#include <Eigen/Core>
#include <string>

#include "cmlarm/arm.hpp"
#include "cmlarm/motion_result.hpp"

namespace cmlarm::detail {

struct Aim {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  bool used_nearest = false;
  ReachStatus status = ReachStatus::Reached;  ///< provisional when Reached: decided by the configuration found
  std::string reason;
};

/// Throws unless the target is finite and within kMaxTargetDistance of the base.
void check_target_point(const Eigen::Vector2d& target);

/// The aim at a target: below a constrained arm's floor, inside the inner radius, outside the hull of the joint
/// ranges or beyond the reach, the nearest point within the bounds, with the reason.
Aim classify(const Arm& arm, const Eigen::Vector2d& target);

/// Copies what the bounds tell of a target into a reach's or a tick's result.
void take_aim(MotionResult& r, const Aim& a);

}  // namespace cmlarm::detail
