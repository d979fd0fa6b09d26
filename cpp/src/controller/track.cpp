// Controller::track, the tracking tick: the minimum-change configuration within the tolerance, found near
// the current configuration first (controller.hpp).
#include "cmlarm/controller.hpp"
#include "cmlarm/local_search.hpp"
#include "factorize/target.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#if defined(__unix__) || defined(__APPLE__)
#include <time.h>
#endif

namespace cmlarm {

namespace {
using Clock = std::chrono::steady_clock;

/// Seconds of CPU time of the calling thread (0 without a per-thread clock).
double thread_cpu_seconds() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
#endif
  return 0.0;
}
}  // namespace

/// One tick's state: its clock, the encoded aim, the rules a configuration must meet, and what was found.
struct Controller::Tick {
  Clock::time_point deadline;
  bool timed = false;
  double tolerance = 0;
  double threshold = 0;           ///< no configuration within the tolerance is less similar (Arm::similarity_within)
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  ///< the target: ties and the nearest are measured from it
  Vector<c64> p;
  double p_norm = 1;
  Admissible admissible;          ///< valid, no blocked state, reachable by every CML, and a motion exists
  /// Ends within the tolerance of the target; when nothing does and the target lies beyond the bounds, of
  /// the aim (a target just beyond the rim may still be within the tolerance of some configuration).
  Admissible within;
  std::vector<bool> ring;
  std::vector<Index> sizes;
  /// With blocks: per segment, the steps its CML needs to each state (-1: cannot get there). Without,
  /// empty, and a change is counted as state_steps counts it.
  std::vector<std::vector<Index>> hops;
  /// around()'s copies and blocks, shared by the candidates' checks and the motion (the scene is the tick's)
  std::shared_ptr<Rounds> rounds;
  std::vector<Index> chosen;      ///< within the tolerance, by the minimum-change rule
  std::vector<Index> fallback;    ///< the nearest admissible configuration seen, when nothing is within
  double fallback_distance = std::numeric_limits<double>::infinity();

  double remaining() const {
    return timed ? std::chrono::duration<double>(deadline - Clock::now()).count() : std::numeric_limits<double>::infinity();
  }
  bool expired() const { return timed && Clock::now() >= deadline; }
};

Index Controller::change(const Tick& tick, const std::vector<Index>& idx) const {
  if (tick.hops.empty()) return state_steps(idx, current_, tick.sizes, tick.ring);
  Index total = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) total += tick.hops[k][static_cast<std::size_t>(idx[k])];
  return total;
}

TrackResult Controller::track(const Eigen::Vector2d& target, std::optional<double> deadline, std::optional<double> tolerance) {
  const auto called = Clock::now();  // the budget counts from the call (waiting for another thread's reach included)
  const double cpu_start = thread_cpu_seconds();
  const double budget = deadline.value_or(config_.track.deadline);
  check_deadline(budget, "a tick's budget ");
  const double tol = tolerance.value_or(config_.tolerance);
  if (!(std::isfinite(tol) && tol > 0)) fail("tolerance", "is " + show(tol) + "; must be finite and > 0");
  const WriteLock lock(this, mutex_);
  check_target(target);
  TrackResult r;
  r.tick = ticks_++;
  r.target = target;
  r.start = current_;
  r.tolerance = tol;
  const Aim aim = classify(target);
  take_aim(r, aim);
  Tick tick = begin_tick(target, aim.point, tol);
  tick.timed = std::isfinite(budget);
  tick.deadline = called + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tick.timed ? budget : 0.0));
  r.threshold = tick.threshold;
  search_tick(tick, r, aim);
  ++reaches_;
  finish_tick(tick, r);
  r.latency_s = std::chrono::duration<double>(Clock::now() - called).count();
  r.cpu_s = thread_cpu_seconds() - cpu_start;
  return r;
}

Controller::Tick Controller::begin_tick(const Eigen::Vector2d& target, const Eigen::Vector2d& aim, double tol) {
  Tick tick;
  tick.tolerance = tol;
  // A smaller tolerance's region lies within the configured one's, where the kernel is no lower: its bound holds.
  tick.threshold = tol <= config_.tolerance ? track_threshold_ : arm_->similarity_within(tol, factorize_config_.acceptance);
  tick.aim = aim;
  tick.goal = target;
  tick.p = arm_->encoder().encode_point<c64>(aim);
  tick.p_norm = static_cast<double>(tick.p.norm());
  for (const auto& s : arm_->spec().segments) tick.ring.push_back(s.ring), tick.sizes.push_back(s.states);
  if (arm_->any_blocked())
    for (Index k = 0; k < arm_->num_segments(); ++k) tick.hops.push_back(arm_->cml(k).hops_from(current_[static_cast<std::size_t>(k)]));
  const Admissible base = admissible();
  const bool constrained = limited(arm_->spec()) || !scene_.empty();  // the motion must keep the limits, miss the obstacles
  tick.rounds = make_rounds();
  tick.admissible = [this, base, constrained, rounds = tick.rounds](const std::vector<Index>& idx) {
    if (base && !base(idx)) return false;
    return !constrained || move_to(idx, Round::Cmls, {}, rounds.get()).failure.empty();  // keeps the limits all the way
  };
  return tick;
}

