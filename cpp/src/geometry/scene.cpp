// Scene: shapes, their distances to points and segments, the capsule test of a pose (scene.hpp).
#include "cmlarm/scene.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cmlarm/check.hpp"

namespace cmlarm {

namespace {

/// The point p in the box's own frame (its centre at the origin, its sides along the axes).
Eigen::Vector2d to_box(const Shape& s, const Eigen::Vector2d& p) {
  const double c = std::cos(s.angle), sn = std::sin(s.angle);
  const Eigen::Vector2d q = p - s.center;
  return {c * q.x() + sn * q.y(), -sn * q.x() + c * q.y()};
}

double point_box(const Eigen::Vector2d& q, const Eigen::Vector2d& half) {
  return (q.cwiseAbs() - half).cwiseMax(0.0).norm();
}

/// Does the segment ab (box frame) cross the box [-half, half]? (Liang-Barsky clipping.)
bool segment_crosses_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& half) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int k = 0; k < 2; ++k) {
    if (d(k) == 0.0) {
      if (a(k) < -half(k) || a(k) > half(k)) return false;
      continue;
    }
    double lo = (-half(k) - a(k)) / d(k), hi = (half(k) - a(k)) / d(k);
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo), t1 = std::min(t1, hi);
    if (t0 > t1) return false;
  }
  return true;
}

/// The point (p, 0) of the plane in a cuboid's own frame.
Eigen::Vector3d to_cuboid(const Shape& s, const Eigen::Vector2d& p) {
  return s.frame.transpose() * Eigen::Vector3d(p.x() - s.center.x(), p.y() - s.center.y(), -s.offset);
}

}  // namespace

double segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& half) {
  const Eigen::Vector3d d = b - a;
  double cuts[8];  // the parameters where a coordinate meets a face, with 0 and 1
  int n = 0;
  cuts[n++] = 0.0, cuts[n++] = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d(k) == 0.0) continue;
    for (double side : {-half(k), half(k)}) {
      const double t = (side - a(k)) / d(k);
      if (t > 0.0 && t < 1.0) cuts[n++] = t;
    }
  }
  for (int i = 1; i < n; ++i)  // at most eight: insertion sort (std::sort's unrolling trips GCC's bounds warning)
    for (int j = i; j > 0 && cuts[j - 1] > cuts[j]; --j) std::swap(cuts[j - 1], cuts[j]);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i + 1 < n; ++i) {
    const double t0 = cuts[i], t1 = cuts[i + 1], mid = 0.5 * (t0 + t1);
    // on [t0, t1] each coordinate is beyond the same face (or within the slab) throughout: its excess is
    // alpha + beta t, linear, and the squared distance sum (alpha + beta t)^2 a quadratic
    double sab = 0.0, sbb = 0.0;
    Eigen::Vector3d alpha = Eigen::Vector3d::Zero(), beta = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const double p = a(k) + mid * d(k);
      if (p > half(k)) alpha(k) = a(k) - half(k), beta(k) = d(k);
      else if (p < -half(k)) alpha(k) = a(k) + half(k), beta(k) = d(k);
      sab += alpha(k) * beta(k), sbb += beta(k) * beta(k);
    }
    const double t = sbb > 0 ? std::clamp(-sab / sbb, t0, t1) : t0;
    best = std::min(best, (alpha + t * beta).squaredNorm());
  }
  return std::sqrt(best);
}

