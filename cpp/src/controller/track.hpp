// The tracking tick's steps (internal): Controller::track after its arguments are checked and its lock taken.
// Among the admissible configurations within the tolerance, the one that changes the arm least, found by a local
// search around the current configuration (local_search.hpp), then around the aim when the target lies beyond the
// bounds, and only when those find nothing by the global factorizer, warm from the current configuration; within
// the tick's budget. Then the same motion as a reach's (motion.hpp), round obstacles by the CMLs only.
#pragma once

#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include "cmlarm/controller.hpp"
#include "controller/aim.hpp"
#include "controller/around.hpp"
#include "controller/motion.hpp"

namespace cmlarm::detail {

/// One tick of a controller whose lock the caller holds: its clock, the encoded aim, the rules a configuration
/// must meet and what was found, filling in r (its tick, target, start, tolerance and aim set already).
class TrackingTick {
 public:
  using Clock = std::chrono::steady_clock;
  /// The tick's rules: `budget` seconds from `called` (infinite: no deadline).
  TrackingTick(Controller& c, TrackResult& r, const Aim& aim, double tolerance, Clock::time_point called, double budget);
  /// Looks for the configuration: locally near the target, then near the aim, then globally, while the budget lasts.
  void search();
  /// Moves there (or to the nearest admissible configuration found, or stays when blocked) and says how it went.
  void finish();

 private:
  MotionContext context() const { return MotionContext{*c_.arm_, c_.scene_, c_.current_, c_.config_}; }
  double remaining() const {
    return timed_ ? std::chrono::duration<double>(deadline_ - Clock::now()).count() : std::numeric_limits<double>::infinity();
  }
  bool expired() const { return timed_ && Clock::now() >= deadline_; }
  /// Has the tick's budget run out? (It says so in r.)
  bool spent();
  /// The local search around the current configuration for configurations `within_` accepts; around a block,
  /// again at the radii below the best change found.
  void track_locally(bool screen_first = false);
  /// The global factorizer at the tick's threshold, retried, warm from the current configuration.
  void track_globally();
  /// Moves a configuration within the tolerance to neighbours (radius 2) that change the arm less while
  /// they stay within it; true when the deadline cut it short.
  bool pull_towards_current(std::vector<Index>& indices) const;
  /// The change from the current configuration the rule minimizes: state steps, or with blocks the steps
  /// each CML needs.
  Index change(const std::vector<Index>& indices) const;
  void explain(bool found);

  Controller& c_;
  TrackResult& r_;
  const Aim aim_;
  Clock::time_point deadline_;
  bool timed_ = false;
  double tolerance_ = 0;
  double threshold_ = 0;  ///< no configuration within the tolerance is less similar (Arm::similarity_within)
  Eigen::Vector2d goal_ = Eigen::Vector2d::Zero();  ///< the target: ties and the nearest are measured from it
  Vector<c64> p_;         ///< the encoded aim
  double p_norm_ = 1;
  Admissible admissible_;  ///< valid, no blocked state, reachable by every CML, and a motion exists
  /// Ends within the tolerance of the target; when nothing does and the target lies beyond the bounds, of
  /// the aim (a target just beyond the rim may still be within the tolerance of some configuration).
  Admissible within_;
  std::vector<bool> ring_;
  std::vector<Index> sizes_;
  /// With blocks: per segment, the steps its CML needs to each state (-1: cannot get there). Without,
  /// empty, and a change is counted as state_steps counts it.
  std::vector<std::vector<Index>> hops_;
  /// around()'s copies and blocks, shared by the candidates' checks and the motion (the scene is the tick's)
  std::shared_ptr<AroundCache> cache_;
  std::vector<Index> chosen_;    ///< within the tolerance, by the minimum-change rule
  std::vector<Index> fallback_;  ///< the nearest admissible configuration seen, when nothing is within
  double fallback_distance_ = std::numeric_limits<double>::infinity();
};

}  // namespace cmlarm::detail
