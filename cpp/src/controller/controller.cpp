#include "cmlarm/controller.hpp"
#include "cmlarm/interrupt.hpp"
#include "cmlarm/local_search.hpp"
#include "factorize/target.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>
#include <unordered_map>

namespace cmlarm {

FactorizeConfig reach_factorize_config(const Arm& arm, const ReachConfig& config) {
  check_config(config);
  FactorizeConfig fc = config.factorize;
  fc.threshold = arm.similarity_at(config.aim * config.tolerance, config.factorize.acceptance);
  fc.threshold_floor = std::min(fc.threshold, arm.similarity_at(config.tolerance, config.factorize.acceptance));
  return fc;
}

Controller::Controller(std::shared_ptr<Arm> arm, ReachConfig config, std::vector<Index> start)
    : arm_(std::move(arm)), config_(std::move(config)) {
  if (!arm_) fail("arm", "is null");
  factorize_config_ = reach_factorize_config(*arm_, config_);
  if (config_.coarse > 0) {
    ReachConfig loose = config_;
    loose.tolerance = config_.coarse;
    loose.coarse = 0;
    coarse_config_ = reach_factorize_config(*arm_, loose);
  }
  // The tracking tick's screen, computed here (about 7 ms at d = 1024) so that no tick pays for it.
  track_threshold_ = arm_->similarity_within(config_.tolerance, factorize_config_.acceptance);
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

namespace {

/// The configurations of playing the plans: in parallel (step t moves every segment that still has a
/// step t) when order is null, else one segment after another in that order.
std::vector<std::vector<Index>> play_plans(const std::vector<std::vector<Index>>& paths, const std::vector<std::size_t>* order) {
  const std::size_t n = paths.size();
  std::vector<std::vector<Index>> traj;
  std::vector<Index> cfg(n);
  for (std::size_t k = 0; k < n; ++k) cfg[k] = paths[k].front();
  traj.push_back(cfg);
  if (!order) {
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
}

}  // namespace

void Controller::set_scene(Scene scene) {
  const WriteLock lock(this, mutex_);
  if (!scene.empty() && !(scene.link_radius() > 0))
    fail("scene", "has obstacles and a link radius of " + show(scene.link_radius()) +
                      "; a controller needs links of some thickness (> 0) to check the motion between poses");
  for (std::size_t i = 0; i < scene.shapes().size(); ++i) {
    const Shape& s = scene.shapes()[i];
    if (s.kind == ShapeKind::Floor ? s.center.y() > 0 : point_distance(s, Eigen::Vector2d::Zero()) <= scene.link_radius())
      fail("scene", "obstacles[" + show(i) + "] contains the arm's base (" +
                        (s.kind == ShapeKind::Floor ? "a floor above it" : "within the link radius of it") + "): no pose is clear");
  }
  scene_ = std::move(scene);
}

Scene Controller::scene() const {
  const ReadLock lock(this, mutex_);
  return scene_;
}

bool Controller::free_motion(const std::vector<Index>& a, const std::vector<Index>& b) const {
  const ReadLock lock(this, mutex_);
  arm_->check_indices(a, "a");
  arm_->check_indices(b, "b");
  return scene_.empty() || motion_free(a, b);
}

bool Controller::motion_free(const std::vector<Index>& a, const std::vector<Index>& b) const {
  const Eigen::VectorXd qa = arm_->angles(a), qb = arm_->angles(b);
  const auto& segs = arm_->spec().segments;
  Eigen::VectorXd turn = qb - qa;
  double sweep = 0;  // the farthest any point of the arm moves: each link's vector turns by |turn_k|
  for (Index k = 0; k < turn.size(); ++k) {
    if (segs[static_cast<std::size_t>(k)].ring) turn(k) = std::remainder(turn(k), 2 * M_PI);  // the way a ring steps
    sweep += segs[static_cast<std::size_t>(k)].length * std::abs(turn(k));
  }
  const Index samples = std::max<Index>(1, static_cast<Index>(std::ceil(sweep / sample_step(scene_.link_radius(), arm_->reach()))));
  poll_interrupt();
  Eigen::Matrix2Xd joints = Eigen::Matrix2Xd::Zero(2, turn.size() + 1);
  for (Index s = 1; s <= samples; ++s) {
    const Eigen::VectorXd q = qa + turn * (static_cast<double>(s) / static_cast<double>(samples));
    for (Index k = 0; k < q.size(); ++k)
      joints.col(k + 1) = joints.col(k) + segs[static_cast<std::size_t>(k)].length * Eigen::Vector2d(std::cos(q(k)), std::sin(q(k)));
    if (!scene_.free(joints)) return false;
  }
  return true;
}

Controller::Schedule Controller::schedule(const std::vector<std::vector<Index>>& paths) const {
  const std::size_t n = paths.size();
  auto all_valid = [&](const std::vector<std::vector<Index>>& traj) {
    if (!std::all_of(traj.begin(), traj.end(), [&](const auto& c) { return arm_->valid(c); })) return false;
    if (scene_.empty()) return true;
    for (std::size_t t = 1; t < traj.size(); ++t)
      if (!motion_free(traj[t - 1], traj[t])) return false;
    return true;
  };
  auto traj = play_plans(paths, nullptr);
  if (all_valid(traj)) return {std::move(traj), "parallel"};
  if (n <= 6) {  // every sequential order (n! <= 720)
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    do {
      traj = play_plans(paths, &order);
      if (all_valid(traj)) {
        std::string name = "sequential";
        for (std::size_t k : order) name += " " + show(k);
        return {std::move(traj), name};
      }
    } while (std::next_permutation(order.begin(), order.end()));
  }
  return {{}, "none"};
}

void Controller::check_target(const Eigen::Vector2d& target) {
  if (!target.allFinite())
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); coordinates must be finite");
  if (std::hypot(target.x(), target.y()) > kMaxTargetDistance)
    fail("target", "is (" + show(target.x()) + ", " + show(target.y()) + "); farther than " + kMaxTargetDistanceText +
                       " from the base");
}

Controller::Aim Controller::classify(const Eigen::Vector2d& t) const {
  const Bounds& b = arm_->bounds();
  const double from_base = std::hypot(t.x(), t.y());
  Aim a;
  a.point = b.nearest(t);
  a.used_nearest = a.point != t;
  if (arm_->spec().constrained && t.y() < 0) {
    a.status = ReachStatus::BelowFloor;
    a.reason = "the target is below the floor (y = " + show_short(t.y()) + "); aiming at the nearest point above it";
  } else if (from_base < b.inner_radius()) {
    a.status = ReachStatus::OutOfReach;
    a.reason = "the target is " + show_short(from_base) + " from the base, inside the inner radius " +
               show_short(b.inner_radius()) + "; aiming at the nearest point outside it";
  } else if (a.used_nearest && from_base <= arm_->reach()) {
    a.status = ReachStatus::OutOfReach;
    a.reason = "the target is outside the arm's bounds (the hull of its joint ranges; " + show_short(from_base) +
               " from the base, reach " + show_short(arm_->reach()) + "); aiming at the nearest point within them";
  } else if (a.used_nearest) {
    a.status = ReachStatus::OutOfReach;
    a.reason = "the target is beyond the arm's reach (" + show_short(from_base) + " from the base, reach " +
               show_short(arm_->reach()) + "); aiming at the nearest point within it";
  }
  return a;
}

Admissible Controller::admissible() const {
  const bool limits = limited(arm_->spec()), blocks = arm_->any_blocked(), obstacles = !scene_.empty();
  if (!limits && !blocks && !obstacles) return {};
  // Per segment, the states its CML can get to from where it stands now (O(n + e) each); a blocked state is
  // never admissible, not even the one a segment stands on.
  std::vector<std::vector<Index>> hops;
  if (blocks)
    for (Index k = 0; k < arm_->num_segments(); ++k) hops.push_back(arm_->cml(k).hops_from(current_[static_cast<std::size_t>(k)]));
  return [this, limits, obstacles, hops = std::move(hops)](const std::vector<Index>& idx) {
    for (std::size_t k = 0; k < hops.size(); ++k)
      if (hops[k][static_cast<std::size_t>(idx[k])] < 0 || arm_->cml(static_cast<Index>(k)).node_blocked(idx[k])) return false;
    if (limits && !arm_->valid(idx)) return false;
    return !obstacles || scene_.free(arm_->joints(idx));  // the pose clear of every obstacle
  };
}

double Controller::factorize_attempts(ReachResult& r, const Vector<c64>& p, const Admissible& ok,
                                      const FactorizeConfig& base, double good_enough) {
  const auto distance = [&](const FactorizeResult& f) {
    return f.indices.empty() ? std::numeric_limits<double>::infinity() : (arm_->end_effector(f.indices) - r.aim).norm();
  };
  FactorizeConfig fc = base;
  fc.seed = config_.factorize.seed + static_cast<std::uint64_t>(reaches_);
  // The arm sees where its end effector would be: a factorization that lands beyond `good_enough` of the
  // aim is retried with fresh restarts, up to `retries` times; the closest wins. Counts add to r's.
  const Index inits0 = r.factorization.inits, iterations0 = r.factorization.iterations, attempts0 = r.attempts;
  FactorizeResult first = factorize<c64>(arm_->codebooks(), p, fc, current_, ok);
  double best = distance(first);
  Index inits = first.inits, iterations = first.iterations, attempts = 1;
  FactorizeResult chosen = std::move(first);
  for (Index attempt = 1; best > good_enough && attempt <= config_.retries; ++attempt) {
    FactorizeConfig again = fc;
    again.seed = fc.seed + 1000003ULL * static_cast<std::uint64_t>(attempt);
    FactorizeResult f = factorize<c64>(arm_->codebooks(), p, again, current_, ok);
    inits += f.inits, iterations += f.iterations, ++attempts;
    if (distance(f) < best) best = distance(f), chosen = std::move(f);
  }
  r.factorization = std::move(chosen);
  r.factorization.inits = inits0 + inits;  // the record counts every initialization spent
  r.factorization.iterations = iterations0 + iterations;
  r.attempts = attempts0 + attempts;
  return best;
}

bool Controller::refine(ReachResult& r, const Vector<c64>& p, const Admissible& ok, double& best) const {
  if (r.factorization.indices.empty()) return false;
  LocalSearchConfig lc;
  lc.screen_first = true;  // the geometry first: few neighbours are within a tight tolerance
  lc.threshold = r.config.tolerance <= config_.tolerance  // a smaller tolerance: the same screen holds
                     ? track_threshold_
                     : arm_->similarity_within(r.config.tolerance, factorize_config_.acceptance);
  lc.acceptance = factorize_config_.acceptance;
  lc.max_candidates = config_.track.max_candidates;
  lc.max_radius = config_.track.max_radius;
  const Eigen::Vector2d aim = r.aim;
  const double tol = r.config.tolerance;
  const Admissible within = [&](const std::vector<Index>& c) { return (arm_->end_effector(c) - aim).norm() <= tol; };
  std::vector<bool> ring;
  for (const auto& s : arm_->spec().segments) ring.push_back(s.ring);
  const LocalSearchResult found = local_search<c64>(arm_->codebooks(), p, r.factorization.indices, ring, lc, ok, within);
  if (found.accepted.empty()) return false;
  const Candidate* pick = nullptr;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Candidate& c : found.accepted) {
    const double dist = (arm_->end_effector(c.indices) - aim).norm();
    if (dist < nearest) nearest = dist, pick = &c;
  }
  r.factorization.indices = pick->indices;
  set_similarity(r.factorization, product_similarity<c64>(arm_->codebooks(), p, static_cast<double>(p.norm()), pick->indices),
                 factorize_config_.acceptance);
  r.factorization.reason += "; refined to the tolerance by a local search (radius " + show(found.radius) + ", " +
                            show(found.scored) + " candidates)";
  best = nearest;
  return true;
}

void Controller::factorize_with_retries(ReachResult& r) {
  const bool coarse = config_.coarse > 0;
  const Vector<c64> p = arm_->encoder().encode_point<c64>(r.aim);
  const Admissible ok = admissible();
  r.factorization = FactorizeResult{};
  r.attempts = 0;
  const FactorizeConfig& first = coarse ? coarse_config_ : factorize_config_;
  r.threshold_start = first.threshold;
  r.threshold_floor = first.threshold_floor;
  double best = factorize_attempts(r, p, ok, first, coarse ? config_.coarse : r.config.tolerance);
  // Coarse to fine: the loose factorization refined locally, else the factorizer at the tolerance itself.
  if (coarse && best > r.config.tolerance && !refine(r, p, ok, best)) {
    const double loose = best;
    FactorizeResult coarse_result = r.factorization;
    r.threshold_start = factorize_config_.threshold;
    r.threshold_floor = factorize_config_.threshold_floor;
    best = factorize_attempts(r, p, ok, factorize_config_, r.config.tolerance);
    if (loose < best) {  // the coarse one was closer after all: keep it, with every count
      const Index inits = r.factorization.inits, iterations = r.factorization.iterations;
      r.factorization = std::move(coarse_result);
      r.factorization.inits = inits, r.factorization.iterations = iterations;
      best = loose;
    }
  }
  if (config_.min_change) {
    const Eigen::Vector2d aim = r.aim;
    const Admissible within = [&](const std::vector<Index>& c) { return (arm_->end_effector(c) - aim).norm() <= r.config.tolerance; };
    r.factorization.indices = least_change(r.factorization.accepted, within, aim, r.factorization.indices);
    if (!r.factorization.indices.empty() && within(r.factorization.indices)) descend_change(r, p, ok, within);
    set_similarity(r.factorization, product_similarity<c64>(arm_->codebooks(), p, static_cast<double>(p.norm()), r.factorization.indices),
                   factorize_config_.acceptance);
    best = (arm_->end_effector(r.factorization.indices) - aim).norm();
  }
  r.indices = r.factorization.indices;
  explain_factorization(r, best);
}

void Controller::descend_change(ReachResult& r, const Vector<c64>& p, const Admissible& ok, const Admissible& within) const {
  LocalSearchConfig lc;
  lc.screen_first = true;  // the geometry first: few neighbours are within a tight tolerance
  lc.threshold = r.config.tolerance <= config_.tolerance ? track_threshold_
                                                         : arm_->similarity_within(r.config.tolerance, factorize_config_.acceptance);
  lc.acceptance = factorize_config_.acceptance;
  lc.max_candidates = config_.track.max_candidates;
  lc.max_radius = 2;
  std::vector<bool> ring;
  for (const auto& s : arm_->spec().segments) ring.push_back(s.ring);
  const auto sizes = arm_->sizes();
  std::vector<Index>& at = r.factorization.indices;
  Index cost = state_steps(at, current_, sizes, ring);
  for (Index rounds = 0;; ++rounds) {
    const Index bound = cost;
    const Admissible less = [&](const std::vector<Index>& c) { return state_steps(c, current_, sizes, ring) < bound && within(c); };
    const LocalSearchResult found = local_search<c64>(arm_->codebooks(), p, at, ring, lc, ok, less);
    if (found.accepted.empty()) {
      if (rounds) r.factorization.reason += "; then " + show(rounds) + " descent steps on the change (" + show(cost) + " state steps)";
      return;
    }
    for (const Candidate& c : found.accepted) {
      const Index k = state_steps(c.indices, current_, sizes, ring);
      if (k < cost) cost = k, at = c.indices;
    }
  }
}

std::vector<Index> Controller::least_change(const std::vector<std::vector<Index>>& candidates, const Admissible& within,
                                            const Eigen::Vector2d& goal, const std::vector<Index>& otherwise) const {
  std::vector<bool> ring;
  for (const auto& s : arm_->spec().segments) ring.push_back(s.ring);
  const auto sizes = arm_->sizes();
  std::vector<Index> best = otherwise;
  Index fewest = std::numeric_limits<Index>::max();
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates) {
    if (!within(c)) continue;
    const double dist = (arm_->end_effector(c) - goal).norm();
    const Index steps = state_steps(c, current_, sizes, ring);
    if (steps < fewest || (steps == fewest && dist < nearest)) best = c, fewest = steps, nearest = dist;
  }
  return best;
}

