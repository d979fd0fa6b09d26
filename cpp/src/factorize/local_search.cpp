#include "cmlarm/local_search.hpp"
#include "cmlarm/interrupt.hpp"
#include "factorize/target.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

namespace cmlarm {

void check_config(const LocalSearchConfig& c) {
  if (!(std::isfinite(c.threshold) && c.threshold > 0 && c.threshold <= 1))
    fail("threshold", "is " + show(c.threshold) + "; must be in (0, 1]");
  require_count(c.max_candidates, kMaxInits, "max_candidates");
  if (c.max_radius < 0 || c.max_radius > 64) fail("max_radius", "is " + show(c.max_radius) + "; must be in 0..64");
  check_deadline(c.deadline);
}

namespace {

using Clock = std::chrono::steady_clock;

Index factor_steps(Index a, Index b, Index m, bool ring) {
  const Index diff = std::abs(a - b);
  return ring ? std::min(diff, m - diff) : diff;
}

void check_topology(const std::vector<Index>& a, const std::vector<Index>& b, const std::vector<Index>& sizes,
                    const std::vector<bool>& ring) {
  if (a.size() != sizes.size() || b.size() != sizes.size() || ring.size() != sizes.size())
    fail("configurations", "have " + show(a.size()) + " and " + show(b.size()) + " indices for " + show(sizes.size()) +
                               " factors (ring flags: " + show(ring.size()) + ")");
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    if (sizes[k] < 1) fail("sizes", "entry " + show(k) + " is " + show(sizes[k]) + "; a factor has at least one state");
    for (const Index i : {a[k], b[k]})
      if (i < 0 || i >= sizes[k]) fail("configurations", "index " + show(i) + " of factor " + show(k) + " is outside 0.." + show(sizes[k] - 1));
  }
}

/// The states exactly s >= 1 steps from cur on one factor: cur +- s on a line (within 0..m-1); on a ring
/// the same modulo m, when s is the shorter way round (one state when 2 s == m, none beyond).
void states_at(Index cur, Index s, Index m, bool ring, std::vector<Index>& out) {
  out.clear();
  if (ring) {
    if (2 * s > m) return;
    out.push_back((cur + s) % m);
    if (2 * s < m) out.push_back(((cur - s) % m + m) % m);
    return;
  }
  if (cur + s < m) out.push_back(cur + s);
  if (cur - s >= 0) out.push_back(cur - s);
}

/// Every way to write r as an ordered sum of s positive parts.
void compositions(Index r, Index s, std::vector<Index>& part, std::vector<std::vector<Index>>& out) {
  if (s == 1) {
    part.push_back(r);
    out.push_back(part);
    part.pop_back();
    return;
  }
  for (Index first = 1; first <= r - (s - 1); ++first) {
    part.push_back(first);
    compositions(r - first, s - 1, part, out);
    part.pop_back();
  }
}

/// The next s-subset of 0..n-1 in lexicographic order; false after the last.
bool next_subset(std::vector<Index>& set, Index n) {
  const Index s = static_cast<Index>(set.size());
  for (Index i = s - 1; i >= 0; --i) {
    if (set[static_cast<std::size_t>(i)] < n - s + i) {
      ++set[static_cast<std::size_t>(i)];
      for (Index j = i + 1; j < s; ++j) set[static_cast<std::size_t>(j)] = set[static_cast<std::size_t>(j - 1)] + 1;
      return true;
    }
  }
  return false;
}

/// The search over one neighbourhood: unbinds, scores and keeps the accepted and the best.
template <class T>
class Search {
 public:
  Search(const Codebooks<T>& books, const Vector<T>& p, const std::vector<Index>& current, const std::vector<bool>& ring,
         const LocalSearchConfig& c, const Admissible& admissible, const Admissible& accept)
      : books_(books), p_(p), cur_(current), ring_(ring), c_(c), ok_(admissible), accept_(accept), n_(books.count()) {
    p_norm_ = static_cast<double>(p_.norm());
    partial_.assign(static_cast<std::size_t>(std::min<Index>(c.max_radius, n_) + 1), Vector<T>(books.dim()));
    start_ = Clock::now();
    timed_ = std::isfinite(c.deadline);
    deadline_ = start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timed_ ? c.deadline : 0.0));
  }

  LocalSearchResult run() {
    for (Index r = 0; r <= c_.max_radius && !stopped(); ++r) {
      result_.searched_radius = r;
      if (r == 0) {
        score_current();
      } else {
        for (Index s = 1; s <= std::min(r, n_) && !stopped(); ++s) radius_in(r, s);
      }
      if (!result_.accepted.empty()) {
        std::stable_sort(result_.accepted.begin(), result_.accepted.end(),
                         [](const Candidate& a, const Candidate& b) { return a.similarity > b.similarity; });
        result_.radius = r;
        return result_;
      }
      if (r == c_.max_radius || r >= max_useful_radius()) break;
    }
    result_.exhausted = !result_.timed_out;
    return result_;
  }

 private:
  bool stopped() const { return result_.timed_out || result_.scored >= c_.max_candidates; }

  /// Beyond this radius no factor can move further: the sum of every factor's largest distance.
  Index max_useful_radius() const {
    Index total = 0;
    for (Index k = 0; k < n_; ++k) {
      const Index m = books_.size(k), at = cur_[static_cast<std::size_t>(k)];
      total += ring_[static_cast<std::size_t>(k)] ? m / 2 : std::max(at, m - 1 - at);
    }
    return total;
  }

  void score_current() {
    Vector<T>& u = partial_[0];
    u = p_.conjugate();
    for (Index k = 0; k < n_; ++k) u.array() *= books_[k].col(cur_[static_cast<std::size_t>(k)]).array();
    consider(cur_, u.sum(), 0);
  }

  /// Every configuration of radius r that changes exactly the factors of some s-subset.
  void radius_in(Index r, Index s) {
    std::vector<std::vector<Index>> parts;
    std::vector<Index> scratch;
    compositions(r, s, scratch, parts);
    std::vector<Index> set(static_cast<std::size_t>(s));
    for (Index i = 0; i < s; ++i) set[static_cast<std::size_t>(i)] = i;
    do {
      poll_interrupt();
      if (timed_ && Clock::now() >= deadline_) result_.timed_out = true;
      if (stopped()) return;
      if (!c_.screen_first) unbind_except(set);
      for (const auto& part : parts) {
        cand_ = cur_;
        descend(set, part, 0, r);
        if (stopped()) return;
      }
    } while (next_subset(set, n_));
  }

  /// partial_[0] = conj(p) (.) the current entries of every factor outside `set`.
  void unbind_except(const std::vector<Index>& set) {
    Vector<T>& u = partial_[0];
    u = p_.conjugate();
    std::size_t next = 0;
    for (Index k = 0; k < n_; ++k) {
      if (next < set.size() && set[next] == k) {
        ++next;
        continue;
      }
      u.array() *= books_[k].col(cur_[static_cast<std::size_t>(k)]).array();
    }
  }

  /// Chooses the state of set[i], `part[i]` steps away; at the last factor scores each choice.
  void descend(const std::vector<Index>& set, const std::vector<Index>& part, std::size_t i, Index r) {
    const Index k = set[i];
    std::vector<Index> states;
    states_at(cur_[static_cast<std::size_t>(k)], part[i], books_.size(k), ring_[static_cast<std::size_t>(k)], states);
    for (Index state : states) {
      if (stopped()) return;
      cand_[static_cast<std::size_t>(k)] = state;
      const auto b = books_[k].col(state);
      if (i + 1 == set.size()) {
        if (!c_.screen_first) {
          consider(cand_, partial_[i].cwiseProduct(b).sum(), r);
        } else if (accept_ && !accept_(cand_)) {
          ++result_.scored;  // visited, refused unscored: the same candidates count as without screening
        } else {
          consider(cand_, (p_.conjugate().array() * books_.product(cand_).array()).sum(), r);  // the few screened in
        }
      } else {
        if (!c_.screen_first) partial_[i + 1] = partial_[i].cwiseProduct(b);  // screening: no products on the way
        descend(set, part, i + 1, r);
      }
    }
    cand_[static_cast<std::size_t>(k)] = cur_[static_cast<std::size_t>(k)];
  }

  /// dot = p^H q for the candidate's product q.
  void consider(const std::vector<Index>& idx, T dot, Index r) {
    ++result_.scored;
    const double q_norm = books_.unit_modulus() ? std::sqrt(static_cast<double>(books_.dim()))
                                                : static_cast<double>(books_.product(idx).norm());
    const double scale = p_norm_ * q_norm;
    const double sim = (c_.acceptance == Acceptance::Real ? static_cast<double>(dot.real()) : static_cast<double>(std::abs(dot))) / scale;
    const bool better = result_.best.indices.empty() || sim > result_.best.similarity;
    bool clears = sim >= c_.threshold;
    if (clears && accept_ && !accept_(idx)) clears = false;  // the cheap condition before admissible's
    if (!clears && !better) return;
    if (ok_ && !ok_(idx)) return;
    if (better) result_.best = Candidate{idx, sim, r};
    if (clears) result_.accepted.push_back(Candidate{idx, sim, r});
  }

  const Codebooks<T>& books_;
  const Vector<T>& p_;
  const std::vector<Index>& cur_;
  const std::vector<bool>& ring_;
  const LocalSearchConfig& c_;
  const Admissible& ok_;
  const Admissible& accept_;
  Index n_;
  double p_norm_ = 1.0;
  std::vector<Vector<T>> partial_;  // partial_[i]: u_S times the chosen entries of the first i changed factors
  std::vector<Index> cand_;
  Clock::time_point start_, deadline_;
  bool timed_ = false;
  LocalSearchResult result_;
};

}  // namespace

