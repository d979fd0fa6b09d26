// Many targets at once: factorize() of each column of a matrix, on several threads, with results
// that do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize_config.hpp"
#include "cmlarm/factorize_result.hpp"

namespace cmlarm {

/// Factorizes the columns of targets (d x N). Target i uses seed config.seed + i, so the results do
/// not depend on the thread count; threads = 0 uses the hardware's.
template <class T>
std::vector<FactorizeResult> factorize_batch(const Codebooks<T>& books, const Eigen::Ref<const Matrix<T>>& targets,
                                             const FactorizeConfig& config = {}, unsigned threads = 0,
                                             const std::vector<std::vector<Index>>& current = {});

}  // namespace cmlarm
