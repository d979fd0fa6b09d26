// The controller that chains FPE, factorization and the segment CMLs (paper Sec. III.B, III.D, IV).
//
// A reach, in named steps: classify the target against the bounds (aim at the nearest point within
// them when it lies outside); factorize the aim with the thresholds that follow from the tolerance,
// accepting only admissible configurations (valid, and reachable by every segment's CML given its
// blocks), retried when it lands beyond the tolerance; plan each segment; schedule the plans (in
// parallel, or one segment after another when the limits demand it); play. No step enumerates the
// configurations; the workspace table is an opt-in tool.
//
// A tracking tick (track) is the controller's second entry point, for a target that moved a little since
// the last tick: among the admissible configurations within the tolerance it takes the one that changes
// the arm least (fewest state steps summed over segments; ties to the nearest to the target), found by a
// local factorization around the current configuration (local_search.hpp) and only when that finds
// nothing by the global factorizer, warm from the current configuration; then the same plan, schedule
// and play as a reach.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cmlarm/arm.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/lock.hpp"
#include "cmlarm/reach_config.hpp"
#include "cmlarm/reach_result.hpp"
#include "cmlarm/scene.hpp"
#include "cmlarm/track_result.hpp"

namespace cmlarm {

/// The factorizer settings a controller uses for `config` on `arm`: config.factorize with the thresholds
/// that follow from the tolerance, threshold = arm.similarity_at(aim * tolerance) and threshold_floor =
/// the smaller of that and arm.similarity_at(tolerance) (by the factorizer's acceptance measure). Throws
/// unless check_config(config) passes.
FactorizeConfig reach_factorize_config(const Arm& arm, const ReachConfig& config);

/// Reaches targets with one arm, shared with whoever else holds it: blocking a state or an edge of a
/// segment's CML through any holder changes the next reach.
class Controller {
 public:
  explicit Controller(std::shared_ptr<Arm> arm, ReachConfig config = {}, std::vector<Index> start = {});
  /// Takes the arm over (no one else holds it).
  explicit Controller(Arm arm, ReachConfig config = {}, std::vector<Index> start = {});
  const Arm& arm() const { return *arm_; }
  Arm& arm() { return *arm_; }
  const std::shared_ptr<Arm>& shared_arm() const { return arm_; }
  const ReachConfig& config() const { return config_; }
  /// The factorizer settings every reach starts from (reach_factorize_config of the arm and config,
  /// computed once); each reach seeds it with config.factorize.seed + the number of reaches before it.
  const FactorizeConfig& factorize_config() const { return factorize_config_; }
  /// A copy: another thread's reach may change it.
  std::vector<Index> current() const;
  /// The obstacles in the arm's plane (none by default; scene.hpp). With obstacles, a configuration whose pose
  /// touches one is inadmissible to the factorizer and the tick, and a motion is played only when every pose of
  /// it is free: between two consecutive configurations of a schedule the angles are sampled so that no point
  /// of the arm moves more than sample_step(link radius, reach) from one check to the next (a link's point that
  /// crossed an obstacle between two checks would be within that step of it at one of them; the step is the link
  /// radius unless that is below 1/1000 of the reach). Throws unless the
  /// scene's link radius is > 0 when it has obstacles. It may change between reaches and ticks (moving
  /// obstacles); a reach or tick sees the scene set before it began.
  void set_scene(Scene scene);
  /// A copy.
  Scene scene() const;
  /// Is the motion from configuration a to b (any two, typically one state apart) clear of the scene's obstacles,
  /// sampled as set_scene says (b's pose included, a's not)? True with no obstacles.
  bool free_motion(const std::vector<Index>& a, const std::vector<Index>& b) const;
  void set_current(const std::vector<Index>& indices);
  /// Reach a target: classify it against the bounds, factorize (seeded with the current
  /// configuration, retried when it lands beyond the tolerance), plan every segment, schedule the
  /// plans, move. The controller then stands at the result's final configuration. `tolerance` (> 0)
  /// overrides config().tolerance for this reach: what it is judged by, what the retries and the
  /// coarse-to-fine refinement aim at (the 3D arm asks its plane for less than its own tolerance); the
  /// factorizer's thresholds stay config()'s. The result's config says which tolerance it was.
  ReachResult reach(const Eigen::Vector2d& target, std::optional<double> tolerance = std::nullopt);
  /// One control tick towards a target near the last one (see the top of this header). `deadline`
  /// (seconds, > 0) overrides config().track.deadline; `tolerance` (> 0) overrides config().tolerance for
  /// this tick (the 3D arm asks its plane for less than its own tolerance). The controller then stands
  /// at the result's configuration; a bad target leaves it where it was.
  TrackResult track(const Eigen::Vector2d& target, std::optional<double> deadline = std::nullopt,
                    std::optional<double> tolerance = std::nullopt);

