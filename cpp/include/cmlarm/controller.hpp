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
//
// This header gives the whole controller: the arm (arm.hpp), its settings and results (reach_config.hpp,
// reach_result.hpp, track_result.hpp) and the scene (scene.hpp).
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

namespace detail {
class Reaching;      // controller/reach.hpp
class TrackingTick;  // controller/track.hpp
}  // namespace detail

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
  // The steps of a reach and of a tick, each a part of its own under cpp/src/controller/ (not installed): the aim
  // (aim.hpp), the admissibility rule, the plans and their schedule (motion.hpp), the motions round the obstacles
  // (around.hpp: the CMLs blocked where the arm would collide; detour.hpp: the search), the minimum-change rule
  // (least_change.hpp), the reach's factorization and play (reach.hpp), the tracking tick (track.hpp).
  friend class detail::Reaching;
  friend class detail::TrackingTick;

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
