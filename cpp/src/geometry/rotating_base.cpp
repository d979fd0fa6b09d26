#include "cmlarm/rotating_base.hpp"

#include <Eigen/Geometry>  // cross
#include <cmath>

#include "cmlarm/check.hpp"
#include "cmlarm/cml.hpp"  // kMaxNodes
#include "common/pi.hpp"

namespace cmlarm {

namespace {

bool finite3(const Eigen::Vector3d& v) { return std::isfinite(v(0)) && std::isfinite(v(1)) && std::isfinite(v(2)); }

/// `angle` if the base's range holds it, else the range's end nearer to it (modulo 2 pi).
double nearest_in_range(const RotatingBase& base, double angle) {
  if (base_in_range(base, angle)) return angle;
  const double lo = std::abs(std::remainder(angle - base.start, kTwoPi));
  const double hi = std::abs(std::remainder(angle - (base.start + base.span), kTwoPi));
  return lo <= hi ? base.start : base.start + base.span;
}

}  // namespace

void check_base(const RotatingBase& base) {
  if (!finite3(base.axis)) fail("base.axis", "is " + show_entries(base.axis) + "; must be three finite numbers");
  if (!(std::abs(base.axis.norm() - 1.0) <= 1e-9))
    fail("base.axis", "is " + show_entries(base.axis) + " of length " + show(base.axis.norm()) + "; must be a unit vector");
  if (!finite3(base.origin)) fail("base.origin", "is " + show_entries(base.origin) + "; must be three finite numbers");
  if (!finite3(base.reference)) fail("base.reference", "is " + show_entries(base.reference) + "; must be three finite numbers");
  if (base.reference != Eigen::Vector3d::Zero()) {
    if (!(std::abs(base.reference.norm() - 1.0) <= 1e-9))
      fail("base.reference", "is " + show_entries(base.reference) + " of length " + show(base.reference.norm()) +
                                 "; must be a unit vector (or (0, 0, 0): picked from the axis)");
    if (!(std::abs(base.reference.dot(base.axis)) <= 1e-9))
      fail("base.reference", "is " + show_entries(base.reference) + ", at cosine " + show(base.reference.dot(base.axis)) +
                                 " to the axis " + show_entries(base.axis) + "; must be perpendicular to it");
  }
  if (!std::isfinite(base.offset)) fail("base.offset", "is " + show(base.offset) + "; must be finite");
  if (!(std::isfinite(base.shoulder(0)) && std::isfinite(base.shoulder(1))))
    fail("base.shoulder", "is (" + show(base.shoulder(0)) + ", " + show(base.shoulder(1)) + "); must be two finite numbers");
  if (!std::isfinite(base.start)) fail("base.start", "is " + show(base.start) + "; must be finite");
  if (!(std::isfinite(base.span) && base.span > 0))
    fail("base.span", "is " + show(base.span) + "; a base's range must be finite and > 0 radians (2 pi or more: a full circle)");
  if (base.states < 2 || base.states > kMaxNodes)
    fail("base.states", "is " + show(base.states) + "; need 2.." + show(kMaxNodes) + " (a CML's node limit)");
}

BaseFrame base_frame(const RotatingBase& base) {
  check_base(base);
  const Eigen::Vector3d& b = base.axis;
  Eigen::Vector3d e = base.reference;
  if (e == Eigen::Vector3d::Zero()) {
    Index i = 0;
    b.cwiseAbs().minCoeff(&i);  // the coordinate axis least parallel to b (the first of a tie)
    for (Index k = 0; k < 3; ++k)  // an axis along coordinate axis k: the next one, cyclically
      if (std::abs(b(k)) == 1.0) i = (k + 1) % 3;
    e = Eigen::Vector3d::Unit(i);
    e -= e.dot(b) * b;
    e.normalize();
  }
  return {e, b.cross(e), b};
}

bool full_circle(const RotatingBase& base) { return base.span >= kTwoPi - 1e-12; }

Eigen::VectorXd base_angles(const RotatingBase& base) {
  check_base(base);
  Eigen::VectorXd a(base.states);
  for (Index k = 0; k < base.states; ++k)
    a(k) = full_circle(base) ? base.start + kTwoPi * static_cast<double>(k) / static_cast<double>(base.states)
                             : base.start + base.span * static_cast<double>(k) / static_cast<double>(base.states - 1);
  return a;
}

double base_spacing(const RotatingBase& base) {
  return full_circle(base) ? kTwoPi / static_cast<double>(base.states) : base.span / static_cast<double>(base.states - 1);
}

bool base_in_range(const RotatingBase& base, double angle) {
  if (!std::isfinite(angle)) fail("angle", "is " + show(angle) + "; must be finite");
  if (full_circle(base)) return true;
  const double off = std::remainder(angle - (base.start + base.span / 2), kTwoPi);
  return std::abs(off) <= base.span / 2 + base_spacing(base) / 2 + 1e-12;
}

Eigen::Matrix3Xd base_lift(const RotatingBase& base, const Eigen::Matrix2Xd& points, double angle) {
  if (!std::isfinite(angle)) fail("angle", "is " + show(angle) + "; must be finite");
  require_finite(points, "points");
  const BaseFrame f = base_frame(base);
  const double c = std::cos(angle), s = std::sin(angle);
  const Eigen::Vector3d e_phi = c * f.e + s * f.n, n_phi = -s * f.e + c * f.n;
  Eigen::Matrix3Xd out(3, points.cols());
  for (Index j = 0; j < points.cols(); ++j) {
    const double u = base.shoulder(0) + points(0, j), v = base.shoulder(1) + points(1, j);
    // In this order the paper's base gives (u cos phi, u sin phi, v) to the bit.
    out.col(j) = base.origin + (u * e_phi + (base.offset * n_phi + v * f.b));
  }
  return out;
}

Eigen::Vector3d base_lift(const RotatingBase& base, const Eigen::Vector2d& point, double angle) {
  return base_lift(base, Eigen::Matrix2Xd(point), angle).col(0);
}

BaseSplit base_split(const RotatingBase& base, const Eigen::Vector3d& target) {
  if (!finite3(target)) fail("target", "is " + show_entries(target) + "; must be three finite coordinates");
  const BaseFrame f = base_frame(base);
  const Eigen::Vector3d r = target - base.origin;
  if (!(r.cwiseAbs().maxCoeff() <= kMaxTargetDistance))
    fail("target", "is " + show_entries(target) + "; farther than " + kMaxTargetDistanceText + " from the base");
  const double x = r.dot(f.e), y = r.dot(f.n), d = base.offset;
  BaseSplit out;
  out.rho = std::hypot(x, y);
  out.height = r.dot(f.b);
  const double psi = std::atan2(y, x);
  if (out.rho < std::abs(d)) {
    out.reason = "the target is " + show_short(out.rho) + " from the base's axis, nearer than the plane's offset " +
                 show_short(std::abs(d)) + ": no plane of the base passes through it";
    out.nearest = base_place(base, target, nearest_in_range(base, psi - std::copysign(kPi / 2, d)));
    return out;
  }
  const double s = d == 0.0 ? out.rho : out.rho * std::sqrt((1.0 - d / out.rho) * (1.0 + d / out.rho));  // no overflow
  const Eigen::Vector2d shoulder = base.shoulder;
  std::vector<BaseAim> planes;
  for (const int side : {1, -1}) {
    if (side == -1 && s == 0.0) break;  // one plane: the target on the axis's plane normal
    const double u = side * s;
    planes.push_back({psi - std::atan2(d, u), Eigen::Vector2d(u - shoulder(0), out.height - shoulder(1)), side});
  }
  for (const BaseAim& a : planes)
    if (base_in_range(base, a.angle)) out.aims.push_back(a);
  if (out.aims.empty()) {
    out.reason = "the base's range [" + show_short(base.start) + ", " + show_short(base.start + base.span) +
                 "] rad holds no plane through the target (its planes are at";
    for (const BaseAim& a : planes) out.reason += " " + show_short(std::remainder(a.angle, kTwoPi));
    out.reason += " rad)";
    out.nearest = base_place(base, target, nearest_in_range(base, planes[0].angle));
  }
  return out;
}

BaseAim base_place(const RotatingBase& base, const Eigen::Vector3d& target, double angle) {
  if (!finite3(target)) fail("target", "is " + show_entries(target) + "; must be three finite coordinates");
  if (!std::isfinite(angle)) fail("angle", "is " + show(angle) + "; must be finite");
  const BaseFrame f = base_frame(base);
  const Eigen::Vector3d r = target - base.origin;
  const double u = r.dot(std::cos(angle) * f.e + std::sin(angle) * f.n);
  return {angle, Eigen::Vector2d(u - base.shoulder(0), r.dot(f.b) - base.shoulder(1)), u < 0 ? -1 : 1};
}

double base_out_of_plane(const RotatingBase& base, const Eigen::Vector3d& target, double angle) {
  if (!finite3(target)) fail("target", "is " + show_entries(target) + "; must be three finite coordinates");
  if (!std::isfinite(angle)) fail("angle", "is " + show(angle) + "; must be finite");
  const BaseFrame f = base_frame(base);
  const Eigen::Vector3d r = target - base.origin;
  const double c = std::cos(angle), s = std::sin(angle);
  return std::abs(r.dot(-s * f.e + c * f.n) - base.offset);
}

}  // namespace cmlarm
