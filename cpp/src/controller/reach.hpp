// The reach's steps (internal): Controller::reach after its arguments are checked and its lock taken. Aim at the
// target (aim.hpp); factorize the aim, retried when it lands beyond the tolerance and coarse to fine when
// config.coarse is set, then the minimum-change rule when config.min_change is (least_change.hpp); say what the
// factorization found; move there (motion.hpp: plan, schedule, round the obstacles); play.
#pragma once

#include "cmlarm/controller.hpp"
#include "cmlarm/local_search.hpp"
#include "controller/motion.hpp"

namespace cmlarm::detail {

/// One reach of a controller whose lock the caller holds, filling in r (its target, start, lengths and config
/// set already).
class Reaching {
 public:
  Reaching(Controller& c, ReachResult& r) : c_(c), r_(r) {}
  /// Every step; the controller then stands at r's final configuration.
  void run();

 private:
  MotionContext context() const { return MotionContext{*c_.arm_, c_.scene_, c_.current_, c_.config_}; }
  /// An obstacle moved into the arm where it stands: blocked, nothing moves (true).
  bool touching_obstacle();
  /// r.indices: the factorizations of the aim (coarse to fine when config.coarse is set), then the minimum-change
  /// rule when config.min_change is; r.status and r.reason say what was found.
  void factorize_with_retries();
  /// Factorizations of p from `base` (1 + up to `retries` while the closest lands beyond `good_enough` of
  /// r.aim), the closest kept in r with every count added; its distance from r.aim.
  double factorize_attempts(const Vector<c64>& p, const Admissible& ok, const FactorizeConfig& base, double good_enough);
  /// Coarse to fine: the configuration within the tolerance nearest r.aim among those the local search finds
  /// around r's factorization (true, and best its distance), or false.
  bool refine(const Vector<c64>& p, const Admissible& ok, double& best);
  /// min_change: from r's configuration (within the tolerance), a descent on the state steps from the current
  /// configuration: the neighbourhood of radius 2 searched for an admissible configuration `within` the
  /// tolerance that changes the arm less, repeated until none does.
  void descend_change(const Vector<c64>& p, const Admissible& ok, const Admissible& within);
  /// The local search's settings for refine and descend_change: the geometry first, at the tolerance's screen.
  LocalSearchConfig local_config() const;
  /// Says why a factorization gave no configuration, or whether it reached the tolerance.
  void explain_factorization(double distance);
  /// With obstacles and a target that was not reached: the reason says when the target lies in an obstacle.
  void explain_target_in_obstacle();
  /// The motion to r.indices (round the obstacles if need be: move_to's Round::CmlsAndSearch); blocked when there
  /// is none. True when a detour ended at another configuration within the tolerance (r.indices is that one).
  bool move();
  /// Plays r's trajectory (the current configuration when blocked): the end effector's path, where it ends, the
  /// displacement, success; the controller stands at the trajectory's end.
  void play();

  Controller& c_;
  ReachResult& r_;
};

}  // namespace cmlarm::detail
