// The arm: segments, forward kinematics, constraints, geometric bounds, and the controller that
// chains FPE, factorization and the segment CMLs (paper Sec. III.B, III.D, IV).
//
// A reach, in named steps: classify the target against the bounds (aim at the nearest point within
// them when it lies outside); factorize the aim with the thresholds that follow from the tolerance,
// accepting only admissible configurations (valid, and reachable by every segment's CML given its
// blocks), retried when it lands beyond the tolerance; plan each segment; schedule the plans (in
// parallel, or one segment after another when the limits demand it); play. No step enumerates the
// configurations; the workspace table is an opt-in tool.
//
// Frame and order: segment 0 is attached to the base at the origin; segment k runs from joint k to
// joint k+1 along (cos a_k, sin a_k) * length_k, where a_k is its absolute orientation in the plane
// (allocentric, Eq. 11), so the end effector is sum_k length_k (cos a_k, sin a_k) and the order of the
// segments does not change it (Sec. III.E). The relative joint angle a motor is driven to is
// a_0 for the first joint and a_k - a_{k-1} for the others.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cmlarm/cml.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/lock.hpp"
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

/// The most segments an arm may have. Every step of a reach is polynomial in the segment count
/// (the factorizer, the CML plans, the geometric bounds); the cap keeps prod m_k (the configurations
/// counted by Codebooks::configurations, a double) and the sequential schedules within what was tested.
constexpr Index kMaxSegments = 12;

/// An arm specification. `constrained` adds the physical limits of Sec. IV.B: no joint or end
/// effector below the floor (height < 0) and no two segments crossing, at every step.
struct ArmSpec {
  std::string name = "custom";
  std::vector<Segment> segments;  ///< 1..kMaxSegments of them
  Index d = 1024;
  std::uint64_t seed = 0;  ///< seeds the shared FPE basis x, y
  double bandwidth = 1.0;
  bool constrained = false;
};

/// The paper's configurations: "paper" (m = [19, 23, 29], unit rings, the default), "uniform29"
/// (m = [29, 29, 29]), "constrained" (linear graphs, lengths 1, 1, 0.5, Eq. 25 ranges, floor and
/// self-crossing limits); "ring<N>" (N = 1..12) an unconstrained arm of N unit ring segments with
/// prime state counts (19, 23, 29, 31, 37, ...).
ArmSpec preset(const std::string& name);
std::vector<std::string> preset_names();

/// Where the end effector of the continuous arm (every angle of each segment's range) can be, as far
/// as geometry tells without enumerating configurations: inside the convex hull of the chain's
/// workspace (from its support function, sum_k l_k max over the range of cos(a - theta)), above the floor
/// for a constrained arm, and outside the inner radius max(0, 2 max_k l_k - sum_k l_k) of a chain of
/// full rings. Inside these bounds a point may still be a hole of the discrete or constrained arm;
/// that is for the factorizer to find out. The hull is a polygon of 720 support points; contains()
/// allows 1e-4 of the reach outside it, for the chords between them.
class Bounds {
 public:
  explicit Bounds(const ArmSpec& spec);
  bool contains(const Eigen::Vector2d& p) const;
  /// The nearest point within the bounds (p itself when contains(p)).
  Eigen::Vector2d nearest(const Eigen::Vector2d& p) const;
  double outer_radius() const { return outer_; }
  double inner_radius() const { return inner_; }
  /// The hull's vertices, counter-clockwise (2 x k), clipped at the floor for a constrained arm.
  const Eigen::Matrix2Xd& hull() const { return hull_; }

 private:
  Eigen::Matrix2Xd hull_;
  double outer_ = 0, inner_ = 0;
  bool disk_ = true;   // every segment a full ring: the hull is the disk of radius outer_
  bool floor_ = false;
};

class Arm {
 public:
  explicit Arm(ArmSpec spec);
  const ArmSpec& spec() const { return spec_; }
  Index num_segments() const { return static_cast<Index>(spec_.segments.size()); }
  const Encoder& encoder() const { return encoder_; }
  const Cml<c64>& cml(Index k) const;
  Cml<c64>& cml(Index k);
  const Codebooks<c64>& codebooks() const { return books_; }
  const Bounds& bounds() const { return bounds_; }
  double reach() const;  ///< sum of the lengths
  std::vector<double> lengths() const;
  std::vector<Index> sizes() const;
  /// Is some state or edge of some segment's CML blocked?
  bool any_blocked() const;

  /// Absolute segment orientations (radians) of a configuration.
  Eigen::VectorXd angles(const std::vector<Index>& indices) const;
  /// 2 x (n + 1): the base, each joint, the end effector.
  Eigen::Matrix2Xd joints(const std::vector<Index>& indices) const;
  Eigen::Vector2d end_effector(const std::vector<Index>& indices) const;
  /// Does the configuration respect the limits (always true for an unconstrained arm)?
  bool valid(const std::vector<Index>& indices) const;
  /// Why a configuration is invalid ("" if valid): "below the floor" or "segments i and j cross".
  std::string violation(const std::vector<Index>& indices) const;
  /// The similarity (by `acceptance`) above which the product of a configuration's states, compared
  /// with the encoding of a target, guarantees an end effector within `distance` of it: the largest
  /// similarity of this encoder's basis at a displacement of that length, over 72 directions. (It
  /// holds on the kernel's main lobe, |delta| < 0.5 L for the uniform basis; the controller checks
  /// the displacement geometrically in any case.)
  double similarity_at(double distance, Acceptance acceptance = Acceptance::Magnitude) const;