 private:
  /// Where a target leads: the point to factorize, and the status that follows from the bounds alone.
  struct Aim {
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
    bool used_nearest = false;
    ReachStatus status = ReachStatus::Reached;  ///< provisional when Reached: decided by the configuration found
    std::string reason;
  };
  /// The motion from the current configuration to a goal: each segment's plan and the schedule played.
  struct Motion {
    std::vector<std::vector<Index>> segment_paths, trajectory;
    std::string schedule;
    std::string failure;  ///< why there is no motion ("" when there is one)
  };
  struct Tick;
  /// Copies what the bounds tell of a target into a reach's or a tick's result.
  template <class Result>
  static void take_aim(Result& r, const Aim& a) {
    r.aim = a.point;
    r.used_nearest = a.used_nearest;
    r.status = a.status;
    r.reason = a.reason;
  }
  /// A sequence of configurations played together, and its name ("parallel", "sequential 2 0 1", "none").
  struct Schedule {
    std::vector<std::vector<Index>> trajectory;
    std::string name;
  };
  static void check_target(const Eigen::Vector2d& target);
  Aim classify(const Eigen::Vector2d& target) const;
  /// Configurations the factorizer may accept now: valid, and every state reachable by its CML.
  Admissible admissible() const;
  void factorize_with_retries(ReachResult& r);
  /// Factorizations of p from `base` (1 + up to `retries` while the closest lands beyond `good_enough` of
  /// r.aim), the closest kept in r with every count added; its distance from r.aim.
  double factorize_attempts(ReachResult& r, const Vector<c64>& p, const Admissible& ok, const FactorizeConfig& base,
                            double good_enough);
  /// Coarse to fine: the configuration within the tolerance nearest r.aim among those the local search finds
  /// around r's factorization (true, and best its distance), or false.
  bool refine(ReachResult& r, const Vector<c64>& p, const Admissible& ok, double& best) const;
  /// Of the candidates `within` accepts, the one fewest state steps from the current configuration (ties:
  /// the nearest to `goal`); `otherwise` when there is none.
  std::vector<Index> least_change(const std::vector<std::vector<Index>>& candidates, const Admissible& within,
                                  const Eigen::Vector2d& goal, const std::vector<Index>& otherwise) const;
  /// min_change: from r's configuration (within the tolerance), a descent on the state steps from the current
  /// configuration: the neighbourhood of radius 2 searched for an admissible configuration `within` the
  /// tolerance that changes the arm less, repeated until none does.
  void descend_change(ReachResult& r, const Vector<c64>& p, const Admissible& ok, const Admissible& within) const;
  /// Says why a factorization gave no configuration, or whether it reached the tolerance.
  void explain_factorization(ReachResult& r, double distance) const;
  /// around()'s working state, kept across the calls of one tick (its candidates' checks and its motion): the
  /// CMLs' copies, and per segment and configuration of the others, the states and moves that collide.
  struct Rounds;
  static std::shared_ptr<Rounds> make_rounds();  // (Rounds is complete where around() is)
  /// How far move_to goes round obstacles when no schedule of the plans is clear: not at all, by the CMLs
  /// (around(): a tick's), or by the CMLs and then the search (detour(): a reach's).
  enum class Round { None, Cmls, CmlsAndSearch };
  /// Plans every segment to goal and schedules the plans (failure set when a plan or a schedule fails); with
  /// obstacles, a schedule that collides is replaced as `round` says.
  Motion move_to(const std::vector<Index>& goal, Round round = Round::None, const Admissible& alternative = {},
                 Rounds* rounds = nullptr) const;
  /// With obstacles, when no schedule of the plans is free: each segment in turn plans to its goal state in a
  /// copy of its CML whose states and moves that collide, given where the others stand, are blocked (so its
  /// plan goes round them as a CML does round any block), one segment after another until all are there
  /// (segments tried from the base out, then from the tip in), within config().detour_seconds; failure says
  /// why none could move on. Every pose and move of the motion is free by construction.
  /// `rounds`: what an earlier call in the same scene found (the blocks depend on the others' states only).
  Motion around(const std::vector<Index>& goal, Rounds* rounds = nullptr) const;
  /// With obstacles, when neither a schedule of the plans nor around() is free, or around()'s motion is more
  /// than 1.2x the fewest steps (each segment's hops, the obstacles ignored): the fewest single-state steps (one segment along
  /// one available edge of its CML's graph at a time) from the current configuration to goal through free
  /// poses and free motions, by A* over the product of the segments' graphs (the heuristic: the sum of each
  /// segment's hops to its goal state, so the path found is a shortest), within config().detour_seconds and
  /// config().detour_nodes expansions; failure says why when there is none within them. A configuration that
  /// `alternative` accepts (another within the tolerance) ends the search too, where the goal cannot be got to.
  Motion detour(const std::vector<Index>& goal, const Admissible& alternative = {}) const;
  /// A schedule of the plans whose every configuration is valid (and, with obstacles, every motion between
  /// two of them free); an empty trajectory when none is found.
  Schedule schedule(const std::vector<std::vector<Index>>& paths) const;
  /// With obstacles: are the poses from configuration a (not included) to b (included) free, sampled as
  /// set_scene says?
  bool motion_free(const std::vector<Index>& a, const std::vector<Index>& b) const;
  void play(ReachResult& r);
  // The tracking tick's steps (track.cpp).
  Tick begin_tick(const Eigen::Vector2d& target, const Eigen::Vector2d& aim, double tolerance);
  void search_tick(Tick& tick, TrackResult& r, const Aim& aim);
  /// Has the tick's budget run out? (It says so in r.)
  bool spent(const Tick& tick, TrackResult& r) const;
  void track_locally(Tick& tick, TrackResult& r, bool screen_first = false) const;
  void track_globally(Tick& tick, TrackResult& r);
  /// Moves a configuration within the tolerance to neighbours (radius 2) that change the arm less while
  /// they stay within it; true when the deadline cut it short.
  bool pull_towards_current(Tick& tick, std::vector<Index>& indices) const;
  /// The change from the current configuration the rule minimizes: state steps, or with blocks the steps
  /// each CML needs.
  Index change(const Tick& tick, const std::vector<Index>& indices) const;
  void finish_tick(Tick& tick, TrackResult& r);
  void explain_tick(const Tick& tick, TrackResult& r, bool found) const;

  std::shared_ptr<Arm> arm_;
  ReachConfig config_;
  FactorizeConfig factorize_config_;  // from the tolerance, computed once
  FactorizeConfig coarse_config_;     // from config.coarse when it is set
  std::vector<Index> current_;
  Scene scene_;
  Index reaches_ = 0;  // reaches and ticks: each seeds its factorizations with config.factorize.seed + this count
  Index ticks_ = 0;
  double track_threshold_ = 0;  // Arm::similarity_within(config.tolerance), computed by the constructor
  /// Reaches and set_current from several threads run one at a time (each sees the last one's pose).
  mutable ObjectMutex mutex_;
};

}  // namespace cmlarm
