// Scene3D: spheres and boxes about a 3D arm, the 3D capsule test, the planar scene of a plane (scene3d.hpp).
#include "cmlarm/scene3d.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cmlarm/check.hpp"

namespace cmlarm {

void check_solid(const Solid& s, const std::string& name) {
  const auto field = [&name](const char* f) { return name.empty() ? std::string(f) : name + "." + f; };
  if (!s.center.allFinite()) fail(field("center"), "is " + show_entries(s.center) + "; must be finite");
  if (s.kind == SolidKind::Sphere) {
    if (!(std::isfinite(s.radius) && s.radius > 0)) fail(field("radius"), "is " + show(s.radius) + "; must be finite and > 0");
    return;
  }
  if (!(s.size.allFinite() && s.size.minCoeff() > 0))
    fail(field("size"), "is " + show_entries(s.size) + "; all three must be finite and > 0");
  if (!is_rotation(s.rotation)) fail(field("rotation"), "must be a rotation (orthonormal columns, determinant 1)");
}

double segment_distance(const Solid& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (s.kind == SolidKind::Sphere) return std::max(0.0, point_segment_distance(s.center, a, b) - s.radius);
  const Eigen::Matrix3d rt = s.rotation.transpose();
  return segment_box_distance(rt * (a - s.center), rt * (b - s.center), 0.5 * s.size);
}

Scene3D::Scene3D(double link_radius, std::vector<Solid> solids) : link_radius_(link_radius), solids_(std::move(solids)) {
  if (!(std::isfinite(link_radius_) && link_radius_ >= 0))
    fail("link_radius", "is " + show(link_radius_) + "; must be finite and >= 0");
  if (!solids_.empty() && link_radius_ <= 0)
    fail("link_radius", "is 0 with obstacles; a base's turn is sampled so that no point moves more than the link "
                        "radius between checks, which needs a radius > 0");
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    check_solid(solids_[i], "obstacles[" + show(i) + "]");
    bound_.push_back(solids_[i].kind == SolidKind::Sphere ? solids_[i].radius : 0.5 * solids_[i].size.norm());
  }
}

Eigen::VectorXd Scene3D::distances(const Eigen::Matrix3Xd& points) const {
  Eigen::VectorXd out = Eigen::VectorXd::Constant(static_cast<Index>(solids_.size()), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    const Solid& s = solids_[i];
    for (Index k = 0; k + 1 < points.cols(); ++k) {
      const Eigen::Vector3d a = points.col(k), b = points.col(k + 1);
      const double d = s.kind == SolidKind::Sphere ? point_segment_distance(s.center, a, b) - s.radius : segment_distance(s, a, b);
      out(static_cast<Index>(i)) = std::min(out(static_cast<Index>(i)), d - link_radius_);
    }
  }
  return out;
}

Index Scene3D::first_contact(const Eigen::Matrix3Xd& points) const {
  for (std::size_t i = 0; i < solids_.size(); ++i)
    for (Index k = 0; k + 1 < points.cols(); ++k) {
      const Eigen::Vector3d a = points.col(k), b = points.col(k + 1);
      if (point_segment_distance(solids_[i].center, a, b) - bound_[i] > link_radius_) continue;  // too far to touch
      if (segment_distance(solids_[i], a, b) <= link_radius_) return static_cast<Index>(i);
    }
  return -1;
}

Scene3D::Plane Scene3D::plane_scene(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v) const {
  if (!(origin.allFinite() && std::abs(u.norm() - 1) <= 1e-9 && std::abs(v.norm() - 1) <= 1e-9 && std::abs(u.dot(v)) <= 1e-9))
    fail("plane", "must be a finite origin and two orthogonal unit vectors u, v");
  const Eigen::Vector3d n = u.cross(v);
  Eigen::Matrix3d to_plane;  // rows: the plane's axes u, v and its normal
  to_plane.row(0) = u.transpose(), to_plane.row(1) = v.transpose(), to_plane.row(2) = n.transpose();
  std::vector<Shape> shapes;
  Plane out;
  for (std::size_t i = 0; i < solids_.size(); ++i) {
    const Solid& s = solids_[i];
    const Eigen::Vector3d c = to_plane * (s.center - origin);
    Shape shape;
    shape.center = c.head<2>();
    if (s.kind == SolidKind::Sphere) {
      const double reach = s.radius + link_radius_, dp = std::abs(c.z());
      if (dp > reach) continue;  // at exactly R + r it touches, as first_contact counts
      shape.kind = ShapeKind::Circle;
      shape.radius = std::max(std::sqrt(reach * reach - dp * dp) - link_radius_, kGraze);
    } else {
      shape.kind = ShapeKind::Cuboid;
      shape.offset = c.z();
      shape.frame = to_plane * s.rotation;
      shape.half = 0.5 * s.size;
      const double depth = shape.half.dot(shape.frame.row(2).cwiseAbs().transpose());  // its reach along the normal
      if (std::abs(c.z()) - depth > link_radius_) continue;
    }
    shapes.push_back(shape);
    out.solids.push_back(static_cast<Index>(i));
  }
  out.scene = Scene(link_radius_, std::move(shapes));
  return out;
}

}  // namespace cmlarm
