// The tracking tick (track.hpp) and Controller::track: the minimum-change configuration within the tolerance,
// found near the current configuration first.
#include "controller/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "cmlarm/local_search.hpp"
#include "controller/least_change.hpp"
#include "factorize/target.hpp"
#if defined(__unix__) || defined(__APPLE__)
#include <time.h>
#endif

namespace cmlarm {

namespace {
/// Seconds of CPU time of the calling thread (0 without a per-thread clock).
double thread_cpu_seconds() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
#endif
  return 0.0;
}
}  // namespace

TrackResult Controller::track(const Eigen::Vector2d& target, std::optional<double> deadline, std::optional<double> tolerance) {
  using Clock = detail::TrackingTick::Clock;
  const auto called = Clock::now();  // the budget counts from the call (waiting for another thread's reach included)
  const double cpu_start = thread_cpu_seconds();
  const double budget = deadline.value_or(config_.track.deadline);
  check_deadline(budget, "a tick's budget ");
  const double tol = tolerance.value_or(config_.tolerance);
  if (!(std::isfinite(tol) && tol > 0)) fail("tolerance", "is " + show(tol) + "; must be finite and > 0");
  const WriteLock lock(this, mutex_);
  detail::check_target_point(target);
  TrackResult r;
  r.tick = ticks_++;
  r.target = target;
  r.start = current_;
  r.tolerance = tol;
  const detail::Aim aim = detail::classify(*arm_, target);
  detail::take_aim(r, aim);
  detail::TrackingTick tick(*this, r, aim, tol, called, budget);
  tick.search();
  ++reaches_;
  tick.finish();
  r.latency_s = std::chrono::duration<double>(Clock::now() - called).count();
  r.cpu_s = thread_cpu_seconds() - cpu_start;
  return r;
}

namespace detail {

TrackingTick::TrackingTick(Controller& c, TrackResult& r, const Aim& aim, double tolerance, Clock::time_point called,
                           double budget)
    : c_(c), r_(r), aim_(aim), tolerance_(tolerance), goal_(r.target) {
  timed_ = std::isfinite(budget);
  deadline_ = called + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timed_ ? budget : 0.0));
  // A smaller tolerance's region lies within the configured one's, where the kernel is no lower: its bound holds.
  threshold_ = tolerance <= c_.config_.tolerance ? c_.track_threshold_
                                                 : c_.arm_->similarity_within(tolerance, c_.factorize_config_.acceptance);
  r_.threshold = threshold_;
  p_ = c_.arm_->encoder().encode_point<c64>(aim.point);
  p_norm_ = static_cast<double>(p_.norm());
  for (const auto& s : c_.arm_->spec().segments) ring_.push_back(s.ring), sizes_.push_back(s.states);
  if (c_.arm_->any_blocked())
    for (Index k = 0; k < c_.arm_->num_segments(); ++k) hops_.push_back(c_.arm_->cml(k).hops_from(c_.current_[static_cast<std::size_t>(k)]));
  const MotionContext at = context();
  const Admissible base = admissible(at);
  const bool constrained = limited(c_.arm_->spec()) || !c_.scene_.empty();  // the motion must keep the limits, miss the obstacles
  cache_ = std::make_shared<AroundCache>();
  admissible_ = [at, base, constrained, cache = cache_](const std::vector<Index>& idx) {
    if (base && !base(idx)) return false;
    return !constrained || move_to(at, idx, Round::Cmls, {}, cache.get()).failure.empty();  // keeps the limits all the way
  };
}

Index TrackingTick::change(const std::vector<Index>& idx) const {
  if (hops_.empty()) return state_steps(idx, c_.current_, sizes_, ring_);
  Index total = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) total += hops_[k][static_cast<std::size_t>(idx[k])];
  return total;
}

