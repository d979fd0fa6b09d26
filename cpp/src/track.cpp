// Controller::track, the tracking tick: the minimum-change configuration within the tolerance, found near
// the current configuration first (controller.hpp).
#include "cmlarm/controller.hpp"
#include "cmlarm/local_search.hpp"
#include "target.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace cmlarm {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

/// One tick's state: its clock, the encoded aim, the rules a configuration must meet, and what was found.
struct Controller::Tick {
  Clock::time_point start, deadline;
  bool timed = false;
  double tolerance = 0;
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  ///< the target: ties and the nearest are measured from it
  Vector<c64> p;
  double p_norm = 1;
  Admissible admissible;          ///< valid, reachable by every CML, and a motion exists (constrained arms)
  /// Ends within the tolerance of the target; when nothing does and the target lies beyond the bounds, of
  /// the aim (a target just beyond the rim may still be within the tolerance of some configuration).
  Admissible within;
  std::vector<bool> ring;
  std::vector<Index> sizes;
  std::vector<Index> chosen;      ///< within the tolerance, by the minimum-change rule
  std::vector<Index> fallback;    ///< the nearest admissible configuration seen, when nothing is within
  double fallback_distance = std::numeric_limits<double>::infinity();

  double remaining() const {
    return timed ? std::chrono::duration<double>(deadline - Clock::now()).count() : std::numeric_limits<double>::infinity();
  }
  bool expired() const { return timed && Clock::now() >= deadline; }
};

namespace {

/// One state from `from` towards `to` on a factor of m states (the shorter way round a ring).
Index step_towards(Index from, Index to, Index m, bool ring) {
  if (from == to) return from;
  if (!ring) return from + (to > from ? 1 : -1);
  const Index up = ((to - from) % m + m) % m;  // steps going up
  return up <= m - up ? (from + 1) % m : (from - 1 + m) % m;
}

}  // namespace

TrackResult Controller::track(const Eigen::Vector2d& target, std::optional<double> deadline, std::optional<double> tolerance) {
  const auto called = Clock::now();
  const double budget = deadline.value_or(config_.track.deadline);
  if (!(budget > 0)) fail("deadline", "is " + show(budget) + "; a tick's budget must be > 0 seconds (inf for none)");
  const double tol = tolerance.value_or(config_.tolerance);
  if (!(std::isfinite(tol) && tol > 0)) fail("tolerance", "is " + show(tol) + "; must be finite and > 0");
  const WriteLock lock(this, mutex_);
  check_target(target);
  TrackResult r;
  r.tick = ticks_++;
  r.target = target;
  r.start = current_;
  r.tolerance = tol;
  r.threshold = factorize_config_.threshold_floor;
  const Aim aim = classify(target);
  r.aim = aim.point;
  r.used_nearest = aim.used_nearest;
  r.status = aim.status;
  r.reason = aim.reason;

  Tick tick;
  tick.start = called;
  tick.timed = std::isfinite(budget);
  tick.deadline = called + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tick.timed ? budget : 0.0));
  tick.tolerance = tol;
  tick.aim = aim.point;
  tick.goal = target;
  tick.p = arm_->encoder().encode_point<c64>(aim.point);
  tick.p_norm = static_cast<double>(tick.p.norm());
  for (const auto& s : arm_->spec().segments) tick.ring.push_back(s.ring), tick.sizes.push_back(s.states);
  const Admissible base = admissible();
  const bool constrained = arm_->spec().constrained;
  tick.admissible = [this, base, constrained](const std::vector<Index>& idx) {
    if (base && !base(idx)) return false;
    return !constrained || move_to(idx).failure.empty();  // a motion that keeps the limits all the way
  };
  const auto near = [this, tol](const Eigen::Vector2d& point) {
    return [this, tol, point](const std::vector<Index>& idx) { return (arm_->end_effector(idx) - point).norm() <= tol; };
  };
  const Admissible near_target = near(target), near_aim = near(aim.point);
  tick.within = near_target;

  // Nothing is within the tolerance of a target farther than it beyond the bounds: then the aim's neighbours.
  if ((target - aim.point).norm() <= tol) track_locally(tick, r);
  if (tick.chosen.empty() && aim.used_nearest && !tick.expired()) {  // the target beyond the rim: its nearest point will do
    tick.within = near_aim;
    track_locally(tick, r);
  }
  if (tick.chosen.empty() && config_.track.global_search && !tick.expired()) track_globally(tick, r);
  ++reaches_;
  finish_tick(tick, r);
  r.latency_s = std::chrono::duration<double>(Clock::now() - called).count();
  return r;
}

