#include "cmlarm/solutions.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "factorize/engine.hpp"
#include "factorize/round.hpp"
#include "factorize/target.hpp"

namespace cmlarm {

namespace {

/// Restarts of an iterative method at a fixed threshold, collecting the distinct accepted decodings.
template <class T>
class Solutions {
 public:
  Solutions(const Codebooks<T>& books, const Vector<T>& p, const FactorizeConfig& c, const std::vector<Index>& current)
      : c_(c), current_(current), engine_(books, p, c, c.parallel), rng_(c.seed) {}

  std::vector<FactorizeResult> run(Index inits) {
    RoundOptions options;
    options.stop_on_accept = false;
    for (Index done = 0; done < inits;) {
      const Index w = std::min(c_.parallel, inits - done);
      engine_.start(w, done, current_, rng_);
      run_round<T>(engine_, options, [&](Index pos, Index j, Index iters) { return consider(pos, done + j, iters); });
      done += w;
    }
    std::vector<FactorizeResult> out;
    for (auto& kv : found_) out.push_back(std::move(kv.second));
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.similarity > b.similarity; });
    return out;
  }

 private:
  /// The read-out of column pos, the call's initialization `init` (0-based): kept when it is new and
  /// reaches the threshold.
  bool consider(Index pos, Index init, Index iterations) {
    const auto idx = engine_.decode(pos);
    const Similarity sim = engine_.product_similarity(idx);
    const double s = sim.by(c_.acceptance);
    if (s < c_.threshold || found_.count(idx)) return false;
    FactorizeResult r;
    r.indices = idx;
    set_similarity(r, sim, c_.acceptance);
    r.threshold = c_.threshold;
    r.inits = init + 1;
    r.iterations = iterations;
    r.converged = true;
    r.first_init = init == 0;
    r.factor_similarities = engine_.factor_similarities(pos, idx);
    r.reason = "found on initialization " + show(init + 1);
    found_.emplace(idx, std::move(r));
    return true;
  }

  const FactorizeConfig& c_;
  const std::vector<Index>& current_;
  Engine<T> engine_;
  Rng rng_;
  std::map<std::vector<Index>, FactorizeResult> found_;
};

}  // namespace

template <class T>
std::vector<FactorizeResult> factorize_solutions(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& target,
                                                 Index inits, const FactorizeConfig& config,
                                                 const std::vector<Index>& current) {
  check_config(config);
  require_count(inits, kMaxInits, "inits");
  check_target(books, target, "p");
  if (!current.empty()) books.check_indices(current, "current");
  const Vector<T> p = well_scaled<T>(target);
  return Solutions<T>(books, p, config, current).run(inits);  // (an engine refuses Method::Exhaustive)
}

Index closest_configuration(const std::vector<std::vector<Index>>& candidates, const std::vector<Index>& current,
                            const std::vector<Index>& sizes, const std::vector<bool>& ring) {
  if (sizes.size() != current.size()) fail("sizes", "has " + show(sizes.size()) + " entries for " + show(current.size()) + " factors");
  if (ring.size() != current.size()) fail("ring", "has " + show(ring.size()) + " entries for " + show(current.size()) + " factors");
  Index best = -1;
  Index best_cost = 0;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (candidates[c].size() != current.size())
      fail("candidates", "entry " + show(c) + " has " + show(candidates[c].size()) + " indices for " + show(current.size()) + " factors");
    Index cost = 0;
    for (std::size_t k = 0; k < current.size(); ++k) {
      const Index m = sizes[k];
      const Index a = candidates[c][k], b = current[k];
      if (a < 0 || a >= m || b < 0 || b >= m) fail("candidates", "index outside 0.." + show(m - 1) + " for factor " + show(k));
      const Index diff = std::abs(a - b);
      cost += ring[k] ? std::min(diff, m - diff) : diff;
    }
    if (best < 0 || cost < best_cost) best = static_cast<Index>(c), best_cost = cost;  // first (best-similarity) wins ties
  }
  return best;
}

template std::vector<FactorizeResult> factorize_solutions<c64>(const Codebooks<c64>&, const Eigen::Ref<const Vector<c64>>&, Index,
                                                               const FactorizeConfig&, const std::vector<Index>&);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template std::vector<FactorizeResult> factorize_solutions<c128>(const Codebooks<c128>&, const Eigen::Ref<const Vector<c128>>&,
                                                                Index, const FactorizeConfig&, const std::vector<Index>&);
#endif

}  // namespace cmlarm
