// Method::Exhaustive (internal): factorize() by the exhaustive scan, for small arms.
#pragma once

#include <Eigen/Core>

#include "cmlarm/factorize.hpp"

namespace cmlarm {

/// The best admissible configuration of all prod m_k (refused above config.exhaustive_limit), as a
/// FactorizeResult; converged when it reaches threshold_floor. p is the checked, well-scaled target.
template <class T>
FactorizeResult exhaustive_factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                     const FactorizeConfig& config, const Admissible& admissible);

}  // namespace cmlarm
