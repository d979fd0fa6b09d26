#include "factorize/pair_ascent.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace cmlarm {

namespace {

template <class T>
class PairAscent {
 public:
  using R = RealOf<T>;

  PairAscent(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, Acceptance acceptance, const Admissible& admissible)
      : books_(books), p_(p), acceptance_(acceptance), admissible_(admissible), n_(books.count()),
        p_norm_(static_cast<double>(p.norm())), p_abs2_(p.cwiseAbs2()), unit_(books.unit_modulus()),
        sqrt_d_(std::sqrt(static_cast<double>(books.dim()))), r_(books.dim()) {}

  Ascent run(Ascent a) {
    // fresh(k, l): the pair was searched and no other factor has moved since, so searching it again finds nothing.
    fresh_.assign(static_cast<std::size_t>(n_ * n_), 0);
    for (Index sweep = 0; sweep < std::max<Index>(n_, 1); ++sweep) {
      bool moved = false;
      for (Index k = 0; k < n_; ++k)
        for (Index l = k + 1; l < n_; ++l) {
          if (fresh_[static_cast<std::size_t>(k * n_ + l)]) continue;
          fresh_[static_cast<std::size_t>(k * n_ + l)] = 1;
          moved = move_pair(a, k, l) || moved;
        }
      if (!moved) break;
    }
    return a;
  }

 private:
  /// The best entries of factors k and l with the others fixed; takes them when they raise the similarity.
  bool move_pair(Ascent& a, Index k, Index l) {
    pair_products(a.indices, k, l);
    std::vector<Index>& idx = a.indices;
    Index best_a = idx[static_cast<std::size_t>(k)], best_c = idx[static_cast<std::size_t>(l)];
    double best = a.similarity;
    for (Index e = 0; e < z_.rows(); ++e)
      for (Index c = 0; c < z_.cols(); ++c) {
        const double sim = similarity(e, c);
        if (sim > best + 1e-9) {
          std::vector<Index> cand = idx;
          cand[static_cast<std::size_t>(k)] = e, cand[static_cast<std::size_t>(l)] = c;
          if (admissible_ && !admissible_(cand)) continue;
          best = sim, best_a = e, best_c = c;
        }
      }
    if (!(best > a.similarity + 1e-9)) return false;
    for (const auto& [f, to] : {std::pair<Index, Index>{k, best_a}, std::pair<Index, Index>{l, best_c}})
      if (idx[static_cast<std::size_t>(f)] != to) stale_pairs_without(f);
    idx[static_cast<std::size_t>(k)] = best_a, idx[static_cast<std::size_t>(l)] = best_c;
    a.similarity = best;
    return true;
  }

  /// z_ (m_k x m_l) = p^H (others (.) b_a (.) b_c) for every entry a of k and c of l, and (unless every
  /// entry is a unit phasor) norms_ = |others (.) b_a (.) b_c|^2.
  void pair_products(const std::vector<Index>& idx, Index k, Index l) {
    r_ = p_.conjugate();  // conj(p) (.) the entries of the other factors
    for (Index j = 0; j < n_; ++j)
      if (j != k && j != l) r_.array() *= books_[j].col(idx[static_cast<std::size_t>(j)]).array();
    left_ = books_[k].array().colwise() * r_.array();  // d x m_k
    z_.noalias() = left_.transpose() * books_[l];       // m_k x m_l: p^H (others (.) b_a (.) b_c)
    if (!unit_) {  // |others (.) b_a (.) b_c|^2 = sum_r |others (.) b_a|_r^2 |b_c|_r^2
      left_abs2_ = left_.cwiseAbs2();
      left_abs2_.array().colwise() /= p_abs2_.array();
      norms_.noalias() = left_abs2_.transpose() * books_[l].cwiseAbs2();
    }
  }

  double similarity(Index a, Index c) const {
    const double dot = acceptance_ == Acceptance::Real ? static_cast<double>(z_(a, c).real())
                                                       : std::sqrt(static_cast<double>(std::norm(z_(a, c))));
    return dot / (p_norm_ * (unit_ ? sqrt_d_ : std::sqrt(static_cast<double>(norms_(a, c)))));
  }

  /// Factor f moved: every pair without it depends on it and must be searched again.
  void stale_pairs_without(Index f) {
    for (Index a = 0; a < n_; ++a)
      for (Index b = a + 1; b < n_; ++b)
        if (a != f && b != f) fresh_[static_cast<std::size_t>(a * n_ + b)] = 0;
  }

  const Codebooks<T>& books_;
  const Eigen::Ref<const Vector<T>>& p_;
  Acceptance acceptance_;
  const Admissible& admissible_;
  Index n_;
  double p_norm_;
  Eigen::Matrix<R, Eigen::Dynamic, 1> p_abs2_;
  bool unit_;
  double sqrt_d_;
  Vector<T> r_;
  Matrix<T> left_, z_;
  Eigen::Matrix<R, Eigen::Dynamic, Eigen::Dynamic> left_abs2_, norms_;
  std::vector<char> fresh_;
};

}  // namespace

template <class T>
Ascent ascend_pairs(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, Ascent start, Acceptance acceptance,
                    const Admissible& admissible) {
  return PairAscent<T>(books, p, acceptance, admissible).run(std::move(start));
}

template <class T>
Ascent ascend_candidates(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const FactorizeConfig& config,
                         const Admissible& admissible, const Ascent& best, const std::map<std::vector<Index>, double>& pool) {
  Ascent out = ascend_pairs<T>(books, p, best, config.acceptance, admissible);
  if (config.polish_candidates <= 1) return out;
  std::vector<std::pair<double, std::vector<Index>>> ranked;
  for (const auto& [idx, s] : pool) ranked.emplace_back(s, idx);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  Index tried = 1;
  for (auto& [s, idx] : ranked) {
    if (tried >= config.polish_candidates) break;
    Index differ = 0;  // a decoding within one pair move of the best is in the best's own ascent
    for (std::size_t k = 0; k < idx.size(); ++k) differ += idx[k] != best.indices[k];
    if (differ <= 2) continue;
    ++tried;
    const Ascent after = ascend_pairs<T>(books, p, {std::move(idx), s}, config.acceptance, admissible);
    if (after.similarity > out.similarity + 1e-9) out = after;
  }
  return out;
}

#define CMLARM_INSTANTIATE(T)                                                                                         \
  template Ascent ascend_pairs<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, Ascent, Acceptance,       \
                                  const Admissible&);                                                                 \
  template Ascent ascend_candidates<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, const FactorizeConfig&, \
                                       const Admissible&, const Ascent&, const std::map<std::vector<Index>, double>&);
CMLARM_INSTANTIATE(c64)
#if CMLARM_COMPLEX128  // (hypervector.hpp)
CMLARM_INSTANTIATE(c128)
#endif
#undef CMLARM_INSTANTIATE

}  // namespace cmlarm
