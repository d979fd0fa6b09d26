#include "cmlarm/arm.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "cmlarm/interrupt.hpp"
#include "common/pi.hpp"

namespace cmlarm {

namespace {

/// Orientation of the triangle (a, b, c): +1 counter-clockwise, -1 clockwise, 0 collinear.
int orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double v = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  const double scale = 1e-12 * (1.0 + (b - a).squaredNorm() + (c - a).squaredNorm());
  return v > scale ? 1 : (v < -scale ? -1 : 0);
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return p.x() >= std::min(a.x(), b.x()) - 1e-12 && p.x() <= std::max(a.x(), b.x()) + 1e-12 &&
         p.y() >= std::min(a.y(), b.y()) - 1e-12 && p.y() <= std::max(a.y(), b.y()) + 1e-12;
}

/// Do the closed segments a-b and c-d share a point?
bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4 && o1 && o2 && o3 && o4) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

/// spec, once check_spec has passed.
const ArmSpec& checked(const ArmSpec& spec) {
  check_spec(spec);
  return spec;
}

}  // namespace

/// The workspace table of attainable(), filled once.
struct Arm::Table {
  std::once_flag once;
  Eigen::Matrix2Xd points;
  std::vector<char> valid;
};

Arm::Arm(ArmSpec spec)
    : spec_(checked(spec)), encoder_(spec_.d, 2, spec_.seed, spec_.bandwidth), books_([&] {
        std::vector<Matrix<c64>> states;
        for (std::size_t k = 0; k < spec_.segments.size(); ++k) {
          const Segment& g = spec_.segments[k];
          try {
            cmls_.push_back(g.ring ? ring_cml<c64>(encoder_, g.states, g.length, g.start)
                                   : linear_cml<c64>(encoder_, g.states, g.length, g.start, g.start + g.span));
          } catch (const std::invalid_argument& err) {  // the CML's "states: ..." said of this segment
            throw std::invalid_argument("segments[" + show(k) + "]." + err.what());
          }
          states.push_back(cmls_.back().states());
        }
        return Codebooks<c64>(std::move(states));
      }()),
      bounds_(spec_),
      table_(std::make_shared<Table>()) {}

const Cml<c64>& Arm::cml(Index k) const {
  if (k < 0 || k >= num_segments()) fail("k", "is " + show(k) + "; segments are 0.." + show(num_segments() - 1));
  return cmls_[static_cast<std::size_t>(k)];
}
Cml<c64>& Arm::cml(Index k) {
  if (k < 0 || k >= num_segments()) fail("k", "is " + show(k) + "; segments are 0.." + show(num_segments() - 1));
  return cmls_[static_cast<std::size_t>(k)];
}

double Arm::reach() const {
  double r = 0;
  for (const auto& g : spec_.segments) r += g.length;
  return r;
}

std::vector<Index> Arm::sizes() const {
  std::vector<Index> s;
  for (const auto& g : spec_.segments) s.push_back(g.states);
  return s;
}

std::vector<double> Arm::lengths() const {
  std::vector<double> l;
  for (const auto& g : spec_.segments) l.push_back(g.length);
  return l;
}

bool Arm::any_blocked() const {
  return std::any_of(cmls_.begin(), cmls_.end(), [](const Cml<c64>& c) { return c.any_blocked(); });
}

namespace {
/// The kernel of the encoder at `distance` in `directions` evenly spaced directions, by `acceptance`.
Eigen::ArrayXd kernel_around(const Encoder& encoder, double distance, Acceptance acceptance, int directions) {
  if (!(std::isfinite(distance) && distance >= 0)) fail("distance", "is " + show(distance) + "; must be finite and >= 0");
  // The product of a configuration's states is the encoding of its end effector, so its similarity
  // with the target's encoding is this basis's own kernel at their displacement.
  const Eigen::MatrixXd& u = encoder.phases();
  const double scale = 2 * kPi * distance / encoder.bandwidth();
  Eigen::ArrayXd out(directions);
  for (int i = 0; i < directions; ++i) {
    const double theta = 2 * kPi * i / directions;
    const Eigen::ArrayXd phase = scale * (std::cos(theta) * u.col(0) + std::sin(theta) * u.col(1)).array();
    const double re = phase.cos().mean(), im = phase.sin().mean();
    out(i) = acceptance == Acceptance::Real ? re : std::hypot(re, im);
  }
  return out;
}
}  // namespace

double Arm::similarity_at(double distance, Acceptance acceptance) const {
  return kernel_around(encoder_, distance, acceptance, 72).maxCoeff();
}

double Arm::similarity_within(double distance, Acceptance acceptance) const {
  return kernel_around(encoder_, distance, acceptance, 360).minCoeff();
}

void Arm::check_indices(const std::vector<Index>& indices, const std::string& name) const { books_.check_indices(indices, name); }

Eigen::VectorXd Arm::angles(const std::vector<Index>& indices) const {
  check_indices(indices, "indices");
  Eigen::VectorXd a(num_segments());
  for (Index k = 0; k < num_segments(); ++k) a(k) = cmls_[static_cast<std::size_t>(k)].node_angles()(indices[static_cast<std::size_t>(k)]);
  return a;
}

