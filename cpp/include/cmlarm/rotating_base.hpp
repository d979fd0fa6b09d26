// The 3D arm's rotating base (Sec. III.E) stated generally: a base joint about any axis, and the plane of the
// planar chain parallel to that axis at a signed distance from it (the offset-plane rule, written once).
//
// Frame. The base turns about the unit `axis` b through `origin` o. At base angle 0 the chain's plane is
// spanned by `reference` e (unit, perpendicular to b: the plane's first coordinate u) and b (its second, v),
// and lies at the signed distance `offset` d along n = b x e. At base angle phi (right-handed about b), e and
// n turn to e_phi = cos(phi) e + sin(phi) n and n_phi = -sin(phi) e + cos(phi) n, and the plane point (u, v)
// is the 3D point o + u e_phi + d n_phi + v b. The chain's first joint stands at `shoulder` (u0, v0) of the
// plane: the chain's 2D point (x, y) is the plane point (u0 + x, v0 + y).
//
// Split. A target t, r = t - o, has height v = r.b and, across the axis, X = r.e, Y = r.n at distance
// rho = hypot(X, Y). A plane at distance d from the axis passes through it at two base angles, with u = +s or
// u = -s, s = sqrt(rho^2 - d^2): phi = atan2(Y, X) - atan2(d, u) (for u = +s, atan2(Y, X) - asin(d / rho)).
// A target nearer the axis than |d| lies in no plane of the base: it is out of reach.
//
// The default base (axis z through the origin, reference x, offset 0, shoulder 0, a full circle) is the
// paper's: its split is (atan2(y, x), (hypot(x, y), z)) and its lift (u cos phi, u sin phi, v), to the bit.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

/// A rotating base and the plane of the chain it turns (the header's frame).
struct RotatingBase {
  /// The base joint's axis b: a unit vector (x, y and z are (1, 0, 0), (0, 1, 0), (0, 0, 1)).
  Eigen::Vector3d axis{0.0, 0.0, 1.0};
  /// A point of the axis, in the frame targets are given in.
  Eigen::Vector3d origin{0.0, 0.0, 0.0};
  /// The direction e of base angle 0: a unit vector perpendicular to the axis; (0, 0, 0) (the default)
  /// picks one, base_frame's rule.
  Eigen::Vector3d reference{0.0, 0.0, 0.0};
  /// The signed distance d of the chain's plane from the axis, along n = b x e.
  double offset = 0.0;
  /// The chain's first joint in the plane: (u0, v0), u across, v along the axis.
  Eigen::Vector2d shoulder{0.0, 0.0};
  /// The base's range: states at start + 2 pi k / m on a full circle (span >= 2 pi), else m angles from
  /// start to start + span inclusive.
  double start = 0.0;
  double span = 6.283185307179586476925286766559;
  Index states = 64;
};

/// Throws std::invalid_argument naming the member (base.axis, base.reference, ...) unless the base is usable:
/// finite vectors, a unit axis (|norm - 1| <= 1e-9), a reference that is zero or a unit vector perpendicular to
/// the axis (1e-9), a finite offset and start, a span finite and > 0, 2..4096 states.
void check_base(const RotatingBase& base);

/// The base's frame at angle 0: e (the reference), n = b x e, b (the axis). Without a reference, e is the next
/// coordinate axis for an axis along a coordinate axis (z -> x, x -> y, y -> z, of either sign), else the
/// coordinate axis least parallel to b made perpendicular to it.
struct BaseFrame {
  Eigen::Vector3d e, n, b;
};
BaseFrame base_frame(const RotatingBase& base);

/// Does the base turn a full circle (span >= 2 pi)?
bool full_circle(const RotatingBase& base);
/// The states' angles (the base CML's node angles).
Eigen::VectorXd base_angles(const RotatingBase& base);
/// Radians between neighbouring states.
double base_spacing(const RotatingBase& base);
/// Is `angle` (modulo 2 pi) within the base's range, or within half a spacing of it?
bool base_in_range(const RotatingBase& base, double angle);

/// The chain's 2D point(s) (2 x N, e.g. Arm::joints) at base angle `angle` in 3D (3 x N): the forward
/// kinematics of the 3D arm.
Eigen::Matrix3Xd base_lift(const RotatingBase& base, const Eigen::Matrix2Xd& points, double angle);
Eigen::Vector3d base_lift(const RotatingBase& base, const Eigen::Vector2d& point, double angle);

/// One plane of the base through a target: the base angle that puts the target in it, the target's point
/// in the chain's 2D frame there, and the side of the axis (+1: u = +s, the reference side; -1: u = -s).
struct BaseAim {
  double angle = 0.0;
  Eigen::Vector2d point{0.0, 0.0};
  int side = 1;
};

/// A target split by a base: its distance rho from the axis and height along it, the planes through it
/// within the base's range (u >= 0 first; one when rho = |d|), and why there are none ("" when some). Without
/// one, `nearest` is the plane within the range nearest the target, with the target's projection on it: for
/// a target nearer the axis than |d|, the plane at u = 0 on the target's side; for planes outside the range,
/// the range's end nearer the first plane.
struct BaseSplit {
  double rho = 0.0;
  double height = 0.0;
  std::vector<BaseAim> aims;
  std::string reason;
  BaseAim nearest;
};
BaseSplit base_split(const RotatingBase& base, const Eigen::Vector3d& target);

/// The target's projection on the chain's plane at base angle `angle`, in the chain's 2D frame (side: the
/// sign of its u).
BaseAim base_place(const RotatingBase& base, const Eigen::Vector3d& target, double angle);
/// The target's distance from the chain's plane at base angle `angle` (0 at a BaseAim's angle).
double base_out_of_plane(const RotatingBase& base, const Eigen::Vector3d& target, double angle);

}  // namespace cmlarm