Index state_steps(const std::vector<Index>& a, const std::vector<Index>& b, const std::vector<Index>& sizes,
                  const std::vector<bool>& ring) {
  check_topology(a, b, sizes, ring);
  Index total = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) total += factor_steps(a[k], b[k], sizes[k], ring[k]);
  return total;
}

Index largest_step(const std::vector<Index>& a, const std::vector<Index>& b, const std::vector<Index>& sizes,
                   const std::vector<bool>& ring) {
  check_topology(a, b, sizes, ring);
  Index most = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) most = std::max(most, factor_steps(a[k], b[k], sizes[k], ring[k]));
  return most;
}

template <class T>
LocalSearchResult local_search(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                               const std::vector<Index>& current, const std::vector<bool>& ring,
                               const LocalSearchConfig& config, const Admissible& admissible, const Admissible& accept) {
  check_config(config);
  check_target<T>(books, p, "p");
  books.check_indices(current, "current");
  if (static_cast<Index>(ring.size()) != books.count())
    fail("ring", "has " + show(ring.size()) + " entries for " + show(books.count()) + " codebooks");
  const Vector<T> target = well_scaled<T>(p);
  return Search<T>(books, target, current, ring, config, admissible, accept).run();
}

template LocalSearchResult local_search<c64>(const Codebooks<c64>&, const Eigen::Ref<const Vector<c64>>&, const std::vector<Index>&,
                                             const std::vector<bool>&, const LocalSearchConfig&, const Admissible&,
                                             const Admissible&);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template LocalSearchResult local_search<c128>(const Codebooks<c128>&, const Eigen::Ref<const Vector<c128>>&,
                                              const std::vector<Index>&, const std::vector<bool>&, const LocalSearchConfig&,
                                              const Admissible&, const Admissible&);
#endif

}  // namespace cmlarm