void TrackingTick::search() {
  const double tol = tolerance_;
  const auto near = [arm = c_.arm_.get(), tol](const Eigen::Vector2d& point) {
    return [arm, tol, point](const std::vector<Index>& idx) { return (arm->end_effector(idx) - point).norm() <= tol; };
  };
  const Admissible near_target = near(goal_), near_aim = near(aim_.point);
  if (admissible_(c_.current_)) {  // staying is the fallback of last resort
    fallback_ = c_.current_;
    fallback_distance_ = (c_.arm_->end_effector(c_.current_) - goal_).norm();
  }
  within_ = near_target;
  // Nothing is within the tolerance of a target farther than it beyond the bounds: then the aim's neighbours.
  // A target beyond the bounds but within the tolerance of them is met by few configurations, if any (a
  // stretched arm pointing at it): the geometry is asked first, and the candidates it refuses go unscored.
  if ((goal_ - aim_.point).norm() <= tol) track_locally(aim_.used_nearest);
  if (chosen_.empty() && aim_.used_nearest && !spent()) {
    within_ = near_aim;
    track_locally();
  }
  if (chosen_.empty() && c_.config_.track.global_search && !spent()) track_globally();
}

bool TrackingTick::spent() {
  if (expired()) r_.budget_exhausted = true;
  return r_.budget_exhausted;
}

void TrackingTick::track_locally(bool screen_first) {
  LocalSearchConfig lc;
  lc.screen_first = screen_first;
  lc.threshold = threshold_;
  lc.acceptance = c_.factorize_config_.acceptance;
  lc.max_candidates = c_.config_.track.max_candidates;
  lc.max_radius = c_.config_.track.max_radius;
  Admissible accept = within_;
  for (Index best = -1;;) {
    if (timed_) lc.deadline = std::max(remaining(), 1e-9);
    const LocalSearchResult found = local_search<c64>(c_.arm_->codebooks(), p_, c_.current_, ring_, lc, admissible_, accept);
    r_.candidates += found.scored;
    r_.budget_exhausted = r_.budget_exhausted || found.timed_out;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Candidate& c : found.accepted) {  // the least change; ties: the nearest to the goal
      const Index cost = change(c.indices);
      const double dist = (c_.arm_->end_effector(c.indices) - goal_).norm();
      if (best < 0 || cost < best || (cost == best && dist < nearest)) best = cost, nearest = dist, chosen_ = c.indices, r_.similarity = c.similarity;
    }
    if (!found.accepted.empty()) r_.search = "local", r_.radius = found.radius;
    if (chosen_.empty() && !found.best.indices.empty()) {
      const double dist = (c_.arm_->end_effector(found.best.indices) - goal_).norm();
      if (dist < fallback_distance_) fallback_ = found.best.indices, fallback_distance_ = dist, r_.similarity = found.best.similarity;
    }
    // Around a block a CML may need more steps than the states' distance: look again at the radii below
    // the best change found, for a configuration that costs less.
    if (found.accepted.empty() || hops_.empty() || best <= found.radius || expired()) return;
    lc.max_radius = best - 1;
    const Index bound = best;
    accept = [this, bound](const std::vector<Index>& idx) { return within_(idx) && change(idx) < bound; };
  }
}

void TrackingTick::track_globally() {
  // Any configuration within the tolerance will do (the rule then takes the one that changes the arm least),
  // so the factorizer accepts at the tick's threshold, without a ladder above it.
  FactorizeConfig fc = c_.factorize_config_;
  fc.threshold = fc.threshold_floor = threshold_;
  for (Index attempt = 0; attempt <= c_.config_.retries && chosen_.empty(); ++attempt) {
    if (expired()) {
      r_.budget_exhausted = true;
      return;
    }
    fc.seed = c_.config_.factorize.seed + static_cast<std::uint64_t>(c_.reaches_) + 1000003ULL * static_cast<std::uint64_t>(attempt);
    if (timed_) fc.deadline = std::max(remaining(), 1e-9);
    const FactorizeResult f = factorize<c64>(c_.arm_->codebooks(), p_, fc, c_.current_, admissible_);
    r_.inits += f.inits;
    if (expired()) r_.budget_exhausted = true;
    if (f.indices.empty()) continue;
    const std::vector<Index> least = least_change(*c_.arm_, c_.current_, f.accepted, within_, goal_, {});
    if (!least.empty()) {  // the accepted configuration that changes the arm least, then closer still
      chosen_ = least;
      if (pull_towards_current(chosen_)) r_.budget_exhausted = true;
      r_.search = "global";
      r_.similarity = product_similarity<c64>(c_.arm_->codebooks(), p_, p_norm_, chosen_).by(fc.acceptance);
      return;
    }
    const double dist = (c_.arm_->end_effector(f.indices) - goal_).norm();
    if (dist < fallback_distance_) fallback_ = f.indices, fallback_distance_ = dist, r_.similarity = f.similarity;
  }
}

