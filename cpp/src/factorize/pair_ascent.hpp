// The pair ascent (internal): from a decoded configuration, for every pair of factors, the best entries
// of both with the others fixed, while the similarity rises. A decoded configuration is already a
// coordinate-wise optimum; moving two factors at once leaves it (README).
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize.hpp"

namespace cmlarm {

/// A configuration and its similarity with p (by the acceptance measure).
struct Ascent {
  std::vector<Index> indices;
  double similarity = 0.0;
};

/// Pair ascent from `start`: for every pair of factors (k, l), all m_k x m_l of their entries in one
/// product (m_k x d)(d x m_l); a move is taken when it raises the similarity (and is admissible);
/// sweeps repeat while one does, at most n of them.
template <class T>
Ascent ascend_pairs(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, Ascent start, Acceptance acceptance,
                    const Admissible& admissible);

/// The pair ascent of `best` and of the next-best decodings of `pool` (decoding -> similarity) that
/// differ from it in 3 or more factors (config.polish_candidates ascents in all, best's first; those
/// within one pair move of it are covered by its own ascent). The highest similarity reached wins.
template <class T>
Ascent ascend_candidates(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const FactorizeConfig& config,
                         const Admissible& admissible, const Ascent& best, const std::map<std::vector<Index>, double>& pool);

}  // namespace cmlarm
