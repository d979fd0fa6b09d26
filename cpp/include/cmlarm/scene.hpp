// Obstacles in a planar arm's plane and the capsule test of a pose against them.
//
// A scene is a link radius r and shapes: circles (a centre, a radius), boxes (a centre, a width and a
// height, a rotation in radians about the centre), floors (everything below a height, `center.y()`: the arm's
// base stands on it, so the first link's end at the base is not tested against it), and cuboids: a box in 3D seen from the plane (the plane
// arm of a 3D arm among boxes, scene3d.hpp), its centre at `center` in the plane and `offset` along the
// plane's normal, its axes the columns of `frame` in the plane's coordinates (u, v, normal), its half sizes
// `half`. A link is the segment between two consecutive joints
// thickened by r (a capsule); a pose touches a shape when some link's segment comes within r of it (a floor:
// a joint beyond the base; a link lying on a floor has its centre line r above it), so its
// clearance, the least of (segment-to-shape distance - r) over links and shapes, is <= 0. Distances are exact:
// a segment's to a circle is its distance to the centre less the radius; to a box, 0 when it crosses the box,
// else the least of its end points' distances to the box and the box's corners' to it (two disjoint convex
// shapes are nearest at a vertex of one); to a cuboid, the exact 3D distance (segment_box_distance); to a floor,
// the height of the segment's lower end over it. A shape's bounding circle rejects far links first (a floor's
// is infinite: never).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

enum class ShapeKind { Circle, Box, Floor, Cuboid };

struct Shape {
  ShapeKind kind = ShapeKind::Circle;
  Eigen::Vector2d center{0.0, 0.0};       ///< a floor's height is center.y() (its x is 0)
  double radius = 1.0;                   ///< a circle's
  Eigen::Vector2d size{1.0, 1.0};        ///< a box's width (along its x before the rotation) and height
  double angle = 0.0;                    ///< a box's rotation, radians, counter-clockwise about its centre
  double offset = 0.0;                   ///< a cuboid's centre's distance along the plane's normal
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();  ///< a cuboid's axes (columns) in (u, v, normal)
  Eigen::Vector3d half{0.5, 0.5, 0.5};   ///< a cuboid's half sizes along its axes
};

/// The distance from the point p to the segment ab (2D or 3D points).
template <class V>
double point_segment_distance(const V& p, const V& a, const V& b) {
  const V ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// The exact distance from the segment ab to the box [-half, half] (a, b in the box's frame): the squared
/// distance is convex and, between the parameters where a coordinate crosses a face, a quadratic in the
/// segment's parameter, minimized on each piece in closed form.
double segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& half);
/// True when `m` is a rotation: finite, orthonormal columns within 1e-9, determinant +1.
bool is_rotation(const Eigen::Matrix3d& m);

/// Throws std::invalid_argument naming `name` and the field unless the centre, angle and offset are finite,
/// the radius or sizes finite and > 0, and a cuboid's frame a rotation (is_rotation); a floor's height finite
/// (its centre's x 0).
void check_shape(const Shape& s, const std::string& name);
/// The distance from the point p to the shape (0 inside it).
double point_distance(const Shape& s, const Eigen::Vector2d& p);
/// The distance from the segment ab to the shape (0 when they touch or overlap).
double segment_distance(const Shape& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
/// The distance from link k (the segment ab; k = 0 starts at the base) to the shape: segment_distance, but a
/// floor's from the first link is its end's (the base stands on the floor).
double link_distance(const Shape& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b, Index k);

/// The share of an arm's reach below which a motion's checks are not packed: see sample_step.
constexpr double kSampleFraction = 1e-3;
/// The farthest a point of the arm moves between two poses checked along a motion: the link radius, but at least
/// kSampleFraction of the arm's reach (so that a link radius of 1e-12 does not ask for 10^12 checks a motion).
inline double sample_step(double link_radius, double reach) { return std::max(link_radius, kSampleFraction * reach); }

class Scene {
 public:
  Scene() = default;
  /// Throws unless link_radius is finite and >= 0 and every shape passes check_shape ("obstacles[i]").
  Scene(double link_radius, std::vector<Shape> shapes);
  double link_radius() const { return link_radius_; }
  const std::vector<Shape>& shapes() const { return shapes_; }
  bool empty() const { return shapes_.empty(); }
  /// The least clearance of a pose's links (joints: 2 x (n + 1), the base first): +inf with no shapes.
  double clearance(const Eigen::Matrix2Xd& joints) const;
  /// The first shape (index) some link of the pose touches, or -1: clearance > 0 exactly when it is -1.
  Index first_contact(const Eigen::Matrix2Xd& joints) const;
  bool free(const Eigen::Matrix2Xd& joints) const { return first_contact(joints) < 0; }

 private:
  double link_radius_ = 0.0;
  std::vector<Shape> shapes_;
  std::vector<double> bound_;  ///< each shape's bounding circle's radius about its centre (a floor's: inf)
};

}  // namespace cmlarm
