// The arm: segments, forward kinematics, constraints, and the controller that chains FPE,
// factorization and the segment CMLs (paper Sec. III.B, III.D, IV).
//
// Frame and order: segment 0 is attached to the base at the origin; segment k runs from joint k to
// joint k+1 along (cos a_k, sin a_k) * length_k, where a_k is its absolute orientation in the plane
// (allocentric, Eq. 11), so the end effector is sum_k length_k (cos a_k, sin a_k) and the order of the
// segments does not change it (Sec. III.E). The relative joint angle a motor is driven to is
// a_0 for the first joint and a_k - a_{k-1} for the others.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cmlarm/cml.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"

namespace cmlarm {

/// One arm segment: its length, its m angle states and their range, and its graph.
struct Segment {
  double length = 1.0;
  Index states = 19;
  /// Ring: angles start + 2 pi k / m, k = 0..m-1 (span is ignored). Linear: m angles evenly from
  /// start to start + span inclusive (Eq. 25: span pi or pi/2, start the offset).
  bool ring = true;
  double start = 0.0;
  double span = 6.283185307179586476925286766559;
};

/// An arm specification. `constrained` adds the physical limits of Sec. IV.B: no joint or end
/// effector below the floor (height < 0) and no two segments crossing, at every step.
struct ArmSpec {
  std::string name = "custom";
  std::vector<Segment> segments;
  Index d = 1024;
  std::uint64_t seed = 0;  ///< seeds the shared FPE basis x, y
  double bandwidth = 1.0;
  bool constrained = false;
};

/// The paper's configurations: "paper" (m = [19, 23, 29], unit rings, the default), "uniform29"
/// (m = [29, 29, 29]), "constrained" (linear graphs, lengths 1, 1, 0.5, Eq. 25 ranges, floor and
/// self-crossing limits); "ring<N>" an unconstrained arm of N unit ring segments with co-prime-ish
/// state counts (19, 23, 29, 31, 37, ...).
ArmSpec preset(const std::string& name);
std::vector<std::string> preset_names();

class Arm {
 public:
  explicit Arm(ArmSpec spec);
  const ArmSpec& spec() const { return spec_; }
  Index num_segments() const { return static_cast<Index>(spec_.segments.size()); }
  const Encoder& encoder() const { return encoder_; }
  const Cml<c64>& cml(Index k) const;
  Cml<c64>& cml(Index k);
  const Codebooks<c64>& codebooks() const { return books_; }
  double reach() const;  ///< sum of the lengths
  std::vector<Index> sizes() const;

  /// Absolute segment orientations (radians) of a configuration.
  Eigen::VectorXd angles(const std::vector<Index>& indices) const;
  /// 2 x (n + 1): the base, each joint, the end effector.
  Eigen::Matrix2Xd joints(const std::vector<Index>& indices) const;
  Eigen::Vector2d end_effector(const std::vector<Index>& indices) const;
  /// Does the configuration respect the limits (always true for an unconstrained arm)?
  bool valid(const std::vector<Index>& indices) const;
  /// Why a configuration is invalid ("" if valid): "below the floor" or "segments i and j cross".
  std::string violation(const std::vector<Index>& indices) const;
  /// Every configuration's end effector, 2 x prod m_k (first segment's index slowest). Computed on
  /// the first call and cached (as is each configuration's validity): that first call, and so the first
  /// nearest_configuration(), must not race with another on the same Arm.
  Eigen::Matrix2Xd attainable() const;
  /// Whether each configuration of attainable() respects the limits (all true when unconstrained).
  const std::vector<char>& valid_mask() const;
  /// The configuration of flat index i in attainable().
  std::vector<Index> unflatten(Index i) const;
  /// The valid configuration whose end effector is nearest to target (brute force over attainable()).
  std::vector<Index> nearest_configuration(const Eigen::Vector2d& target) const;
  void check_indices(const std::vector<Index>& indices, const std::string& name) const;

 private:
  ArmSpec spec_;
  Encoder encoder_;
  std::vector<Cml<c64>> cmls_;
  Codebooks<c64> books_;
  mutable Eigen::Matrix2Xd attainable_;   // cached
  mutable std::vector<char> valid_;       // cached, per flat index
};

/// Controller settings.
struct ReachConfig {
  FactorizeConfig factorize;
  PlanConfig plan;
  double tolerance = 0.1;  ///< the paper's acceptable displacement
  /// Fresh factorizations (new restart seeds) when one lands beyond the tolerance; the closest wins.
  Index retries = 2;
};

/// What one reach did. The trajectory is the played-together sequence of configurations, one per
/// step, from the start to the final configuration (segments that arrived earlier hold still).
struct ReachResult {
  bool success = false;
  std::string status;  ///< "reached", "beyond_tolerance", "out_of_reach", "below_floor", "nearest", "blocked"
  std::string reason;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  std::vector<Index> start;
  std::vector<Index> indices;  ///< the final configuration
  FactorizeResult factorization;  ///< the factorization used; inits and iterations count all attempts
  Index attempts = 1;             ///< factorizations run (1 + retries used)
  bool used_nearest = false;   ///< the configuration is the nearest valid one, not the factorizer's
  std::vector<std::vector<Index>> segment_paths;  ///< each CML's node sequence
  std::vector<std::vector<Index>> trajectory;     ///< configurations played together
  std::string schedule;        ///< "parallel", or the sequential order used to respect the limits
  Eigen::Matrix2Xd end_effector_path;             ///< 2 x trajectory.size()
  Eigen::Vector2d end_effector = Eigen::Vector2d::Zero();
  double displacement = 0.0;
};

class Controller {
 public:
  explicit Controller(Arm arm, ReachConfig config = {}, std::vector<Index> start = {});
  const Arm& arm() const { return arm_; }
  Arm& arm() { return arm_; }
  const ReachConfig& config() const { return config_; }
  const std::vector<Index>& current() const { return current_; }
  void set_current(const std::vector<Index>& indices);
  /// Reach a target: encode, factorize (seeded with the current configuration), plan every segment
  /// in parallel, and move. The controller then stands at the result's final configuration.
  ReachResult reach(const Eigen::Vector2d& target);

 private:
  /// A schedule of the plans whose every configuration is valid, or empty when none is found.
  std::vector<std::vector<Index>> schedule(const std::vector<std::vector<Index>>& paths, std::string& name) const;
  Arm arm_;
  ReachConfig config_;
  std::vector<Index> current_;
  Index reaches_ = 0;
};

}  // namespace cmlarm
