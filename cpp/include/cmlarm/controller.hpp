// The controller that chains FPE, factorization and the segment CMLs (paper Sec. III.B, III.D, IV).
//
// A reach, in named steps: classify the target against the bounds (aim at the nearest point within
// them when it lies outside); factorize the aim with the thresholds that follow from the tolerance,
// accepting only admissible configurations (valid, and reachable by every segment's CML given its
// blocks), retried when it lands beyond the tolerance; plan each segment; schedule the plans (in
// parallel, or one segment after another when the limits demand it); play. No step enumerates the
// configurations; the workspace table is an opt-in tool.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "cmlarm/arm.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/lock.hpp"
#include "cmlarm/reach_config.hpp"
#include "cmlarm/reach_result.hpp"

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
  void set_current(const std::vector<Index>& indices);
  /// Reach a target: classify it against the bounds, factorize (seeded with the current
  /// configuration, retried when it lands beyond the tolerance), plan every segment, schedule the
  /// plans, move. The controller then stands at the result's final configuration.
  ReachResult reach(const Eigen::Vector2d& target);

 private:
  /// A sequence of configurations played together, and its name ("parallel", "sequential 2 0 1", "none").
  struct Schedule {
    std::vector<std::vector<Index>> trajectory;
    std::string name;
  };
  void classify(ReachResult& r) const;
  /// Configurations the factorizer may accept now: valid, and every state reachable by its CML.
  Admissible admissible() const;
  void factorize_with_retries(ReachResult& r);
  /// Says why a factorization gave no configuration, or whether it reached the tolerance.
  void explain_factorization(ReachResult& r, double distance) const;
  bool plan_segments(ReachResult& r) const;
  /// A schedule of the plans whose every configuration is valid; an empty trajectory when none is found.
  Schedule schedule(const std::vector<std::vector<Index>>& paths) const;
  void play(ReachResult& r);

  std::shared_ptr<Arm> arm_;
  ReachConfig config_;
  FactorizeConfig factorize_config_;  // from the tolerance, computed once
  std::vector<Index> current_;
  Index reaches_ = 0;
  /// Reaches and set_current from several threads run one at a time (each sees the last one's pose).
  mutable ObjectMutex mutex_;
};

}  // namespace cmlarm
