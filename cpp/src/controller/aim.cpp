// Where a target leads (aim.hpp).
#include "controller/aim.hpp"

#include <cmath>

namespace cmlarm::detail {

void check_target_point(const Eigen::Vector2d& target) {
  if (!target.allFinite())
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); coordinates must be finite");
  if (std::hypot(target.x(), target.y()) > kMaxTargetDistance)
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); farther than " + kMaxTargetDistanceText +
                       " from the base");
}

Aim classify(const Arm& arm, const Eigen::Vector2d& t) {
  const Bounds& b = arm.bounds();
  const double from_base = std::hypot(t.x(), t.y());
  Aim a;
  a.point = b.nearest(t);
  a.used_nearest = a.point != t;
  if (arm.spec().constrained && t.y() < 0) {
    a.status = ReachStatus::BelowFloor;
    a.reason = "the target is below the floor (y = " + show_short(t.y()) + "); aiming at the nearest point above it";
  } else if (from_base < b.inner_radius()) {
    a.status = ReachStatus::OutOfReach;
    a.reason = "the target is " + show_short(from_base) + " from the base, inside the inner radius " +
               show_short(b.inner_radius()) + "; aiming at the nearest point outside it";
  } else if (a.used_nearest && from_base <= arm.reach()) {
    a.status = ReachStatus::OutOfReach;
    a.reason = "the target is outside the arm's bounds (the hull of its joint ranges; " + show_short(from_base) +
               " from the base, reach " + show_short(arm.reach()) + "); aiming at the nearest point within them";
  } else if (a.used_nearest) {
    a.status = ReachStatus::OutOfReach;
    a.reason = "the target is beyond the arm's reach (" + show_short(from_base) + " from the base, reach " +
               show_short(arm.reach()) + "); aiming at the nearest point within it";
  }
  return a;
}

void take_aim(MotionResult& r, const Aim& a) {
  r.aim = a.point;
  r.used_nearest = a.used_nearest;
  r.status = a.status;
  r.reason = a.reason;
}

}  // namespace cmlarm::detail
