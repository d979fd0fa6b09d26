// The geometric bounds of an arm's workspace: what geometry says of where the end effector can be,
// without enumerating configurations.
#pragma once

#include <Eigen/Core>

#include "cmlarm/arm_spec.hpp"

namespace cmlarm {

/// Where the end effector of the continuous arm (every angle of each segment's range) can be, as far
/// as geometry tells without enumerating configurations: inside the convex hull of the chain's
/// workspace (from its support function, sum_k l_k max over the range of cos(a - theta)), above the floor
/// for a constrained arm, and outside the inner radius max(0, 2 max_k l_k - sum_k l_k) of a chain of
/// full rings. Inside these bounds a point may still be a hole of the discrete or constrained arm;
/// that is for the factorizer to find out. The hull is a polygon of 720 support points; contains()
/// allows 1e-4 of the reach outside it, for the chords between them.
class Bounds {
 public:
  explicit Bounds(const ArmSpec& spec);
  bool contains(const Eigen::Vector2d& p) const;
  /// The nearest point within the bounds (p itself when contains(p)).
  Eigen::Vector2d nearest(const Eigen::Vector2d& p) const;
  double outer_radius() const { return outer_; }
  double inner_radius() const { return inner_; }
  /// The hull's vertices, counter-clockwise (2 x k), clipped at the floor for a constrained arm.
  const Eigen::Matrix2Xd& hull() const { return hull_; }

 private:
  Eigen::Matrix2Xd hull_;
  double outer_ = 0, inner_ = 0;
  bool disk_ = true;   // every segment a full ring: the hull is the disk of radius outer_
  bool floor_ = false;
};

}  // namespace cmlarm
