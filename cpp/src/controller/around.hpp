// Round the obstacles by the CMLs (internal; motion.hpp's move_to calls it): when no schedule of the segments'
// plans is clear, each segment in turn plans to its goal state in a copy of its CML whose states and moves that
// collide, given where the others stand, are blocked, so that its plan goes round them as a CML does round any
// block; one segment after another until all are there.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "controller/motion.hpp"

namespace cmlarm::detail {

/// around()'s working state, kept across the calls of one tick (its candidates' checks and its motion): the
/// CMLs' copies, and per segment and configuration of the others, the states and moves that collide.
struct AroundCache {
  std::vector<Cml<c64>> cmls;  // copies: the blocks are the motion's own, the arm's CMLs stay as they are
  /// Per segment and configuration of the others (a mixed-radix key, the segment's own digit 0): the states
  /// (nodes) and moves (edges) that collide there, not blocked already. Not kept when keys would overflow.
  struct Blocks {
    std::vector<Index> nodes, edges;  // ascending
  };
  std::unordered_map<std::uint64_t, Blocks> blocks;
  bool keyed = true;
  /// The blocked plans made: (the blocks' key, start, goal) -> the plan's nodes, or its reason when it failed.
  struct Planned {
    std::vector<Index> nodes;
    std::string failure;
  };
  std::map<std::tuple<std::uint64_t, Index, Index>, Planned> plans;
};

/// With obstacles, when no schedule of the plans is free: the segments moved to goal one after another, each by
/// its CML blocked where the arm would collide (segments tried from the base out, then from the tip in; the
/// shorter motion of the two), within config.detour_seconds; failure says why none could move on. Every pose
/// and move of the motion is free by construction. `cache`: what an earlier call in the same scene found (the
/// blocks depend on the others' states only); null for none.
Motion around(const MotionContext& at, const std::vector<Index>& goal, AroundCache* cache = nullptr);

}  // namespace cmlarm::detail
