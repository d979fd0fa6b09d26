// The reach's steps (reach.hpp) and Controller::reach.
#include "controller/reach.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "controller/aim.hpp"
#include "controller/least_change.hpp"
#include "factorize/target.hpp"

namespace cmlarm {

ReachResult Controller::reach(const Eigen::Vector2d& target, std::optional<double> tolerance) {
  const double tol = tolerance.value_or(config_.tolerance);
  if (!(std::isfinite(tol) && tol > 0)) fail("tolerance", "is " + show(tol) + "; must be finite and > 0");
  const WriteLock lock(this, mutex_);
  detail::check_target_point(target);
  ReachResult r;
  r.target = target;
  r.start = current_;
  r.lengths = arm_->lengths();
  r.config = config_;
  r.config.tolerance = tol;
  detail::Reaching(*this, r).run();
  return r;
}

namespace detail {

void Reaching::run() {
  take_aim(r_, classify(*c_.arm_, r_.target));
  if (touching_obstacle()) {
    ++c_.reaches_;
    return play();
  }
  factorize_with_retries();
  ++c_.reaches_;
  explain_target_in_obstacle();
  const bool elsewhere = r_.status != ReachStatus::Blocked && move();
  play();
  if (elsewhere)
    r_.reason = "reached within " + show_short(r_.displacement) + ": the factorizer's configuration is walled off by "
                "the obstacles, and a detour ended at another within the tolerance";
}

bool Reaching::touching_obstacle() {
  if (c_.scene_.empty()) return false;
  const Index touching = c_.scene_.first_contact(c_.arm_->joints(c_.current_));
  if (touching < 0) return false;
  // an obstacle moved into the arm: no motion from here is clear
  r_.status = ReachStatus::Blocked;
  r_.reason = "the arm touches obstacles[" + show(touching) + "] where it stands: no motion from here is clear";
  return true;
}

LocalSearchConfig Reaching::local_config() const {
  LocalSearchConfig lc;
  lc.screen_first = true;  // the geometry first: few neighbours are within a tight tolerance
  lc.threshold = r_.config.tolerance <= c_.config_.tolerance  // a smaller tolerance: the same screen holds
                     ? c_.track_threshold_
                     : c_.arm_->similarity_within(r_.config.tolerance, c_.factorize_config_.acceptance);
  lc.acceptance = c_.factorize_config_.acceptance;
  lc.max_candidates = c_.config_.track.max_candidates;
  lc.max_radius = c_.config_.track.max_radius;
  return lc;
}

double Reaching::factorize_attempts(const Vector<c64>& p, const Admissible& ok,
                                      const FactorizeConfig& base, double good_enough) {
  const auto distance = [&](const FactorizeResult& f) {
    return f.indices.empty() ? std::numeric_limits<double>::infinity() : (c_.arm_->end_effector(f.indices) - r_.aim).norm();
  };
  FactorizeConfig fc = base;
  fc.seed = c_.config_.factorize.seed + static_cast<std::uint64_t>(c_.reaches_);
  // The arm sees where its end effector would be: a factorization that lands beyond `good_enough` of the
  // aim is retried with fresh restarts, up to `retries` times; the closest wins. Counts add to r's.
  const Index inits0 = r_.factorization.inits, iterations0 = r_.factorization.iterations, attempts0 = r_.attempts;
  FactorizeResult first = factorize<c64>(c_.arm_->codebooks(), p, fc, c_.current_, ok);
  double best = distance(first);
  Index inits = first.inits, iterations = first.iterations, attempts = 1;
  FactorizeResult chosen = std::move(first);
  for (Index attempt = 1; best > good_enough && attempt <= c_.config_.retries; ++attempt) {
    FactorizeConfig again = fc;
    again.seed = fc.seed + 1000003ULL * static_cast<std::uint64_t>(attempt);
    FactorizeResult f = factorize<c64>(c_.arm_->codebooks(), p, again, c_.current_, ok);
    inits += f.inits, iterations += f.iterations, ++attempts;
    if (distance(f) < best) best = distance(f), chosen = std::move(f);
  }
  r_.factorization = std::move(chosen);
  r_.factorization.inits = inits0 + inits;  // the record counts every initialization spent
  r_.factorization.iterations = iterations0 + iterations;
  r_.attempts = attempts0 + attempts;
  return best;
}

bool Reaching::refine(const Vector<c64>& p, const Admissible& ok, double& best) {
  if (r_.factorization.indices.empty()) return false;
  const LocalSearchConfig lc = local_config();
  const Eigen::Vector2d aim = r_.aim;
  const double tol = r_.config.tolerance;
  const Admissible within = [&](const std::vector<Index>& c) { return (c_.arm_->end_effector(c) - aim).norm() <= tol; };
  std::vector<bool> ring;
  for (const auto& s : c_.arm_->spec().segments) ring.push_back(s.ring);
  const LocalSearchResult found = local_search<c64>(c_.arm_->codebooks(), p, r_.factorization.indices, ring, lc, ok, within);
  if (found.accepted.empty()) return false;
  const Candidate* pick = nullptr;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Candidate& c : found.accepted) {
    const double dist = (c_.arm_->end_effector(c.indices) - aim).norm();
    if (dist < nearest) nearest = dist, pick = &c;
  }
  r_.factorization.indices = pick->indices;
  set_similarity(r_.factorization, product_similarity<c64>(c_.arm_->codebooks(), p, static_cast<double>(p.norm()), pick->indices),
                 c_.factorize_config_.acceptance);
  r_.factorization.reason += "; refined to the tolerance by a local search (radius " + show(found.radius) + ", " +
                            show(found.scored) + " candidates)";
  best = nearest;
  return true;
}

void Reaching::factorize_with_retries() {
  const bool coarse = c_.config_.coarse > 0;
  const Vector<c64> p = c_.arm_->encoder().encode_point<c64>(r_.aim);
  const Admissible ok = admissible(context());
  r_.factorization = FactorizeResult{};
  r_.attempts = 0;
  const FactorizeConfig& first = coarse ? c_.coarse_config_ : c_.factorize_config_;
  r_.threshold_start = first.threshold;
  r_.threshold_floor = first.threshold_floor;
  double best = factorize_attempts(p, ok, first, coarse ? c_.config_.coarse : r_.config.tolerance);
  // Coarse to fine: the loose factorization refined locally, else the factorizer at the tolerance itself.
  if (coarse && best > r_.config.tolerance && !refine(p, ok, best)) {
    const double loose = best;
    FactorizeResult coarse_result = r_.factorization;
    r_.threshold_start = c_.factorize_config_.threshold;
    r_.threshold_floor = c_.factorize_config_.threshold_floor;
    best = factorize_attempts(p, ok, c_.factorize_config_, r_.config.tolerance);
    if (loose < best) {  // the coarse one was closer after all: keep it, with every count
      const Index inits = r_.factorization.inits, iterations = r_.factorization.iterations;
      r_.factorization = std::move(coarse_result);
      r_.factorization.inits = inits, r_.factorization.iterations = iterations;
      best = loose;
    }
  }
  if (c_.config_.min_change) {
    const Eigen::Vector2d aim = r_.aim;
    const Admissible within = [&](const std::vector<Index>& c) { return (c_.arm_->end_effector(c) - aim).norm() <= r_.config.tolerance; };
    r_.factorization.indices = least_change(*c_.arm_, c_.current_, r_.factorization.accepted, within, aim, r_.factorization.indices);
    if (!r_.factorization.indices.empty() && within(r_.factorization.indices)) descend_change(p, ok, within);
    set_similarity(r_.factorization, product_similarity<c64>(c_.arm_->codebooks(), p, static_cast<double>(p.norm()), r_.factorization.indices),
                   c_.factorize_config_.acceptance);
    best = (c_.arm_->end_effector(r_.factorization.indices) - aim).norm();
  }
  r_.indices = r_.factorization.indices;
  explain_factorization(best);
}

void Reaching::descend_change(const Vector<c64>& p, const Admissible& ok, const Admissible& within) {
  LocalSearchConfig lc = local_config();
  lc.max_radius = 2;
  std::vector<bool> ring;
  for (const auto& s : c_.arm_->spec().segments) ring.push_back(s.ring);
  const auto sizes = c_.arm_->sizes();
  std::vector<Index>& at = r_.factorization.indices;
  Index cost = state_steps(at, c_.current_, sizes, ring);
  for (Index rounds = 0;; ++rounds) {
    const Index bound = cost;
    const Admissible less = [&](const std::vector<Index>& c) { return state_steps(c, c_.current_, sizes, ring) < bound && within(c); };
    const LocalSearchResult found = local_search<c64>(c_.arm_->codebooks(), p, at, ring, lc, ok, less);
    if (found.accepted.empty()) {
      if (rounds) r_.factorization.reason += "; then " + show(rounds) + " descent steps on the change (" + show(cost) + " state steps)";
      return;
    }
    for (const Candidate& c : found.accepted) {
      const Index k = state_steps(c.indices, c_.current_, sizes, ring);
      if (k < cost) cost = k, at = c.indices;
    }
  }
}

void Reaching::explain_factorization(double distance) {
  const double tol = r_.config.tolerance;
  if (r_.indices.empty()) {
    r_.status = ReachStatus::Blocked;
    r_.reason = std::string("no admissible configuration: every one decoded ") +
               (limited(c_.arm_->spec()) ? "broke the limits" : "") +
               (limited(c_.arm_->spec()) && c_.arm_->any_blocked() ? " or " : "") +
               (c_.arm_->any_blocked() ? "needs a state some segment cannot get to" : "") + " (" + r_.factorization.reason + ")";
  } else if (r_.status == ReachStatus::Reached) {
    if (distance <= tol) {
      r_.reason = "reached within " + show_short(distance) + " (" + r_.factorization.reason + ")";
    } else {
      r_.status = ReachStatus::BeyondTolerance;
      r_.reason = "the best configuration found ends " + show_short(distance) + " from the target, beyond the tolerance " +
                 show_short(tol) + ", after " + show(r_.attempts) + " factorizations (" + show(r_.factorization.inits) +
                 " initializations): a hole of the workspace, or a target the factorizer missed";
    }
  }
}

void Reaching::explain_target_in_obstacle() {
  if (c_.scene_.empty() || r_.status == ReachStatus::Reached) return;
  for (std::size_t i = 0; i < c_.scene_.shapes().size(); ++i)
    if (point_distance(c_.scene_.shapes()[i], r_.aim) <= c_.scene_.link_radius()) {
      r_.reason = "the target is inside obstacles[" + show(i) + "] (within the link radius of it): no clear pose "
                  "reaches it; " + r_.reason;
      return;
    }
}

bool Reaching::move() {
  // with obstacles, a detour may end at another configuration within the tolerance of the aim, free where
  // the factorizer's is walled off
  const Eigen::Vector2d aim_point = r_.aim;
  const double tol = r_.config.tolerance;
  const Arm* arm = c_.arm_.get();
  const Admissible within = c_.scene_.empty() ? Admissible{} : Admissible([arm, aim_point, tol](const std::vector<Index>& c) {
    return (arm->end_effector(c) - aim_point).norm() <= tol;
  });
  Motion m = move_to(context(), r_.indices, Round::CmlsAndSearch, r_.status == ReachStatus::Reached ? within : Admissible{});
  r_.segment_paths = std::move(m.segment_paths);
  r_.trajectory = std::move(m.trajectory);
  r_.schedule = std::move(m.schedule);
  if (!m.failure.empty()) {
    r_.status = ReachStatus::Blocked;
    r_.reason = std::move(m.failure);
    return false;
  }
  if (r_.trajectory.back() == r_.indices) return false;
  r_.indices = r_.trajectory.back();
  return true;
}

void Reaching::play() {
  if (r_.status == ReachStatus::Blocked) {  // the arm stays where it is
    r_.indices = c_.current_;
    r_.trajectory = {c_.current_};
  }
  r_.end_effector_path.resize(2, static_cast<Index>(r_.trajectory.size()));
  for (std::size_t t = 0; t < r_.trajectory.size(); ++t) r_.end_effector_path.col(static_cast<Index>(t)) = c_.arm_->end_effector(r_.trajectory[t]);
  c_.current_ = r_.trajectory.back();
  r_.end_effector = c_.arm_->end_effector(c_.current_);
  r_.displacement = std::hypot(r_.end_effector.x() - r_.target.x(), r_.end_effector.y() - r_.target.y());
  r_.success = r_.status == ReachStatus::Reached;
}

}  // namespace detail

}  // namespace cmlarm
