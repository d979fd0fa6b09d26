// Factorizing a product hypervector into one codebook entry per factor (paper Sec. III.C).
//
// Given codebooks B_1..B_n (d x m_k each, the node states of the segment CMLs) and p ~ b_1 (.) ... (.) b_n,
// find one index per codebook. Two iterative methods, one restart policy:
//
//   resonator (Eq. 16):  x_k <- f( B_k B_k^H ( p (.) prod_{j != k} conj(x_j) ) ),  f = elementwise x/|x|
//   modern Hopfield (Eq. 19):  x_k <- B_k softmax( beta * sim(B_k, p (.) prod_{j != k} conj(x_j)) )
//
// Decoding: the index of each factor is the entry with the largest *magnitude* of complex similarity
// |b^H x| / (|b| |x|), so an estimate that settled on a phase-rotated or anti-parallel entry (-b, the
// paper's Fig. 5a remark) still decodes to b. The decoded configuration is accepted when the similarity
// of the product of its entries with p reaches the threshold (real part by default, Acceptance::Magnitude
// for |.|).
//
// Restart policy (Sec. III.C): at most max_iterations per initialization; the first initialization
// is the superposition of each codebook (or the given current configuration), later ones replace a
// random subset of the factors (each with probability 1/2, at least one) by random phasors (phases on a
// grid of 4,096 steps). After max_inits initializations without an accepted solution the threshold drops by threshold_step, down
// to threshold_floor. The best configuration seen so far is kept: when the threshold drops it is
// accepted at once if it clears the new threshold. At the floor the search stops and returns the best
// configuration seen, with converged = false. So a factorization always ends, after at most
// max_inits * (2 + (threshold - floor) / step) initializations (the floor is always the last level tried).
//
// The parts live one per header: codebooks.hpp (Codebooks), factorize_config.hpp (FactorizeConfig),
// factorize_result.hpp (FactorizeResult), batch.hpp (factorize_batch), solutions.hpp
// (factorize_solutions, closest_configuration), exhaustive.hpp (exhaustive_search). This header
// declares factorize() and includes them all, so that including it gives the whole factorizer.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "cmlarm/batch.hpp"
#include "cmlarm/codebooks.hpp"
#include "cmlarm/exhaustive.hpp"
#include "cmlarm/factorize_config.hpp"
#include "cmlarm/factorize_result.hpp"
#include "cmlarm/hypervector.hpp"
#include "cmlarm/solutions.hpp"

namespace cmlarm {

/// Which decoded configurations may be accepted (for an arm with limits: the valid ones).
using Admissible = std::function<bool(const std::vector<Index>&)>;

/// Factorizes p. `current` (optional, one index per codebook) seeds the first initialization.
/// `admissible` (optional) rejects configurations as if they had missed the threshold; when no
/// admissible configuration is ever decoded, the result has no indices and converged = false.
template <class T>
FactorizeResult factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                          const FactorizeConfig& config = {}, const std::vector<Index>& current = {},
                          const Admissible& admissible = {});

}  // namespace cmlarm
