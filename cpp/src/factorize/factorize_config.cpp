#include "cmlarm/factorize_config.hpp"

#include <cmath>

namespace cmlarm {

void check_config(const FactorizeConfig& c) {
  require_count(c.max_iterations, kMaxIterations, "max_iterations");
  require_positive_count(c.check_every, "check_every");
  require_count(c.max_inits, kMaxInits, "max_inits");
  if (!(std::isfinite(c.threshold) && c.threshold > 0 && c.threshold <= 1))
    fail("threshold", "is " + show(c.threshold) + "; must be in (0, 1]");
  if (!(std::isfinite(c.threshold_floor) && c.threshold_floor > 0 && c.threshold_floor <= c.threshold))
    fail("threshold_floor", "is " + show(c.threshold_floor) + "; must be in (0, threshold]");
  if (!(std::isfinite(c.threshold_step) && c.threshold_step > 0))
    fail("threshold_step", "is " + show(c.threshold_step) + "; must be > 0");
  if ((c.threshold - c.threshold_floor) / c.threshold_step > 1e4)
    fail("threshold_step", "is " + show(c.threshold_step) + ": " + show((c.threshold - c.threshold_floor) / c.threshold_step) +
                               " levels from threshold to threshold_floor; at most 10,000");
  if (!(std::isfinite(c.beta) && c.beta > 0)) fail("beta", "is " + show(c.beta) + "; must be finite and > 0");
  if (!(std::isfinite(c.beta_start) && c.beta_start > 0)) fail("beta_start", "is " + show(c.beta_start) + "; must be finite and > 0");
  if (c.anneal_iterations < 0 || c.anneal_iterations > kMaxIterations)
    fail("anneal_iterations", "is " + show(c.anneal_iterations) + "; must be in 0.." + show(kMaxIterations));
  if (!(std::isfinite(c.hopfield_converged) && c.hopfield_converged > 0 && c.hopfield_converged <= 1))
    fail("hopfield_converged", "is " + show(c.hopfield_converged) + "; must be in (0, 1]");
  if (!(std::isfinite(c.randomize_probability) && c.randomize_probability >= 0 && c.randomize_probability <= 1))
    fail("randomize_probability", "is " + show(c.randomize_probability) + "; must be in [0, 1]");
  require_positive_count(c.parallel, "parallel");
  if (c.parallel > 4096) fail("parallel", "is " + show(c.parallel) + "; at most 4096 initializations per round");
  require_positive_count(c.budget, "budget");
  check_deadline(c.deadline);
  if (!(std::isfinite(c.ridge) && c.ridge >= 0)) fail("ridge", "is " + show(c.ridge) + "; must be finite and >= 0");
  require_positive_count(c.polish_candidates, "polish_candidates");
  if (c.polish_candidates > 4096) fail("polish_candidates", "is " + show(c.polish_candidates) + "; at most 4096");
  if (!(c.exhaustive_limit > 0)) fail("exhaustive_limit", "is " + show(c.exhaustive_limit) + "; must be > 0");
}

}  // namespace cmlarm