  // ---- The workspace table: an opt-in tool (coverage, the exhaustive reference), never on the reach path.
  /// The most configurations the table may hold (2 doubles and one flag each: 5e7 is 850 MB).
  static constexpr double kMaxTable = 5e7;
  /// Every configuration's end effector, 2 x prod m_k (first segment's index slowest). Computed once,
  /// on the first call of any thread (guarded; copies of an Arm share it); throws above kMaxTable.
  const Eigen::Matrix2Xd& attainable() const;
  /// Whether each configuration of attainable() respects the limits (all true when unconstrained).
  const std::vector<char>& valid_mask() const;
  /// The configuration of flat index i (0 <= i < prod m_k) in attainable().
  std::vector<Index> unflatten(Index i) const;
  /// The valid configuration whose end effector is nearest to target (brute force over attainable()).
  std::vector<Index> nearest_configuration(const Eigen::Vector2d& target) const;
  void check_indices(const std::vector<Index>& indices, const std::string& name) const;

 private:
  struct Table;
  const Table& table() const;
  ArmSpec spec_;
  Encoder encoder_;
  std::vector<Cml<c64>> cmls_;
  Codebooks<c64> books_;
  Bounds bounds_;
  std::shared_ptr<Table> table_;  // filled on first use
};

/// How a reach ended.
enum class ReachStatus {
  Reached,          ///< within the tolerance of the target
  BeyondTolerance,  ///< the target is within the bounds, but the best configuration found ends farther (a hole, or the rim)
  OutOfReach,       ///< beyond the bounds (or inside the inner radius): aimed at the nearest point within them
  BelowFloor,       ///< a constrained arm's target below the floor: aimed at the nearest point above it
  Blocked           ///< no admissible configuration, no plan or no valid schedule: the arm stays
};
const char* to_string(ReachStatus s);

/// Controller settings.
struct ReachConfig {
  /// The factorizer's settings, except its thresholds: the controller derives those from the tolerance.
  FactorizeConfig factorize;
  PlanConfig plan;
  double tolerance = 0.1;  ///< the acceptable displacement (the paper's 0.1)
  /// The first acceptance threshold is the similarity at aim * tolerance (Arm::similarity_at); it
  /// relaxes in steps of factorize.threshold_step down to the similarity at the tolerance itself.
  double aim = 0.75;
  /// Fresh factorizations (new restart seeds) when one lands beyond the tolerance; the closest wins.
  Index retries = 2;
};

/// Throws unless the settings are usable: tolerance finite and > 0, aim in (0, 1], retries >= 0, and
/// the factorizer's and planner's own checks.
void check_config(const ReachConfig& c);

/// What one reach did. The trajectory is the played-together sequence of configurations, one per
/// step, from the start to the final configuration (segments that arrived earlier hold still).
struct ReachResult {
  bool success = false;
  ReachStatus status = ReachStatus::Blocked;
  std::string reason;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();  ///< the point factorized: the target, or the nearest point within the bounds
  bool used_nearest = false;                      ///< aim is not the target
  std::vector<double> lengths;                    ///< the arm's segment lengths
  ReachConfig config;                             ///< the settings used
  double threshold_start = 0, threshold_floor = 0;  ///< the acceptance thresholds derived from the tolerance
  std::vector<Index> start;
  std::vector<Index> indices;      ///< the final configuration
  FactorizeResult factorization;   ///< the factorization used; inits and iterations count all attempts
  Index attempts = 0;              ///< factorizations run (1 + retries used)
  std::vector<std::vector<Index>> segment_paths;  ///< each CML's node sequence
  std::vector<std::vector<Index>> trajectory;     ///< configurations played together
  std::string schedule;            ///< "parallel", or the sequential order used to respect the limits
  Eigen::Matrix2Xd end_effector_path;             ///< 2 x trajectory.size()
  Eigen::Vector2d end_effector = Eigen::Vector2d::Zero();
  double displacement = 0.0;       ///< from the target (not the aim)
};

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
  /// A copy: another thread's reach may change it.
  std::vector<Index> current() const;
  void set_current(const std::vector<Index>& indices);
  /// Reach a target: classify it against the bounds, factorize (seeded with the current
  /// configuration, retried when it lands beyond the tolerance), plan every segment, schedule the
  /// plans, move. The controller then stands at the result's final configuration.
  ReachResult reach(const Eigen::Vector2d& target);

 private:
  void classify(ReachResult& r) const;
  /// Configurations the factorizer may accept now: valid, and every state reachable by its CML.
  Admissible admissible() const;
  void factorize_with_retries(ReachResult& r);
  bool plan_segments(ReachResult& r) const;
  /// A schedule of the plans whose every configuration is valid, or empty when none is found.
  std::vector<std::vector<Index>> schedule(const std::vector<std::vector<Index>>& paths, std::string& name) const;
  void play(ReachResult& r);

  std::shared_ptr<Arm> arm_;
  ReachConfig config_;
  double threshold_start_ = 0, threshold_floor_ = 0;  // from the tolerance, computed once
  std::vector<Index> current_;
  Index reaches_ = 0;
  /// Reaches and set_current from several threads run one at a time (each sees the last one's pose).
  mutable ObjectMutex mutex_;
};

}  // namespace cmlarm