void Controller::explain_factorization(ReachResult& r, double distance) const {
  const double tol = r.config.tolerance;
  if (r.indices.empty()) {
    r.status = ReachStatus::Blocked;
    r.reason = std::string("no admissible configuration: every one decoded ") +
               (limited(arm_->spec()) ? "broke the limits" : "") +
               (limited(arm_->spec()) && arm_->any_blocked() ? " or " : "") +
               (arm_->any_blocked() ? "needs a state some segment cannot get to" : "") + " (" + r.factorization.reason + ")";
  } else if (r.status == ReachStatus::Reached) {
    if (distance <= tol) {
      r.reason = "reached within " + show_short(distance) + " (" + r.factorization.reason + ")";
    } else {
      r.status = ReachStatus::BeyondTolerance;
      r.reason = "the best configuration found ends " + show_short(distance) + " from the target, beyond the tolerance " +
                 show_short(tol) + ", after " + show(r.attempts) + " factorizations (" + show(r.factorization.inits) +
                 " initializations): a hole of the workspace, or a target the factorizer missed";
    }
  }
}

Controller::Motion Controller::move_to(const std::vector<Index>& goal, Round round, const Admissible& alternative,
                                       Rounds* rounds) const {
  Motion m;
  // Each segment's CML plans from its current state to the desired one; all of them in parallel.
  for (Index k = 0; k < arm_->num_segments(); ++k) {
    const auto plan = arm_->cml(k).plan(current_[static_cast<std::size_t>(k)], goal[static_cast<std::size_t>(k)], config_.plan);
    if (!plan.arrived()) {
      m.failure = "segment " + show(k) + " cannot get there: " + plan.reason;
      m.segment_paths.clear();
      return m;
    }
    m.segment_paths.push_back(plan.nodes);
  }
  Schedule s = schedule(m.segment_paths);
  m.trajectory = std::move(s.trajectory);
  m.schedule = std::move(s.name);
  const auto steps = [](const Motion& x) { return static_cast<Index>(x.trajectory.size()) - 1; };
  // Is the CMLs' motion within 1.2x of the fewest steps any motion could take (each segment's hops to its goal
  // along its CML's graph, the obstacles ignored)? (Every hop is there: it got to the goal with more blocks.)
  const auto short_enough = [&](const Motion& x) {
    Index fewest = 0;
    for (Index k = 0; k < arm_->num_segments(); ++k)
      fewest += arm_->cml(k).hops_from(current_[static_cast<std::size_t>(k)])[static_cast<std::size_t>(goal[static_cast<std::size_t>(k)])];
    return steps(x) * 5 <= fewest * 6;
  };
  if (m.trajectory.empty() && !scene_.empty() && round == Round::Cmls) {  // a tick's: however long
    Motion d = around(goal, rounds);
    if (d.failure.empty()) return d;
    m.failure = "no schedule of the segment plans keeps the arm clear of the obstacles, nor do the CMLs with the "
                "colliding states blocked (" + d.failure + ")";
  } else if (m.trajectory.empty() && !scene_.empty() && round == Round::CmlsAndSearch) {
    Motion d = around(goal, rounds);  // the CMLs with the colliding states blocked, one segment after another
    // Taken when short enough; otherwise the shorter of it and the shortest path, if the search finds that
    // within its budget.
    if (d.failure.empty() && short_enough(d)) return d;
    const Motion cml_motion = d;
    d = detour(goal);  // to the factorizer's configuration first: the shortest path there
    if (cml_motion.failure.empty()) return d.failure.empty() && steps(d) < steps(cml_motion) ? d : cml_motion;
    const std::string cmls = cml_motion.failure;
    if (d.failure.empty()) return d;
    if (alternative && d.failure.find("ran out") != std::string::npos) {  // walled off: any other within the tolerance
      d = detour(goal, alternative);
      if (d.failure.empty()) return d;
    }
    m.failure = "no schedule of the segment plans keeps the arm clear of the obstacles, nor do the CMLs with the "
                "colliding states blocked (" + cmls + "), and " + d.failure;
  } else if (m.trajectory.empty() && !scene_.empty())
    m.failure = "no schedule of the segment plans (in parallel, or one segment after another) keeps every pose of the "
                "motion clear of the obstacles" + std::string(limited(arm_->spec()) ? " and within the arm's limits" : "");
  else if (m.trajectory.empty())
    m.failure = arm_->spec().constrained
                    ? "no schedule of the segment plans keeps the arm off the floor and uncrossed"
                    : "no schedule of the segment plans keeps every joint within its range (the states are the links' "
                      "own angles: moving one link turns the next joint)";
  return m;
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

ReachResult Controller::reach(const Eigen::Vector2d& target, std::optional<double> tolerance) {
  const double tol = tolerance.value_or(config_.tolerance);
  if (!(std::isfinite(tol) && tol > 0)) fail("tolerance", "is " + show(tol) + "; must be finite and > 0");
  const WriteLock lock(this, mutex_);
  check_target(target);
  ReachResult r;
  r.target = target;
  r.start = current_;
  r.lengths = arm_->lengths();
  r.config = config_;
  r.config.tolerance = tol;
  const Aim aim = classify(target);
  take_aim(r, aim);
  if (!scene_.empty()) {
    const Index touching = scene_.first_contact(arm_->joints(current_));
    if (touching >= 0) {  // an obstacle moved into the arm: no motion from here is clear
      r.status = ReachStatus::Blocked;
      r.reason = "the arm touches obstacles[" + show(touching) + "] where it stands: no motion from here is clear";
      ++reaches_;
      play(r);
      return r;
    }
  }
  factorize_with_retries(r);
  ++reaches_;
  if (!scene_.empty() && r.status != ReachStatus::Reached)
    for (std::size_t i = 0; i < scene_.shapes().size(); ++i)
      if (point_distance(scene_.shapes()[i], r.aim) <= scene_.link_radius()) {
        r.reason = "the target is inside obstacles[" + show(i) + "] (within the link radius of it): no clear pose "
                   "reaches it; " + r.reason;
        break;
      }
  if (r.status != ReachStatus::Blocked) {
    // with obstacles, a detour may end at another configuration within the tolerance of the aim, free where
    // the factorizer's is walled off
    const Eigen::Vector2d aim_point = r.aim;
    const Admissible within = scene_.empty() ? Admissible{} : Admissible([this, aim_point, tol](const std::vector<Index>& c) {
      return (arm_->end_effector(c) - aim_point).norm() <= tol;
    });
    Motion m = move_to(r.indices, Round::CmlsAndSearch, r.status == ReachStatus::Reached ? within : Admissible{});
    r.segment_paths = std::move(m.segment_paths);
    r.trajectory = std::move(m.trajectory);
    r.schedule = std::move(m.schedule);
    if (!m.failure.empty()) {
      r.status = ReachStatus::Blocked;
      r.reason = std::move(m.failure);
    } else if (r.trajectory.back() != r.indices) {
      r.indices = r.trajectory.back();
      play(r);
      r.reason = "reached within " + show_short(r.displacement) + ": the factorizer's configuration is walled off by "
                 "the obstacles, and a detour ended at another within the tolerance";
      return r;
    }
  }
  play(r);
  return r;
}

}  // namespace cmlarm
