// What an arm is made of: its segments (length, states, range, graph), the FPE basis its states are
// encoded with, and whether the physical limits of Sec. IV.B apply.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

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
  /// A bent (L-shaped) link: the fixed angle from the segment's joint frame to its vector. The state a_k is
  /// the orientation of the vector from joint k to joint k+1; the link's own frame, which its joint turns,
  /// points at a_k - bend. Robots read from URDF have them; a bend changes no end effector, only what the
  /// joint angles are (and so the joint ranges below).
  double bend = 0.0;
  /// The joint's range, relative to the previous segment's joint frame (the first segment's: to angle 0 of
  /// the plane): (a_k - bend_k) - (a_{k-1} - bend_{k-1}) must lie in [joint_start, joint_start + joint_span]
  /// modulo 2 pi. The states stay absolute (start, span); this couples a segment to the one before it, as a
  /// motor's range does. A span of 2 pi or more (the default) is no limit.
  double joint_start = -3.141592653589793238462643383279;
  double joint_span = 6.283185307179586476925286766559;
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

/// Throws unless the specification is usable: 1..kMaxSegments segments, each of finite length > 0,
/// m >= 2 states, a finite start and (for a linear graph) a non-empty range of at most 2 pi, a finite bend
/// and joint_start, and a joint_span finite and > 0.
void check_spec(const ArmSpec& spec);

/// Does the segment's joint range limit it (joint_span < 2 pi)?
bool joint_limited(const Segment& g);
/// Must a configuration of this arm be checked (Arm::valid): the floor and crossing limits of a constrained
/// arm, or some segment's joint range?
bool limited(const ArmSpec& spec);

}  // namespace cmlarm
