// The exhaustive reference: every configuration of the codebooks scored against p by GEMMs. An
// opt-in tool (coverage, checking the iterative methods) for small arms, never on a hot path; as
// Method::Exhaustive, factorize() uses it too.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize_config.hpp"

namespace cmlarm {

/// The exhaustive reference: the configuration of largest similarity with p over the full product of
/// the codebooks, and how many configurations reach `threshold`.
struct ExhaustiveResult {
  std::vector<Index> indices;
  double similarity = 0.0;
  double configurations = 0.0;
  Index above_threshold = 0;
};
template <class T>
ExhaustiveResult exhaustive_search(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                   double threshold = 0.99, Acceptance acceptance = Acceptance::Real);

}  // namespace cmlarm