void Controller::search_tick(Tick& tick, TrackResult& r, const Aim& aim) {
  const double tol = tick.tolerance;
  const auto near = [this, tol](const Eigen::Vector2d& point) {
    return [this, tol, point](const std::vector<Index>& idx) { return (arm_->end_effector(idx) - point).norm() <= tol; };
  };
  const Admissible near_target = near(tick.goal), near_aim = near(aim.point);
  if (tick.admissible(current_)) {  // staying is the fallback of last resort
    tick.fallback = current_;
    tick.fallback_distance = (arm_->end_effector(current_) - tick.goal).norm();
  }
  tick.within = near_target;
  // Nothing is within the tolerance of a target farther than it beyond the bounds: then the aim's neighbours.
  // A target beyond the bounds but within the tolerance of them is met by few configurations, if any (a
  // stretched arm pointing at it): the geometry is asked first, and the candidates it refuses go unscored.
  if ((tick.goal - aim.point).norm() <= tol) track_locally(tick, r, aim.used_nearest);
  if (tick.chosen.empty() && aim.used_nearest && !spent(tick, r)) {
    tick.within = near_aim;
    track_locally(tick, r);
  }
  if (tick.chosen.empty() && config_.track.global_search && !spent(tick, r)) track_globally(tick, r);
}

bool Controller::spent(const Tick& tick, TrackResult& r) const {
  if (tick.expired()) r.budget_exhausted = true;
  return r.budget_exhausted;
}

void Controller::track_locally(Tick& tick, TrackResult& r, bool screen_first) const {
  LocalSearchConfig lc;
  lc.screen_first = screen_first;
  lc.threshold = tick.threshold;
  lc.acceptance = factorize_config_.acceptance;
  lc.max_candidates = config_.track.max_candidates;
  lc.max_radius = config_.track.max_radius;
  Admissible accept = tick.within;
  for (Index best = -1;;) {
    if (tick.timed) lc.deadline = std::max(tick.remaining(), 1e-9);
    const LocalSearchResult found = local_search<c64>(arm_->codebooks(), tick.p, current_, tick.ring, lc, tick.admissible, accept);
    r.candidates += found.scored;
    r.budget_exhausted = r.budget_exhausted || found.timed_out;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Candidate& c : found.accepted) {  // the least change; ties: the nearest to the goal
      const Index cost = change(tick, c.indices);
      const double dist = (arm_->end_effector(c.indices) - tick.goal).norm();
      if (best < 0 || cost < best || (cost == best && dist < nearest)) best = cost, nearest = dist, tick.chosen = c.indices, r.similarity = c.similarity;
    }
    if (!found.accepted.empty()) r.search = "local", r.radius = found.radius;
    if (tick.chosen.empty() && !found.best.indices.empty()) {
      const double dist = (arm_->end_effector(found.best.indices) - tick.goal).norm();
      if (dist < tick.fallback_distance) tick.fallback = found.best.indices, tick.fallback_distance = dist, r.similarity = found.best.similarity;
    }
    // Around a block a CML may need more steps than the states' distance: look again at the radii below
    // the best change found, for a configuration that costs less.
    if (found.accepted.empty() || tick.hops.empty() || best <= found.radius || tick.expired()) return;
    lc.max_radius = best - 1;
    const Index bound = best;
    accept = [&tick, this, bound](const std::vector<Index>& idx) { return tick.within(idx) && change(tick, idx) < bound; };
  }
}

