// The exhaustive reference scan (exhaustive_search) and Method::Exhaustive of factorize().
#include "cmlarm/exhaustive.hpp"

#include <algorithm>
#include <cmath>

#include "cmlarm/interrupt.hpp"
#include "factorize/exhaustive_method.hpp"
#include "factorize/target.hpp"

namespace cmlarm {

namespace {
/// Visits every configuration's similarity with p, best first not guaranteed: the products of all but
/// the last factor, a chunk of columns at a time (d x chunk), are unbound from p and multiplied with the
/// last codebook as one GEMM (chunk x d)(d x m_last). visit(prefix_flat, j, similarity) for each.
template <class T, class Visit>
void scan_configurations(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, Acceptance acceptance, Visit&& visit) {
  const Index n = books.count(), d = books.dim();
  const Matrix<T>& last = books[n - 1];
  const Eigen::Matrix<RealOf<T>, Eigen::Dynamic, Eigen::Dynamic> last_abs2 = last.cwiseAbs2();
  double prefixes = 1;
  for (Index k = 0; k + 1 < n; ++k) prefixes *= static_cast<double>(books.size(k));
  const Index total = static_cast<Index>(prefixes);
  const Index chunk = std::min<Index>(total, std::max<Index>(1, (Index{1} << 22) / std::max<Index>(d, 1)));  // ~32 MB
  Matrix<T> q(d, chunk), sims(chunk, last.cols());
  Eigen::Matrix<RealOf<T>, Eigen::Dynamic, Eigen::Dynamic> norms(chunk, last.cols()), qa(d, chunk);
  const Eigen::Matrix<RealOf<T>, Eigen::Dynamic, 1> p_abs2 = p.cwiseAbs2();
  const double p_norm = static_cast<double>(p.norm());
  std::vector<Index> idx(static_cast<std::size_t>(std::max<Index>(n - 1, 0)), 0);
  for (Index first = 0; first < total; first += chunk) {
    poll_interrupt();
    const Index c = std::min(chunk, total - first);
    for (Index i = 0; i < c; ++i) {  // column i: conj(p) (.) the product of the first n - 1 entries
      auto col = q.col(i);
      col = p.conjugate();
      for (Index k = 0; k + 1 < n; ++k) col.array() *= books[k].col(idx[static_cast<std::size_t>(k)]).array();
      for (Index k = n - 2; k >= 0; --k) {  // odometer, last prefix factor fastest
        if (++idx[static_cast<std::size_t>(k)] < books.size(k)) break;
        idx[static_cast<std::size_t>(k)] = 0;
      }
    }
    sims.topRows(c).noalias() = q.leftCols(c).transpose() * last;  // sum_r conj(p_r) q_r b_rj = p^H (q (.) b_j)
    // |prefix (.) b_j|^2 = sum_r |prefix_r|^2 |b_rj|^2, where |prefix_r|^2 = |q_r|^2 / |p_r|^2.
    qa.leftCols(c) = q.leftCols(c).cwiseAbs2();
    qa.leftCols(c).array().colwise() /= p_abs2.array();
    norms.topRows(c).noalias() = qa.leftCols(c).transpose() * last_abs2;
    for (Index i = 0; i < c; ++i)
      for (Index j = 0; j < last.cols(); ++j) {
        const T z = sims(i, j);
        const double dot = acceptance == Acceptance::Real ? static_cast<double>(z.real()) : static_cast<double>(std::abs(z));
        visit(first + i, j, dot / (p_norm * std::sqrt(static_cast<double>(norms(i, j)))));
      }
  }
}

/// The configuration of flat prefix index i and last index j.
template <class T>
std::vector<Index> unflatten_prefix(const Codebooks<T>& books, Index i, Index j) {
  const Index n = books.count();
  std::vector<Index> idx(static_cast<std::size_t>(n));
  idx[static_cast<std::size_t>(n - 1)] = j;
  for (Index k = n - 2; k >= 0; --k) {
    idx[static_cast<std::size_t>(k)] = i % books.size(k);
    i /= books.size(k);
  }
  return idx;
}

}  // namespace

template <class T>
ExhaustiveResult exhaustive_search(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& target, double threshold,
                                   Acceptance acceptance) {
  check_target(books, target, "p");
  const Vector<T> p = well_scaled<T>(target);
  if (!std::isfinite(threshold)) fail("threshold", "is " + show(threshold) + "; must be finite");
  if (books.configurations() > 1e9)
    fail("codebooks", "have " + show(books.configurations()) + " configurations; exhaustive search is capped at 1e9");
  ExhaustiveResult r;
  r.configurations = books.configurations();
  r.similarity = -2.0;
  Index best_i = 0, best_j = 0;
  scan_configurations<T>(books, p, acceptance, [&](Index i, Index j, double s) {
    if (s >= threshold) ++r.above_threshold;
    if (s > r.similarity) r.similarity = s, best_i = i, best_j = j;
  });
  r.indices = unflatten_prefix(books, best_i, best_j);
  return r;
}

template <class T>
FactorizeResult exhaustive_factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                     const FactorizeConfig& config, const Admissible& admissible) {
  if (books.configurations() > config.exhaustive_limit)
    fail("method", "is 'exhaustive' over " + show(books.configurations()) + " configurations, above exhaustive_limit = " +
                       show(config.exhaustive_limit));
  FactorizeResult r;
  double best = -2.0;
  Index best_i = -1, best_j = -1;
  scan_configurations<T>(books, p, config.acceptance, [&](Index i, Index j, double s) {
    if (s <= best || (admissible && !admissible(unflatten_prefix(books, i, j)))) return;
    best = s, best_i = i, best_j = j;
  });
  if (best_i >= 0) r.indices = unflatten_prefix(books, best_i, best_j);
  r.inits = 0;
  r.rounds = 0;
  r.threshold = config.threshold;
  if (r.indices.empty()) {
    r.reason = "no admissible configuration among " + show(books.configurations());
    return r;
  }
  set_similarity(r, product_similarity<T>(books, p, static_cast<double>(p.norm()), r.indices), config.acceptance);
  r.converged = r.similarity >= config.threshold_floor;
  r.first_init = r.first_round = r.converged;
  r.reason = "the best of all " + show(books.configurations()) + " configurations (exhaustive search)";
  return r;
}

#define CMLARM_INSTANTIATE(T)                                                                                             \
  template ExhaustiveResult exhaustive_search<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, double, Acceptance); \
  template FactorizeResult exhaustive_factorize<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&,                  \
                                                   const FactorizeConfig&, const Admissible&);
CMLARM_INSTANTIATE(c64)
#if CMLARM_COMPLEX128  // (hypervector.hpp)
CMLARM_INSTANTIATE(c128)
#endif
#undef CMLARM_INSTANTIATE

}  // namespace cmlarm
