#include "cmlarm/arm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

Arm::Arm(ArmSpec spec) : spec_(std::move(spec)), encoder_(spec_.d, 2, spec_.seed, spec_.bandwidth), books_([&] {
  if (spec_.segments.empty()) fail("segments", "is empty; an arm needs at least one segment");
  std::vector<Matrix<c64>> states;
  for (std::size_t k = 0; k < spec_.segments.size(); ++k) {
    const Segment& g = spec_.segments[k];
    const std::string nm = "segments[" + show(k) + "]";
    if (!(std::isfinite(g.length) && g.length > 0)) fail(nm + ".length", "is " + show(g.length) + "; must be finite and > 0");
    if (g.states < 2) fail(nm + ".states", "is " + show(g.states) + "; a segment needs m >= 2 states");
    if (!std::isfinite(g.start)) fail(nm + ".start", "is " + show(g.start) + "; must be finite");
    if (!g.ring && !(std::isfinite(g.span) && g.span > 0 && g.span <= 2 * kPi + 1e-12))
      fail(nm + ".span", "is " + show(g.span) + "; a range must be non-empty, in (0, 2 pi]");
    cmls_.push_back(g.ring ? ring_cml<c64>(encoder_, g.states, g.length, g.start)
                           : linear_cml<c64>(encoder_, g.states, g.length, g.start, g.start + g.span));
    states.push_back(cmls_.back().states());
  }
  return Codebooks<c64>(std::move(states));
}()) {}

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
  std::vector<Index> idx(static_cast<std::size_t>(num_segments()));
  for (Index k = num_segments() - 1; k >= 0; --k) {
    const Index m = spec_.segments[static_cast<std::size_t>(k)].states;
    idx[static_cast<std::size_t>(k)] = i % m;
    i /= m;
  }
  return idx;
}

Eigen::Matrix2Xd Arm::attainable() const {
  if (attainable_.cols() == 0) {
    const double total = books_.configurations();
    if (total > 5e7) fail("segments", "give " + show(total) + " configurations; attainable() is capped at 5e7");
    const Index count = static_cast<Index>(total);
    attainable_.resize(2, count);
    valid_.assign(static_cast<std::size_t>(count), 1);
    for (Index i = 0; i < count; ++i) {
      const auto idx = unflatten(i);
      attainable_.col(i) = end_effector(idx);
      if (spec_.constrained) valid_[static_cast<std::size_t>(i)] = valid(idx);
    }
  }
  return attainable_;
}

const std::vector<char>& Arm::valid_mask() const {
  attainable();
  return valid_;
}

std::vector<Index> Arm::nearest_configuration(const Eigen::Vector2d& target) const {
  if (!target.allFinite()) fail("target", "must be finite");
  const Eigen::Matrix2Xd& pts = attainable();
  Index best = -1;
  double best_d = 0;
  for (Index i = 0; i < pts.cols(); ++i) {
    if (!valid_[static_cast<std::size_t>(i)]) continue;
    const double dd = (pts.col(i) - target).squaredNorm();
    if (best < 0 || dd < best_d) best = i, best_d = dd;
  }
  if (best < 0) fail("segments", "admit no valid configuration");
  return unflatten(best);
}

Controller::Controller(Arm arm, ReachConfig config, std::vector<Index> start)
    : arm_(std::move(arm)), config_(std::move(config)) {
  check_config(config_.factorize);
  if (!(std::isfinite(config_.tolerance) && config_.tolerance > 0))
    fail("tolerance", "is " + show(config_.tolerance) + "; must be finite and > 0");
  if (config_.retries < 0) fail("retries", "is " + show(config_.retries) + "; must be >= 0");
  if (start.empty()) {  // rings: index 0 (stretched along +x); linear graphs: the middle of the range
    for (const auto& g : arm_.spec().segments) start.push_back(g.ring ? 0 : g.states / 2);
    if (!arm_.valid(start)) start = arm_.nearest_configuration(arm_.end_effector(start));
  }
  set_current(start);
}

