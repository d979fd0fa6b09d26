#include "cmlarm/arm_spec.hpp"

#include <cmath>

#include "common/pi.hpp"

namespace cmlarm {

void check_spec(const ArmSpec& spec) {
  if (spec.segments.empty()) fail("segments", "is empty; an arm needs at least one segment");
  if (static_cast<Index>(spec.segments.size()) > kMaxSegments)
    fail("segments", "has " + show(spec.segments.size()) + " segments; at most " + show(kMaxSegments) + " are supported");
  for (std::size_t k = 0; k < spec.segments.size(); ++k) {
    const Segment& g = spec.segments[k];
    const std::string nm = "segments[" + show(k) + "]";
    if (!(std::isfinite(g.length) && g.length > 0)) fail(nm + ".length", "is " + show(g.length) + "; must be finite and > 0");
    if (g.states < 2) fail(nm + ".states", "is " + show(g.states) + "; a segment needs m >= 2 states");
    if (!std::isfinite(g.start)) fail(nm + ".start", "is " + show(g.start) + "; must be finite");
    if (!g.ring && !(std::isfinite(g.span) && g.span > 0 && g.span <= 2 * kPi + 1e-12))
      fail(nm + ".span", "is " + show(g.span) + "; a range must be non-empty, in (0, 2 pi]");
    if (!std::isfinite(g.bend)) fail(nm + ".bend", "is " + show(g.bend) + "; must be finite");
    if (!std::isfinite(g.joint_start)) fail(nm + ".joint_start", "is " + show(g.joint_start) + "; must be finite");
    if (!(std::isfinite(g.joint_span) && g.joint_span > 0))
      fail(nm + ".joint_span", "is " + show(g.joint_span) + "; a joint range must be finite and > 0 (2 pi or more: no limit)");
  }
}

bool joint_limited(const Segment& g) { return g.joint_span < kTwoPi - 1e-12; }

bool limited(const ArmSpec& spec) {
  if (spec.constrained) return true;
  for (const Segment& g : spec.segments)
    if (joint_limited(g)) return true;
  return false;
}

}  // namespace cmlarm
