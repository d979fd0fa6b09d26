#include "cmlarm/arm.hpp"
#include "cmlarm/interrupt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>

namespace cmlarm {

namespace {
constexpr double kPi = 3.141592653589793238462643383279;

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

Segment linear(double length, Index m, double start, double span) {
  Segment s;
  s.length = length;
  s.states = m;
  s.ring = false;
  s.start = start;
  s.span = span;
  return s;
}
}  // namespace

std::vector<std::string> preset_names() { return {"paper", "uniform29", "constrained", "ring<N>"}; }

ArmSpec preset(const std::string& name) {
  ArmSpec s;
  s.name = name;
  if (name == "paper" || name == "uniform29") {
    const std::vector<Index> ms = name == "paper" ? std::vector<Index>{19, 23, 29} : std::vector<Index>{29, 29, 29};
    for (Index m : ms) {
      Segment g;
      g.states = m;
      s.segments.push_back(g);
    }
    return s;
  }
  if (name == "constrained") {
    s.constrained = true;
    s.segments = {linear(1.0, 19, 0.0, kPi), linear(1.0, 23, 1.5 * kPi, kPi), linear(0.5, 29, 15.0 * kPi / 8.0, kPi / 2.0)};
    return s;
  }
  if (name.rfind("ring", 0) == 0 && name.size() > 4) {
    const std::string digits = name.substr(4);
    if (digits.find_first_not_of("0123456789") == std::string::npos && digits.size() < 4) {
      const int n = std::stoi(digits);
      if (n >= 1 && n <= 12) {
        const Index primes[] = {19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67};
        for (int k = 0; k < n; ++k) {
          Segment g;
          g.states = primes[k];
          s.segments.push_back(g);
        }
        return s;
      }
    }
  }
  fail("preset", "is '" + name + "'; known presets: paper, uniform29, constrained, ring<N> (N = 1..12)");
}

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

const ArmSpec& checked(const ArmSpec& spec) {
  if (spec.segments.empty()) fail("segments", "is empty; an arm needs at least one segment");
  if (static_cast<Index>(spec.segments.size()) > kMaxSegments)
    fail("segments", "has " + show(spec.segments.size()) + " segments; at most " + show(kMaxSegments) + " are supported");
  for (std::size_t k = 0; k < spec.segments.size(); ++k) {
    const Segment& g = spec.segments[k];
    const std::string nm = "segments[" + show(k) + "]";
    if (!(std::isfinite(g.length) && g.length > 0)) fail(nm + ".length", "is " + show(g.length) + "; must be finite and > 0");
    if (g.states < 2) fail(nm + ".states", "is " + show(g.states) + "; a segment needs m >= 2 states");
    if (!std::isfinite(g.start)) fail(nm + ".start", "is " + show(g.start) + "; must be finite");
    if (!g.ring && !(std::isfinite(g.span) && g.span > 0 && g.span <= 2 * kPi + 1e-12))
      fail(nm + ".span", "is " + show(g.span) + "; a range must be non-empty, in (0, 2 pi]");
  }
  return spec;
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

/// The workspace table of attainable(), filled once.
struct Arm::Table {
  std::once_flag once;
  Eigen::Matrix2Xd points;
  std::vector<char> valid;
};

Arm::Arm(ArmSpec spec)
    : spec_(checked(spec)), encoder_(spec_.d, 2, spec_.seed, spec_.bandwidth), books_([&] {
        std::vector<Matrix<c64>> states;
        for (const Segment& g : spec_.segments) {
          cmls_.push_back(g.ring ? ring_cml<c64>(encoder_, g.states, g.length, g.start)
                                 : linear_cml<c64>(encoder_, g.states, g.length, g.start, g.start + g.span));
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

double Arm::similarity_at(double distance, Acceptance acceptance) const {
  if (!(std::isfinite(distance) && distance >= 0)) fail("distance", "is " + show(distance) + "; must be finite and >= 0");
  // The product of a configuration's states is the encoding of its end effector, so its similarity
  // with the target's encoding is this basis's own kernel at their displacement.
  const Eigen::MatrixXd& u = encoder_.phases();
  const double scale = 2 * kPi * distance / encoder_.bandwidth();
  double best = -1;
  for (int i = 0; i < 72; ++i) {
    const double theta = 2 * kPi * i / 72.0;
    const Eigen::ArrayXd phase = scale * (std::cos(theta) * u.col(0) + std::sin(theta) * u.col(1)).array();
    const double re = phase.cos().mean(), im = phase.sin().mean();
    best = std::max(best, acceptance == Acceptance::Real ? re : std::hypot(re, im));
  }
  return best;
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

Eigen::Vector2d Arm::end_effector(const std::vector<Index>& indices) const { return joints(indices).col(num_segments()); }

std::string Arm::violation(const std::vector<Index>& indices) const {
  if (!spec_.constrained) {
    check_indices(indices, "indices");
    return "";
  }
  const Eigen::Matrix2Xd j = joints(indices);
  for (Index k = 1; k < j.cols(); ++k)
    if (j(1, k) < -1e-9) return "joint " + show(k) + " is below the floor (height " + show(j(1, k)) + ")";
  const Index n = num_segments();
  const Eigen::VectorXd a = angles(indices);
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
      if (spec_.constrained) table_->valid[static_cast<std::size_t>(i)] = valid(idx);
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

const char* to_string(ReachStatus s) {
  switch (s) {
    case ReachStatus::Reached: return "reached";
    case ReachStatus::BeyondTolerance: return "beyond_tolerance";
    case ReachStatus::OutOfReach: return "out_of_reach";
    case ReachStatus::BelowFloor: return "below_floor";
    case ReachStatus::Blocked: return "blocked";
  }
  return "unknown";
}

void check_config(const ReachConfig& c) {
  check_config(c.factorize);
  check_config(c.plan);
  if (!(std::isfinite(c.tolerance) && c.tolerance > 0)) fail("tolerance", "is " + show(c.tolerance) + "; must be finite and > 0");
  if (!(std::isfinite(c.aim) && c.aim > 0 && c.aim <= 1)) fail("aim", "is " + show(c.aim) + "; must be in (0, 1]");
  if (c.retries < 0) fail("retries", "is " + show(c.retries) + "; must be >= 0");
}

Controller::Controller(std::shared_ptr<Arm> arm, ReachConfig config, std::vector<Index> start)
    : arm_(std::move(arm)), config_(std::move(config)) {
  if (!arm_) fail("arm", "is null");
  check_config(config_);
  threshold_start_ = arm_->similarity_at(config_.aim * config_.tolerance, config_.factorize.acceptance);
  threshold_floor_ = std::min(threshold_start_, arm_->similarity_at(config_.tolerance, config_.factorize.acceptance));
  if (start.empty()) {  // rings: index 0 (stretched along +x); linear graphs: the middle of the range
    for (const auto& g : arm_->spec().segments) start.push_back(g.ring ? 0 : g.states / 2);
    const std::string why = arm_->violation(start);
    if (!why.empty()) fail("start", "is needed: the default start (index 0 of rings, the middle of ranges) is not valid: " + why);
  }
  set_current(start);
}

Controller::Controller(Arm arm, ReachConfig config, std::vector<Index> start)
    : Controller(std::make_shared<Arm>(std::move(arm)), std::move(config), std::move(start)) {}

std::vector<Index> Controller::current() const {
  const ReadLock lock(this, mutex_);
  return current_;
}

void Controller::set_current(const std::vector<Index>& indices) {
  const WriteLock lock(this, mutex_);
  arm_->check_indices(indices, "start");
  const std::string why = arm_->violation(indices);
  if (!why.empty()) fail("start", "is not a valid configuration: " + why);
  current_ = indices;
}

std::vector<std::vector<Index>> Controller::schedule(const std::vector<std::vector<Index>>& paths, std::string& name) const {
  const std::size_t n = paths.size();
  auto play = [&](const std::vector<std::size_t>* order) {
    std::vector<std::vector<Index>> traj;
    std::vector<Index> cfg(n);
    for (std::size_t k = 0; k < n; ++k) cfg[k] = paths[k].front();
    traj.push_back(cfg);
    if (!order) {  // parallel: step t moves every segment that still has a step t
      std::size_t longest = 0;
      for (const auto& p : paths) longest = std::max(longest, p.size());
      for (std::size_t t = 1; t < longest; ++t) {
        for (std::size_t k = 0; k < n; ++k) cfg[k] = paths[k][std::min(t, paths[k].size() - 1)];
        traj.push_back(cfg);
      }
    } else {
      for (std::size_t k : *order)
        for (std::size_t t = 1; t < paths[k].size(); ++t) {
          cfg[k] = paths[k][t];
          traj.push_back(cfg);
        }
    }
    return traj;
  };
  auto all_valid = [&](const std::vector<std::vector<Index>>& traj) {
    return std::all_of(traj.begin(), traj.end(), [&](const auto& c) { return arm_->valid(c); });
  };
  auto traj = play(nullptr);
  if (all_valid(traj)) {
    name = "parallel";
    return traj;
  }
  if (n <= 6) {  // every sequential order (n! <= 720)
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    do {
      traj = play(&order);
      if (all_valid(traj)) {
        name = "sequential";
        for (std::size_t k : order) name += " " + show(k);
        return traj;
      }
    } while (std::next_permutation(order.begin(), order.end()));
  }
  name = "none";
  return {};
}

void Controller::classify(ReachResult& r) const {
  const Bounds& b = arm_->bounds();
  const Eigen::Vector2d t = r.target;
  const double from_base = std::hypot(t.x(), t.y());
  r.aim = b.nearest(t);
  r.used_nearest = r.aim != t;
  if (arm_->spec().constrained && t.y() < 0) {
    r.status = ReachStatus::BelowFloor;
    r.reason = "the target is below the floor (y = " + show_short(t.y()) + "); aiming at the nearest point above it";
  } else if (from_base < b.inner_radius()) {
    r.status = ReachStatus::OutOfReach;
    r.reason = "the target is " + show_short(from_base) + " from the base, inside the inner radius " +
               show_short(b.inner_radius()) + "; aiming at the nearest point outside it";
  } else if (r.used_nearest) {
    r.status = ReachStatus::OutOfReach;
    r.reason = "the target is beyond the arm's reach (" + show_short(from_base) + " from the base, reach " +
               show_short(arm_->reach()) + "); aiming at the nearest point within it";
  } else {
    r.status = ReachStatus::Reached;  // provisional: decided by the factorization
  }
}

Admissible Controller::admissible() const {
  const bool limits = arm_->spec().constrained, blocks = arm_->any_blocked();
  if (!limits && !blocks) return {};
  // Per segment, the states its CML can get to from where it stands now (O(n + e) each).
  std::vector<std::vector<Index>> hops;
  if (blocks)
    for (Index k = 0; k < arm_->num_segments(); ++k) hops.push_back(arm_->cml(k).hops_from(current_[static_cast<std::size_t>(k)]));
  return [this, limits, hops = std::move(hops)](const std::vector<Index>& idx) {
    for (std::size_t k = 0; k < hops.size(); ++k)
      if (hops[k][static_cast<std::size_t>(idx[k])] < 0) return false;
    return !limits || arm_->valid(idx);
  };
}

void Controller::factorize_with_retries(ReachResult& r) {
  const double tol = config_.tolerance;
  FactorizeConfig fc = config_.factorize;
  fc.seed = config_.factorize.seed + static_cast<std::uint64_t>(reaches_);
  r.threshold_start = threshold_start_;
  r.threshold_floor = threshold_floor_;
  fc.threshold = r.threshold_start;
  fc.threshold_floor = r.threshold_floor;
  const Vector<c64> p = arm_->encoder().encode_point<c64>(r.aim);
  const Admissible ok = admissible();
  const auto distance = [&](const FactorizeResult& f) {
    return f.indices.empty() ? std::numeric_limits<double>::infinity() : (arm_->end_effector(f.indices) - r.aim).norm();
  };
  // The arm sees where its end effector would be: a factorization that lands beyond the tolerance of
  // the aim is retried with fresh restarts, up to `retries` times; the closest wins.
  r.factorization = factorize<c64>(arm_->codebooks(), p, fc, current_, ok);
  r.attempts = 1;
  double best = distance(r.factorization);
  for (Index attempt = 1; best > tol && attempt <= config_.retries; ++attempt) {
    FactorizeConfig again = fc;
    again.seed = fc.seed + 1000003ULL * static_cast<std::uint64_t>(attempt);
    FactorizeResult f = factorize<c64>(arm_->codebooks(), p, again, current_, ok);
    const Index inits = r.factorization.inits + f.inits, iterations = r.factorization.iterations + f.iterations;
    if (distance(f) < best) {
      best = distance(f);
      r.factorization = std::move(f);
    }
    r.factorization.inits = inits;  // the record counts every initialization spent
    r.factorization.iterations = iterations;
    r.attempts = attempt + 1;
  }
  r.indices = r.factorization.indices;
  if (r.indices.empty()) {
    r.status = ReachStatus::Blocked;
    r.reason = std::string("no admissible configuration: every one decoded ") +
               (arm_->spec().constrained ? "broke the limits" : "") +
               (arm_->spec().constrained && arm_->any_blocked() ? " or " : "") +
               (arm_->any_blocked() ? "needs a state some segment cannot get to" : "") + " (" + r.factorization.reason + ")";
  } else if (r.status == ReachStatus::Reached) {
    if (best <= tol) {
      r.reason = "reached within " + show_short(best) + " (" + r.factorization.reason + ")";
    } else {
      r.status = ReachStatus::BeyondTolerance;
      r.reason = "the best configuration found ends " + show_short(best) + " from the target, beyond the tolerance " +
                 show_short(tol) + ", after " + show(r.attempts) + " factorizations (" + show(r.factorization.inits) +
                 " initializations): a hole of the workspace, or a target the factorizer missed";
    }
  }
}

bool Controller::plan_segments(ReachResult& r) const {
  // Each segment's CML plans from its current state to the desired one; all of them in parallel.
  for (Index k = 0; k < arm_->num_segments(); ++k) {
    const auto plan = arm_->cml(k).plan(current_[static_cast<std::size_t>(k)], r.indices[static_cast<std::size_t>(k)], config_.plan);
    if (!plan.arrived()) {
      r.status = ReachStatus::Blocked;
      r.reason = "segment " + show(k) + " cannot get there: " + plan.reason;
      r.segment_paths.clear();
      return false;
    }
    r.segment_paths.push_back(plan.nodes);
  }
  return true;
}

void Controller::play(ReachResult& r) {
  if (r.status == ReachStatus::Blocked) {  // the arm stays where it is
    r.indices = current_;
    r.trajectory = {current_};
  }
  r.end_effector_path.resize(2, static_cast<Index>(r.trajectory.size()));
  for (std::size_t t = 0; t < r.trajectory.size(); ++t) r.end_effector_path.col(static_cast<Index>(t)) = arm_->end_effector(r.trajectory[t]);
  current_ = r.trajectory.back();
  r.end_effector = arm_->end_effector(current_);
  r.displacement = std::hypot(r.end_effector.x() - r.target.x(), r.end_effector.y() - r.target.y());
  r.success = r.status == ReachStatus::Reached;
}

ReachResult Controller::reach(const Eigen::Vector2d& target) {
  const WriteLock lock(this, mutex_);
  if (!target.allFinite())
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); coordinates must be finite");
  if (std::hypot(target.x(), target.y()) > 1e300)  // displacements near the largest double would overflow
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); farther than 1e300 from the base");
  ReachResult r;
  r.target = target;
  r.start = current_;
  r.lengths = arm_->lengths();
  r.config = config_;
  classify(r);
  factorize_with_retries(r);
  ++reaches_;
  if (r.status != ReachStatus::Blocked && plan_segments(r)) {
    r.trajectory = schedule(r.segment_paths, r.schedule);
    if (r.trajectory.empty()) {
      r.status = ReachStatus::Blocked;
      r.reason = "no schedule of the segment plans keeps the arm off the floor and uncrossed";
    }
  }
  play(r);
  return r;
}

}  // namespace cmlarm
