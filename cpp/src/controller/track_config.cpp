#include "cmlarm/track_config.hpp"

namespace cmlarm {

void check_config(const TrackConfig& c) {
  check_deadline(c.deadline);
  require_count(c.max_candidates, kMaxInits, "max_candidates");
  if (c.max_radius < 0 || c.max_radius > 64) fail("max_radius", "is " + show(c.max_radius) + "; must be in 0..64");
}

}  // namespace cmlarm