bool is_rotation(const Eigen::Matrix3d& m) {
  return m.allFinite() && (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9 &&
         m.determinant() > 0;
}

void check_shape(const Shape& s, const std::string& name) {
  if (s.kind == ShapeKind::Floor) {
    if (!std::isfinite(s.center.y())) fail(name + ".height", "is " + show(s.center.y()) + "; must be finite");
    if (s.center.x() != 0.0) fail(name + ".center", "is a floor's height only: its x must be 0");
    return;
  }
  if (!s.center.allFinite()) fail(name + ".center", "is (" + show(s.center.x()) + ", " + show(s.center.y()) + "); must be finite");
  if (s.kind == ShapeKind::Circle) {
    if (!(std::isfinite(s.radius) && s.radius > 0)) fail(name + ".radius", "is " + show(s.radius) + "; must be finite and > 0");
  } else if (s.kind == ShapeKind::Cuboid) {
    if (!(s.half.allFinite() && s.half.minCoeff() > 0))
      fail(name + ".half", "is " + show_entries(s.half) + "; all three must be finite and > 0");
    if (!std::isfinite(s.offset)) fail(name + ".offset", "is " + show(s.offset) + "; must be finite");
    if (!is_rotation(s.frame)) fail(name + ".frame", "must be a rotation (orthonormal columns, determinant 1)");
  } else {
    if (!(s.size.allFinite() && s.size.minCoeff() > 0))
      fail(name + ".size", "is (" + show(s.size.x()) + ", " + show(s.size.y()) + "); both must be finite and > 0");
    if (!std::isfinite(s.angle)) fail(name + ".angle", "is " + show(s.angle) + "; must be finite");
  }
}

double point_distance(const Shape& s, const Eigen::Vector2d& p) {
  if (s.kind == ShapeKind::Circle) return std::max(0.0, (p - s.center).norm() - s.radius);
  if (s.kind == ShapeKind::Floor) return std::max(0.0, p.y() - s.center.y());
  if (s.kind == ShapeKind::Cuboid) return (to_cuboid(s, p).cwiseAbs() - s.half).cwiseMax(0.0).norm();
  return point_box(to_box(s, p), 0.5 * s.size);
}

double segment_distance(const Shape& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  if (s.kind == ShapeKind::Circle) return std::max(0.0, point_segment_distance(s.center, a, b) - s.radius);
  if (s.kind == ShapeKind::Floor) return std::max(0.0, std::min(a.y(), b.y()) - s.center.y());
  if (s.kind == ShapeKind::Cuboid) return segment_box_distance(to_cuboid(s, a), to_cuboid(s, b), s.half);
  const Eigen::Vector2d half = 0.5 * s.size, qa = to_box(s, a), qb = to_box(s, b);
  if (segment_crosses_box(qa, qb, half)) return 0.0;
  double d = std::min(point_box(qa, half), point_box(qb, half));
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) d = std::min(d, point_segment_distance(Eigen::Vector2d(sx * half.x(), sy * half.y()), qa, qb));
  return d;
}

double link_distance(const Shape& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b, Index k) {
  return s.kind == ShapeKind::Floor && k == 0 ? point_distance(s, b) : segment_distance(s, a, b);
}

Scene::Scene(double link_radius, std::vector<Shape> shapes) : link_radius_(link_radius), shapes_(std::move(shapes)) {
  if (!(std::isfinite(link_radius_) && link_radius_ >= 0))
    fail("link_radius", "is " + show(link_radius_) + "; must be finite and >= 0");
  for (std::size_t i = 0; i < shapes_.size(); ++i) {
    check_shape(shapes_[i], "obstacles[" + show(i) + "]");
    const Shape& s = shapes_[i];  // a cuboid's in-plane distance to its centre is at most its 3D one
    bound_.push_back(s.kind == ShapeKind::Circle  ? s.radius
                     : s.kind == ShapeKind::Box   ? 0.5 * s.size.norm()
                     : s.kind == ShapeKind::Floor ? std::numeric_limits<double>::infinity()  // never rejected far
                                                  : s.half.norm());
  }
}

double Scene::clearance(const Eigen::Matrix2Xd& joints) const {
  double least = std::numeric_limits<double>::infinity();
  for (Index k = 0; k + 1 < joints.cols(); ++k)
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      const Eigen::Vector2d a = joints.col(k), b = joints.col(k + 1);
      const double far = point_segment_distance(shapes_[i].center, a, b) - bound_[i];  // the bounding circle's distance
      least = std::min(least, (far > least + link_radius_ ? far : link_distance(shapes_[i], a, b, k)) - link_radius_);
    }
  return least;
}

Index Scene::first_contact(const Eigen::Matrix2Xd& joints) const {
  for (std::size_t i = 0; i < shapes_.size(); ++i)
    for (Index k = 0; k + 1 < joints.cols(); ++k) {
      const Eigen::Vector2d a = joints.col(k), b = joints.col(k + 1);
      if (point_segment_distance(shapes_[i].center, a, b) - bound_[i] > link_radius_) continue;  // too far to touch
      if (link_distance(shapes_[i], a, b, k) <= link_radius_) return static_cast<Index>(i);
    }
  return -1;
}

}  // namespace cmlarm
