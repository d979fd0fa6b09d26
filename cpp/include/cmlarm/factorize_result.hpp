// What a factorization achieved (the convention of roboticstoolbox's IKSolution: success, the
// similarity reached, the threshold used, the work spent, and a reason).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

/// What a factorization achieved.
struct FactorizeResult {
  std::vector<Index> indices;         ///< one per codebook
  double similarity = 0.0;            ///< sim(decoded product, p) by the acceptance measure
  double similarity_real = 0.0;       ///< Re(p^H p_hat) / d
  double similarity_magnitude = 0.0;  ///< |p^H p_hat| / d
  double threshold = 0.0;             ///< the threshold in force when it ended
  Index inits = 0;                    ///< initializations run, in all
  Index iterations = 0;               ///< iterations run, in all
  Index first_init_iterations = 0;    ///< iterations of the first initialization
  bool converged = false;             ///< accepted at a threshold >= threshold_floor
  bool first_init = false;            ///< accepted on the first initialization at the first threshold
  bool first_round = false;           ///< accepted in the first round (of `parallel` initializations)
  Index rounds = 0;                   ///< rounds run
  bool polished = false;              ///< the pair ascent (config.polish) changed the configuration
  std::string reason;
  /// Every distinct admissible configuration decoded whose similarity reached the final threshold, the
  /// returned one first, the others by similarity (a caller may choose among them, e.g. the one that
  /// changes the arm least: ReachConfig::min_change, whose descent may then end at a configuration not
  /// among them).
  std::vector<std::vector<Index>> accepted;
  /// |similarity| of each factor's final estimate with its decoded entry (the paper's Fig. 8a/d).
  std::vector<double> factor_similarities;
  /// With config.trace: for each codebook, (iterations + 1) x m_k real similarities Re(b^H x)/(|b||x|)
  /// of the estimate with every entry, from the start of the last initialization (Fig. 5).
  std::vector<Eigen::MatrixXd> trace;
};

}  // namespace cmlarm