void Controller::track_globally(Tick& tick, TrackResult& r) {
  // Any configuration within the tolerance will do (the rule then takes the one that changes the arm least),
  // so the factorizer accepts at the tick's threshold, without a ladder above it.
  FactorizeConfig fc = factorize_config_;
  fc.threshold = fc.threshold_floor = tick.threshold;
  for (Index attempt = 0; attempt <= config_.retries && tick.chosen.empty(); ++attempt) {
    if (tick.expired()) {
      r.budget_exhausted = true;
      return;
    }
    fc.seed = config_.factorize.seed + static_cast<std::uint64_t>(reaches_) + 1000003ULL * static_cast<std::uint64_t>(attempt);
    if (tick.timed) fc.deadline = std::max(tick.remaining(), 1e-9);
    const FactorizeResult f = factorize<c64>(arm_->codebooks(), tick.p, fc, current_, tick.admissible);
    r.inits += f.inits;
    if (tick.expired()) r.budget_exhausted = true;
    if (f.indices.empty()) continue;
    const Admissible within = [&tick](const std::vector<Index>& c) { return tick.within(c); };
    const std::vector<Index> least = least_change(f.accepted, within, tick.goal, {});
    if (!least.empty()) {  // the accepted configuration that changes the arm least, then closer still
      tick.chosen = least;
      if (pull_towards_current(tick, tick.chosen)) r.budget_exhausted = true;
      r.search = "global";
      r.similarity = product_similarity<c64>(arm_->codebooks(), tick.p, tick.p_norm, tick.chosen).by(fc.acceptance);
      return;
    }
    const double dist = (arm_->end_effector(f.indices) - tick.goal).norm();
    if (dist < tick.fallback_distance) tick.fallback = f.indices, tick.fallback_distance = dist, r.similarity = f.similarity;
  }
}

bool Controller::pull_towards_current(Tick& tick, std::vector<Index>& indices) const {
  // A descent on the change: the neighbourhood of radius 2 around the configuration, for one within the
  // tolerance (and admissible, and as similar as the threshold asks) that changes the arm less; repeated.
  LocalSearchConfig lc;
  lc.threshold = tick.threshold;
  lc.acceptance = factorize_config_.acceptance;
  lc.max_radius = 2;
  for (Index cost = change(tick, indices);;) {
    if (tick.expired()) return true;
    if (tick.timed) lc.deadline = std::max(tick.remaining(), 1e-9);
    const Admissible less = [&tick, this, cost](const std::vector<Index>& idx) { return change(tick, idx) < cost && tick.within(idx); };
    const LocalSearchResult found = local_search<c64>(arm_->codebooks(), tick.p, indices, tick.ring, lc, tick.admissible, less);
    if (found.accepted.empty()) return found.timed_out;
    for (const Candidate& c : found.accepted) {
      const Index k = change(tick, c.indices);
      if (k < cost) cost = k, indices = c.indices;
    }
  }
}

void Controller::finish_tick(Tick& tick, TrackResult& r) {
  const bool found = !tick.chosen.empty();
  const std::vector<Index> goal = found ? tick.chosen : tick.fallback;
  Motion m;
  if (!goal.empty()) m = move_to(goal, Round::Cmls, {}, tick.rounds.get());
  if (goal.empty() || !m.failure.empty()) {
    r.status = ReachStatus::Blocked;
    r.reason = goal.empty() ? "no admissible configuration near the current one or from the factorizer" : m.failure;
    r.search = "none";
    r.trajectory = {current_};
  } else {
    r.trajectory = std::move(m.trajectory);
    r.schedule = std::move(m.schedule);
    current_ = r.trajectory.back();
    for (const auto& path : m.segment_paths) {  // the steps the CMLs take (around a block: the long way)
      const Index steps = static_cast<Index>(path.size()) - 1;
      r.state_steps += steps;
      r.max_jump = std::max(r.max_jump, steps);
    }
    explain_tick(tick, r, found);
  }
  r.indices = current_;
  r.end_effector = arm_->end_effector(current_);
  r.displacement = std::hypot(r.end_effector.x() - r.target.x(), r.end_effector.y() - r.target.y());
  if (found && r.status != ReachStatus::Reached && r.displacement <= tick.tolerance) {  // just beyond the rim
    r.status = ReachStatus::Reached;
    r.reason += "; the end effector is within the tolerance of the target itself";
  }
  r.success = r.status == ReachStatus::Reached;
}

void Controller::explain_tick(const Tick& tick, TrackResult& r, bool found) const {
  const std::string how = r.search == "local" ? "a local search at radius " + show(r.radius)
                          : "the global factorizer (" + show(r.inits) + " initializations)";
  if (!found) {
    r.search = "nearest";
    if (r.status == ReachStatus::Reached) r.status = ReachStatus::BeyondTolerance;
    r.reason = (r.used_nearest ? r.reason + "; " : std::string()) + "nothing found within the tolerance " +
               show_short(tick.tolerance) + (r.budget_exhausted ? " before the deadline" : "") +
               "; moved to the nearest configuration found, " + show_short(tick.fallback_distance) + " from the target";
  } else if (r.status == ReachStatus::Reached) {
    r.reason = "within " + show_short((arm_->end_effector(current_) - tick.goal).norm()) + " of the target, found by " + how;
  } else {
    r.reason += "; tracked it within the tolerance, found by " + how;
  }
}

}  // namespace cmlarm
