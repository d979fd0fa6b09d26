#include "cmlarm/reach_config.hpp"

#include <cmath>

namespace cmlarm {

void check_config(const ReachConfig& c) {
  check_config(c.factorize);
  check_config(c.plan);
  check_config(c.track);
  if (!(std::isfinite(c.tolerance) && c.tolerance > 0)) fail("tolerance", "is " + show(c.tolerance) + "; must be finite and > 0");
  if (!(std::isfinite(c.aim) && c.aim > 0 && c.aim <= 1)) fail("aim", "is " + show(c.aim) + "; must be in (0, 1]");
  if (c.retries < 0) fail("retries", "is " + show(c.retries) + "; must be >= 0");
  if (!(c.detour_seconds > 0)) fail("detour_seconds", "is " + show(c.detour_seconds) + "; must be > 0 (inf: no limit)");
  if (c.detour_nodes < 1) fail("detour_nodes", "is " + show(c.detour_nodes) + "; must be >= 1");
  if (!(c.coarse == 0 || (std::isfinite(c.coarse) && c.coarse > c.tolerance)))
    fail("coarse", "is " + show(c.coarse) + "; must be 0 (off) or finite and > the tolerance " + show(c.tolerance));
}

}  // namespace cmlarm