void Controller::track_locally(Tick& tick, TrackResult& r) const {
  LocalSearchConfig lc;
  lc.threshold = r.threshold;
  lc.acceptance = factorize_config_.acceptance;
  lc.max_candidates = config_.track.max_candidates;
  lc.max_radius = config_.track.max_radius;
  if (tick.timed) lc.deadline = std::max(tick.remaining(), 1e-9);
  const LocalSearchResult found = local_search<c64>(arm_->codebooks(), tick.p, current_, tick.ring, lc, tick.admissible, tick.within);
  r.candidates += found.scored;
  r.budget_exhausted = r.budget_exhausted || found.timed_out;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Candidate& c : found.accepted) {  // ties of the minimum-change rule: the nearest to the goal
    const double dist = (arm_->end_effector(c.indices) - tick.goal).norm();
    if (dist < nearest) nearest = dist, tick.chosen = c.indices, r.similarity = c.similarity;
  }
  if (!tick.chosen.empty()) {
    r.search = "local";
    r.radius = found.radius;
  } else if (!found.best.indices.empty() && (arm_->end_effector(found.best.indices) - tick.goal).norm() < tick.fallback_distance) {
    tick.fallback = found.best.indices;
    tick.fallback_distance = (arm_->end_effector(found.best.indices) - tick.goal).norm();
    r.similarity = found.best.similarity;
  }
}

void Controller::track_globally(Tick& tick, TrackResult& r) {
  // Any configuration within the tolerance will do (the rule then takes the one that changes the arm least),
  // so the factorizer accepts at the similarity of the tolerance itself, without a ladder above it.
  FactorizeConfig fc = factorize_config_;
  fc.threshold = fc.threshold_floor;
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
    if (tick.within(f.indices)) {  // the accepted configuration that changes the arm least, then closer still
      tick.chosen = least_change(f.accepted, tick.within, tick.goal, f.indices);
      pull_towards_current(tick, tick.chosen);
      r.search = "global";
      r.similarity = product_similarity<c64>(arm_->codebooks(), tick.p, tick.p_norm, tick.chosen).by(fc.acceptance);
      return;
    }
    const double dist = (arm_->end_effector(f.indices) - tick.goal).norm();
    if (dist < tick.fallback_distance) {
      tick.fallback = f.indices, tick.fallback_distance = dist;
      r.similarity = f.similarity;
    }
  }
}

void Controller::pull_towards_current(Tick& tick, std::vector<Index>& indices) const {
  const double threshold = factorize_config_.threshold_floor;
  for (bool moved = true; moved && !tick.expired();) {
    moved = false;
    for (std::size_t k = 0; k < indices.size(); ++k) {
      if (indices[k] == current_[k]) continue;
      std::vector<Index> closer = indices;
      closer[k] = step_towards(indices[k], current_[k], tick.sizes[k], tick.ring[k]);
      const double sim = product_similarity<c64>(arm_->codebooks(), tick.p, tick.p_norm, closer).by(factorize_config_.acceptance);
      if (sim >= threshold && tick.within(closer) && tick.admissible(closer)) indices = std::move(closer), moved = true;
    }
  }
}

void Controller::finish_tick(Tick& tick, TrackResult& r) {
  const bool found = !tick.chosen.empty();
  const std::vector<Index> goal = found ? tick.chosen : tick.fallback;
  Motion m;
  if (!goal.empty()) m = move_to(goal);
  if (goal.empty() || !m.failure.empty()) {
    r.status = ReachStatus::Blocked;
    r.reason = goal.empty() ? "no admissible configuration near the current one or from the factorizer" : m.failure;
    r.search = "none";
    r.trajectory = {current_};
  } else {
    r.trajectory = std::move(m.trajectory);
    r.schedule = std::move(m.schedule);
    current_ = r.trajectory.back();
    const std::string how = r.search == "local" ? "a local search at radius " + show(r.radius)
                            : r.search == "global" ? "the global factorizer (" + show(r.inits) + " initializations)"
                                                   : "the best configuration seen";
    if (!found && r.status == ReachStatus::Reached) {
      r.status = ReachStatus::BeyondTolerance;
      r.reason = "nothing found within the tolerance " + show_short(tick.tolerance) + (r.budget_exhausted ? " before the deadline" : "") +
                 "; moved to the nearest configuration found, " + show_short(tick.fallback_distance) + " from the target";
    } else if (found && r.status == ReachStatus::Reached) {
      r.reason = "within " + show_short((arm_->end_effector(current_) - tick.goal).norm()) + " of the target, found by " + how;
    } else if (found) {
      r.reason += "; tracked it within the tolerance, found by " + how;
    }
    if (!found) r.search = "nearest";
  }
  r.indices = current_;
  r.end_effector = arm_->end_effector(current_);
  r.displacement = std::hypot(r.end_effector.x() - r.target.x(), r.end_effector.y() - r.target.y());
  if (found && r.status != ReachStatus::Reached && r.displacement <= tick.tolerance) {  // just beyond the rim
    r.status = ReachStatus::Reached;
    r.reason += "; the end effector is within the tolerance of the target itself";
  }
  r.success = r.status == ReachStatus::Reached;
  r.state_steps = state_steps(r.start, r.indices, tick.sizes, tick.ring);
  r.max_jump = largest_step(r.start, r.indices, tick.sizes, tick.ring);
}

}  // namespace cmlarm
