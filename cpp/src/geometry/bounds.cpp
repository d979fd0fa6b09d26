#include "cmlarm/bounds.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/pi.hpp"

namespace cmlarm {

namespace {

/// The angle of [start, start + span] nearest to theta (on the circle); theta itself when inside.
double nearest_in_range(double theta, double start, double span) {
  const double off = std::remainder(theta - start - span / 2, 2 * kPi);  // from the middle, in [-pi, pi]
  return start + span / 2 + std::clamp(off, -span / 2, span / 2);
}

/// Does the segment turn all the way round (a ring, or a range of 2 pi)?
bool full_circle(const Segment& g) { return g.ring || g.span >= 2 * kPi - 1e-12; }

/// p projected onto the closed segment a-b.
Eigen::Vector2d project_on_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0) return a;
  return a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab;
}

}  // namespace

Bounds::Bounds(const ArmSpec& spec) : floor_(spec.constrained) {
  double longest = 0;
  for (const auto& g : spec.segments) {
    outer_ += g.length;
    longest = std::max(longest, g.length);
    disk_ = disk_ && full_circle(g);
  }
  inner_ = disk_ ? std::max(0.0, 2 * longest - outer_) : 0.0;
  if (disk_ && !floor_) return;
  // The support point of the Minkowski sum of the segments' arcs in each of 720 directions: the
  // vertices of the hull, counter-clockwise.
  constexpr Index kDirections = 720;
  std::vector<Eigen::Vector2d> poly;
  for (Index i = 0; i < kDirections; ++i) {
    const double theta = 2 * kPi * static_cast<double>(i) / kDirections;
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    for (const auto& g : spec.segments) {
      const double a = full_circle(g) ? theta : nearest_in_range(theta, g.start, g.span);
      v += g.length * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    if (poly.empty() || (v - poly.back()).norm() > 1e-12) poly.push_back(v);
  }
  if (poly.size() > 1 && (poly.front() - poly.back()).norm() <= 1e-12) poly.pop_back();
  if (floor_) {  // clip at y >= 0 (one step of Sutherland-Hodgman)
    std::vector<Eigen::Vector2d> clipped;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& a = poly[i];
      const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
      if (a.y() >= 0) clipped.push_back(a);
      if ((a.y() >= 0) != (b.y() >= 0))  // the crossing, on the floor exactly
        clipped.emplace_back(a.x() + (b.x() - a.x()) * (a.y() / (a.y() - b.y())), 0.0);
    }
    poly = clipped;
  }
  hull_.resize(2, static_cast<Index>(poly.size()));
  for (std::size_t i = 0; i < poly.size(); ++i) hull_.col(static_cast<Index>(i)) = poly[i];
}

bool Bounds::contains(const Eigen::Vector2d& p) const {
  if (!p.allFinite()) return false;
  const double r = std::hypot(p.x(), p.y());  // overflow-safe for any finite target
  if (r < inner_ - 1e-12) return false;
  if (disk_ && !floor_) return r <= outer_ + 1e-12;
  const Index k = hull_.cols();
  if (k < 3) return false;
  if (floor_ && p.y() < -1e-9) return false;  // the floor's own tolerance (Arm::violation)
  // The hull's edges are chords of its boundary: allow 1e-4 of the reach (the chords of 720 directions
  // sag by less than 4e-5 of it, measured on the constrained preset's table).
  const double sag = 1e-4 * outer_;
  for (Index i = 0; i < k; ++i) {
    const Eigen::Vector2d a = hull_.col(i), b = hull_.col((i + 1) % k);
    const double len = (b - a).norm();
    if (len == 0) continue;
    const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    if (cross < -sag * len) return false;
  }
  return true;
}

Eigen::Vector2d Bounds::nearest(const Eigen::Vector2d& p) const {
  if (!p.allFinite()) fail("point", "is (" + show(p.x()) + ", " + show(p.y()) + "); coordinates must be finite");
  if (contains(p)) return p;
  const double r = std::hypot(p.x(), p.y());
  if (disk_ && !floor_) {  // the annulus inner_ <= |p| <= outer_
    const Eigen::Vector2d dir = r > 0 ? Eigen::Vector2d(p / r) : Eigen::Vector2d(1, 0);
    return dir * std::clamp(r, inner_, outer_);
  }
  // A far target (beyond a million reaches) is brought in along its direction first, so that the
  // squared distances below cannot overflow; its nearest hull point is then the same to within 1e-6.
  const Eigen::Vector2d t = r > 1e6 * outer_ ? Eigen::Vector2d(p / r * (1e6 * outer_)) : p;
  Eigen::Vector2d best = hull_.col(0);
  for (Index i = 0; i < hull_.cols(); ++i) {
    const Eigen::Vector2d q = project_on_segment(t, hull_.col(i), hull_.col((i + 1) % hull_.cols()));
    if ((q - t).squaredNorm() < (best - t).squaredNorm()) best = q;
  }
  if (best.norm() < inner_) best = (r > 0 ? Eigen::Vector2d(p / r) : Eigen::Vector2d(1, 0)) * inner_;
  return best;
}

}  // namespace cmlarm
