// The arm: its segments' CMLs and codebooks, forward kinematics, the constraints, the kernel's
// similarity at a distance, and the opt-in workspace table (paper Sec. III.B, III.D, IV.B).
//
// Frame and order: segment 0 is attached to the base at the origin; segment k runs from joint k to
// joint k+1 along (cos a_k, sin a_k) * length_k, where a_k is its absolute orientation in the plane
// (allocentric, Eq. 11), so the end effector is sum_k length_k (cos a_k, sin a_k) and the order of the
// segments does not change it (Sec. III.E). The relative joint angle a motor is driven to is
// a_0 for the first joint and a_k - a_{k-1} for the others.
//
// This header also gives the arm's specification and presets (arm_spec.hpp, preset.hpp) and its bounds
// (bounds.hpp); the controller that moves it is controller.hpp's.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "cmlarm/arm_spec.hpp"
#include "cmlarm/bounds.hpp"
#include "cmlarm/cml.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"
#include "cmlarm/preset.hpp"

namespace cmlarm {

/// An arm built from its specification: one CML per segment over one shared encoder, their node states
/// as the factorizer's codebooks, and the arm's bounds.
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
  /// Does the configuration respect the limits (always true for an arm without any, limited(spec) false)?
  bool valid(const std::vector<Index>& indices) const;
  /// Why a configuration is invalid ("" if valid): "joint k is at ... outside its range", "below the floor"
  /// or "segments i and j cross".
  std::string violation(const std::vector<Index>& indices) const;
  /// The similarity (by `acceptance`) above which the product of a configuration's states, compared
  /// with the encoding of a target, guarantees an end effector within `distance` of it: the largest
  /// similarity of this encoder's basis at a displacement of that length, over 72 directions. (It
  /// holds on the kernel's main lobe, |delta| < 0.5 L for the uniform basis; the controller checks
  /// the displacement geometrically in any case.)
  double similarity_at(double distance, Acceptance acceptance = Acceptance::Magnitude) const;
  /// The similarity below which no configuration can be within `distance` of a target: the smallest of
  /// this encoder's kernel at that distance over 360 directions (on the kernel's main lobe, where it falls
  /// along every direction, every configuration within the distance is at least this similar). The tracking
  /// tick screens by it and decides by the geometry.
  double similarity_within(double distance, Acceptance acceptance = Acceptance::Magnitude) const;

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
  /// Why the absolute angles `a` break some segment's joint range ("" when none does).
  std::string joint_violation(const Eigen::VectorXd& a) const;
  ArmSpec spec_;
  Encoder encoder_;
  std::vector<Cml<c64>> cmls_;
  Codebooks<c64> books_;
  Bounds bounds_;
  std::shared_ptr<Table> table_;  // filled on first use
};

}  // namespace cmlarm