Eigen::Matrix2Xd Arm::joints(const std::vector<Index>& indices) const {
  const Eigen::VectorXd a = angles(indices);
  Eigen::Matrix2Xd j = Eigen::Matrix2Xd::Zero(2, num_segments() + 1);
  for (Index k = 0; k < num_segments(); ++k)
    j.col(k + 1) = j.col(k) + spec_.segments[static_cast<std::size_t>(k)].length * Eigen::Vector2d(std::cos(a(k)), std::sin(a(k)));
  return j;
}

Eigen::Vector2d Arm::end_effector(const std::vector<Index>& indices) const {
  // joints()' last column, summed in the same order (the same doubles), with no allocation: the tracking
  // tick asks it of thousands of candidates
  check_indices(indices, "indices");
  Eigen::Vector2d e = Eigen::Vector2d::Zero();
  for (Index k = 0; k < num_segments(); ++k) {
    const double a = cmls_[static_cast<std::size_t>(k)].node_angles()(indices[static_cast<std::size_t>(k)]);
    e += spec_.segments[static_cast<std::size_t>(k)].length * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  return e;
}

std::string Arm::joint_violation(const Eigen::VectorXd& a) const {
  double previous = 0;  // the previous segment's joint frame (the plane's angle 0 before the first)
  for (Index k = 0; k < num_segments(); ++k) {
    const Segment& g = spec_.segments[static_cast<std::size_t>(k)];
    const double frame = a(k) - g.bend;
    if (joint_limited(g)) {
      const double off = std::remainder(frame - previous - (g.joint_start + g.joint_span / 2), kTwoPi);
      if (std::abs(off) > g.joint_span / 2 + 1e-9)
        return "joint " + show(k) + " is at " + show_short(std::remainder(frame - previous, kTwoPi)) + " rad, outside its range [" +
               show_short(g.joint_start) + ", " + show_short(g.joint_start + g.joint_span) + "]";
    }
    previous = frame;
  }
  return "";
}

std::string Arm::violation(const std::vector<Index>& indices) const {
  if (!limited(spec_)) {
    check_indices(indices, "indices");
    return "";
  }
  const Eigen::VectorXd angles_now = angles(indices);
  const std::string joint = joint_violation(angles_now);
  if (!joint.empty() || !spec_.constrained) return joint;
  const Eigen::Matrix2Xd j = joints(indices);
  for (Index k = 1; k < j.cols(); ++k)
    if (j(1, k) < -1e-9) return "joint " + show(k) + " is below the floor (height " + show(j(1, k)) + ")";
  const Index n = num_segments();
  const Eigen::VectorXd& a = angles_now;
  for (Index k = 1; k < n; ++k) {  // adjacent segments folded back onto each other
    const double rel = std::remainder(a(k) - a(k - 1), 2 * kPi);
    if (std::abs(std::abs(rel) - kPi) < 1e-9) return "segments " + show(k - 1) + " and " + show(k) + " fold onto each other";
  }
  for (Index s = 0; s < n; ++s)
    for (Index t = s + 2; t < n; ++t)
      if (segments_meet(j.col(s), j.col(s + 1), j.col(t), j.col(t + 1)))
        return "segments " + show(s) + " and " + show(t) + " cross";
  return "";
}

bool Arm::valid(const std::vector<Index>& indices) const { return violation(indices).empty(); }

std::vector<Index> Arm::unflatten(Index i) const {
  if (i < 0 || static_cast<double>(i) >= books_.configurations())
    fail("i", "is " + show(i) + "; flat indices are 0.." + show(books_.configurations() - 1));
  std::vector<Index> idx(static_cast<std::size_t>(num_segments()));
  for (Index k = num_segments() - 1; k >= 0; --k) {
    const Index m = spec_.segments[static_cast<std::size_t>(k)].states;
    idx[static_cast<std::size_t>(k)] = i % m;
    i /= m;
  }
  return idx;
}

const Arm::Table& Arm::table() const {
  const double total = books_.configurations();
  if (total > kMaxTable)
    fail("segments", "give " + show(total) + " configurations; the workspace table is capped at " + show(kMaxTable) +
                         " (it is an opt-in tool: reaching never needs it)");
  std::call_once(table_->once, [&] {
    const Index count = static_cast<Index>(total);
    table_->points.resize(2, count);
    table_->valid.assign(static_cast<std::size_t>(count), 1);
    for (Index i = 0; i < count; ++i) {
      if ((i & 0xFFFF) == 0) poll_interrupt();
      const auto idx = unflatten(i);
      table_->points.col(i) = end_effector(idx);
      if (limited(spec_)) table_->valid[static_cast<std::size_t>(i)] = valid(idx);
    }
  });
  return *table_;
}

const Eigen::Matrix2Xd& Arm::attainable() const { return table().points; }

const std::vector<char>& Arm::valid_mask() const { return table().valid; }

std::vector<Index> Arm::nearest_configuration(const Eigen::Vector2d& target) const {
  if (!target.allFinite()) fail("target", "must be finite");
  const Table& t = table();
  Index best = -1;
  double best_d = 0;
  for (Index i = 0; i < t.points.cols(); ++i) {
    if (!t.valid[static_cast<std::size_t>(i)]) continue;
    const double dd = (t.points.col(i) - target).squaredNorm();
    if (best < 0 || dd < best_d) best = i, best_d = dd;
  }
  if (best < 0) fail("segments", "admit no valid configuration");
  return unflatten(best);
}

}  // namespace cmlarm