void Controller::set_current(const std::vector<Index>& indices) {
  arm_.check_indices(indices, "start");
  const std::string why = arm_.violation(indices);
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
    return std::all_of(traj.begin(), traj.end(), [&](const auto& c) { return arm_.valid(c); });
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

ReachResult Controller::reach(const Eigen::Vector2d& target) {
  if (!target.allFinite())
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); coordinates must be finite");
  ReachResult r;
  r.target = target;
  r.start = current_;
  const double tol = config_.tolerance;
  const bool constrained = arm_.spec().constrained;
  auto nearest = [&](const std::string& status, const std::string& why) {
    r.indices = arm_.nearest_configuration(target);
    r.used_nearest = true;
    r.status = status;
    r.reason = why;
  };
  if (constrained && target.y() < 0) {
    nearest("below_floor", "the target is below the floor (y = " + show_short(target.y()) + "); moving to the nearest valid configuration");
  } else if (target.norm() > arm_.reach() + tol) {
    nearest("out_of_reach", "the target is " + show_short(target.norm()) + " from the base, beyond the reach " + show_short(arm_.reach()) +
                                "; moving to the nearest configuration");
  } else {
    FactorizeConfig fc = config_.factorize;
    fc.seed = config_.factorize.seed + static_cast<std::uint64_t>(reaches_);
    const Vector<c64> p = arm_.encoder().encode_point<c64>(target);
    // On an arm with limits, a configuration that breaks them is never accepted: the restart policy
    // goes on until a valid one clears the (possibly relaxed) threshold.
    Admissible ok;
    if (constrained) ok = [this](const std::vector<Index>& idx) { return arm_.valid(idx); };
    // A target that no valid configuration reaches within the tolerance (a hole, or the rim) is known
    // from the workspace; the factorizer is then not asked at all.
    const auto best = arm_.nearest_configuration(target);
    if ((arm_.end_effector(best) - target).norm() > tol) {
      nearest("nearest", "no configuration reaches within the tolerance " + show_short(tol) +
                             "; moving to the nearest valid configuration");
    } else {
      // The arm sees where its end effector would be: a factorization that lands beyond the tolerance
      // (accepted at a relaxed threshold) is retried with fresh restarts, up to `retries` times.
      const auto displacement = [&](const FactorizeResult& f) {
        return f.indices.empty() ? std::numeric_limits<double>::infinity() : (arm_.end_effector(f.indices) - target).norm();
      };
      r.factorization = factorize<c64>(arm_.codebooks(), p, fc, current_, ok);
      double disp = displacement(r.factorization);
      for (Index attempt = 1; disp > tol && attempt <= config_.retries; ++attempt) {
        FactorizeConfig again = fc;
        again.seed = fc.seed + 1000003ULL * static_cast<std::uint64_t>(attempt);
        FactorizeResult f = factorize<c64>(arm_.codebooks(), p, again, current_, ok);
        const Index inits = r.factorization.inits + f.inits, iterations = r.factorization.iterations + f.iterations;
        if (displacement(f) < disp) {
          disp = displacement(f);
          r.factorization = std::move(f);
        }
        r.factorization.inits = inits;  // the record counts every initialization spent
        r.factorization.iterations = iterations;
        r.attempts = attempt + 1;
      }
      r.indices = r.factorization.indices;
      if (r.indices.empty()) {
        nearest("nearest", "the factorizer decoded no valid configuration; moving to the nearest valid configuration");
      } else if (disp <= tol) {
        r.status = "reached";
        r.reason = "reached within " + show_short(disp) + " (" + r.factorization.reason + ")";
      } else {
        r.status = "beyond_tolerance";
        r.reason = "the factorized configuration ends " + show_short(disp) + " from the target, beyond the tolerance " +
                   show_short(tol) + " after " + show(r.attempts) + " factorizations";
      }
    }
  }
  ++reaches_;
  // Each segment's CML plans from its current state to the desired one; all of them in parallel.
  for (Index k = 0; k < arm_.num_segments(); ++k) {
    const auto plan = arm_.cml(k).plan(current_[static_cast<std::size_t>(k)], r.indices[static_cast<std::size_t>(k)], config_.plan);
    if (!plan.arrived()) {
      r.status = "blocked";
      r.reason = "segment " + show(k) + " cannot get there: " + plan.reason;
      r.segment_paths.clear();
      break;
    }
    r.segment_paths.push_back(plan.nodes);
  }
  if (r.status != "blocked") {
    r.trajectory = schedule(r.segment_paths, r.schedule);
    if (r.trajectory.empty()) {
      r.status = "blocked";
      r.reason = "no schedule of the segment plans keeps the arm off the floor and uncrossed";
    }
  }
  if (r.status == "blocked") {  // the arm stays where it is
    r.indices = current_;
    r.trajectory = {current_};
  }
  r.end_effector_path.resize(2, static_cast<Index>(r.trajectory.size()));
  for (std::size_t t = 0; t < r.trajectory.size(); ++t) r.end_effector_path.col(static_cast<Index>(t)) = arm_.end_effector(r.trajectory[t]);
  current_ = r.trajectory.back();
  r.end_effector = arm_.end_effector(current_);
  r.displacement = (r.end_effector - target).norm();
  r.success = r.status == "reached";
  return r;
}

}  // namespace cmlarm