bool TrackingTick::pull_towards_current(std::vector<Index>& indices) const {
  // A descent on the change: the neighbourhood of radius 2 around the configuration, for one within the
  // tolerance (and admissible, and as similar as the threshold asks) that changes the arm less; repeated.
  LocalSearchConfig lc;
  lc.threshold = threshold_;
  lc.acceptance = c_.factorize_config_.acceptance;
  lc.max_radius = 2;
  for (Index cost = change(indices);;) {
    if (expired()) return true;
    if (timed_) lc.deadline = std::max(remaining(), 1e-9);
    const Admissible less = [this, cost](const std::vector<Index>& idx) { return change(idx) < cost && within_(idx); };
    const LocalSearchResult found = local_search<c64>(c_.arm_->codebooks(), p_, indices, ring_, lc, admissible_, less);
    if (found.accepted.empty()) return found.timed_out;
    for (const Candidate& c : found.accepted) {
      const Index k = change(c.indices);
      if (k < cost) cost = k, indices = c.indices;
    }
  }
}

void TrackingTick::finish() {
  const bool found = !chosen_.empty();
  const std::vector<Index> goal = found ? chosen_ : fallback_;
  Motion m;
  if (!goal.empty()) m = move_to(context(), goal, Round::Cmls, {}, cache_.get());
  if (goal.empty() || !m.failure.empty()) {
    r_.status = ReachStatus::Blocked;
    r_.reason = goal.empty() ? "no admissible configuration near the current one or from the factorizer" : m.failure;
    r_.search = "none";
    r_.trajectory = {c_.current_};
  } else {
    r_.trajectory = std::move(m.trajectory);
    r_.schedule = std::move(m.schedule);
    c_.current_ = r_.trajectory.back();
    for (const auto& path : m.segment_paths) {  // the steps the CMLs take (around a block: the long way)
      const Index steps = static_cast<Index>(path.size()) - 1;
      r_.state_steps += steps;
      r_.max_jump = std::max(r_.max_jump, steps);
    }
    explain(found);
  }
  r_.indices = c_.current_;
  r_.end_effector = c_.arm_->end_effector(c_.current_);
  r_.displacement = std::hypot(r_.end_effector.x() - r_.target.x(), r_.end_effector.y() - r_.target.y());
  if (found && r_.status != ReachStatus::Reached && r_.displacement <= tolerance_) {  // just beyond the rim
    r_.status = ReachStatus::Reached;
    r_.reason += "; the end effector is within the tolerance of the target itself";
  }
  r_.success = r_.status == ReachStatus::Reached;
}

void TrackingTick::explain(bool found) {
  const std::string how = r_.search == "local" ? "a local search at radius " + show(r_.radius)
                          : "the global factorizer (" + show(r_.inits) + " initializations)";
  if (!found) {
    r_.search = "nearest";
    if (r_.status == ReachStatus::Reached) r_.status = ReachStatus::BeyondTolerance;
    r_.reason = (r_.used_nearest ? r_.reason + "; " : std::string()) + "nothing found within the tolerance " +
               show_short(tolerance_) + (r_.budget_exhausted ? " before the deadline" : "") +
               "; moved to the nearest configuration found, " + show_short(fallback_distance_) + " from the target";
  } else if (r_.status == ReachStatus::Reached) {
    r_.reason = "within " + show_short((c_.arm_->end_effector(c_.current_) - goal_).norm()) + " of the target, found by " + how;
  } else {
    r_.reason += "; tracked it within the tolerance, found by " + how;
  }
}


}  // namespace detail

}  // namespace cmlarm
