#include "cmlarm/motion_result.hpp"

namespace cmlarm {

const char* to_string(ReachStatus s) {
  switch (s) {
    case ReachStatus::Reached: return "reached";
    case ReachStatus::BeyondTolerance: return "beyond_tolerance";
    case ReachStatus::OutOfReach: return "out_of_reach";
    case ReachStatus::BelowFloor: return "below_floor";
    case ReachStatus::Blocked: return "blocked";
  }
  return "unknown";
}

}  // namespace cmlarm
