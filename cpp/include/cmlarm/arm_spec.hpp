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
/// m >= 2 states, a finite start and (for a linear graph) a non-empty range of at most 2 pi.
void check_spec(const ArmSpec& spec);

}  // namespace cmlarm
