// Several solutions of one target: the distinct configurations that restarts of an iterative method
// find at a fixed threshold, and the choice among them of the one that changes the arm least.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize_config.hpp"
#include "cmlarm/factorize_result.hpp"

namespace cmlarm {

/// Runs `inits` initializations at the config's threshold (no relaxation; the first one from the
/// superposition or `current`, the rest randomized) and returns the distinct accepted configurations,
/// best similarity first.
template <class T>
std::vector<FactorizeResult> factorize_solutions(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                                 Index inits, const FactorizeConfig& config = {},
                                                 const std::vector<Index>& current = {});

/// The configuration of `candidates` that changes the state indices least from `current`: the sum
/// over factors of the index distance, on a ring of m_k states where ring[k] is true, else |i - j|.
/// Ties go to the higher similarity. Returns the position in candidates, or -1 if it is empty.
Index closest_configuration(const std::vector<std::vector<Index>>& candidates, const std::vector<Index>& current,
                            const std::vector<Index>& sizes, const std::vector<bool>& ring);

}  // namespace cmlarm
