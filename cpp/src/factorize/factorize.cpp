// factorize(): the threshold ladder over rounds of an iterative method, the pair ascent of the best
// configuration found, and the result that says what happened.
#include "cmlarm/factorize.hpp"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <map>

#include "factorize/engine.hpp"
#include "factorize/exhaustive_method.hpp"
#include "factorize/pair_ascent.hpp"
#include "factorize/round.hpp"
#include "factorize/target.hpp"

namespace cmlarm {

namespace {

/// One factorization by an iterative method: levels of the threshold ladder, rounds of `parallel`
/// initializations at each, max_inits of them per level; then the pair ascent and the reason.
template <class T>
class Search {
 public:
  Search(const Codebooks<T>& books, const Vector<T>& p, const FactorizeConfig& c, const std::vector<Index>& current,
         const Admissible& admissible)
      : books_(books), p_(p), c_(c), current_(current), admissible_(admissible), deadline_(deadline_of(c)),
        engine_(books, p, c, c.parallel), rng_(c.seed) {
    if (c_.trace) engine_.keep_real_cosines(true);
    best_.similarity = -2.0;
  }

  FactorizeResult run() {
    climb();
    polish();
    finish();
    return std::move(best_);
  }

 private:
  static Clock::time_point deadline_of(const FactorizeConfig& c) {
    const auto start = Clock::now();
    if (!std::isfinite(c.deadline)) return start;
    return start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.deadline));
  }

  /// The ladder: from threshold down by threshold_step to threshold_floor, until a level accepts.
  void climb() {
    for (Index level = 0; !accepted_ && !timed_out_ && !out_of_budget_; ++level) {
      if (!enter_level(level)) break;
      if (level > 0 && best_.similarity >= theta_) {  // the best seen clears the relaxed threshold
        best_.converged = true;
        best_.reason = "accepted the best configuration seen (similarity " + show_short(best_.similarity) +
                       ") at the relaxed threshold " + show_short(theta_);
        accepted_ = true;
        break;
      }
      run_level();
    }
  }

  /// Sets the threshold of `level`; false past the floor. Thresholds are computed from the start value,
  /// not by repeated subtraction, so 0.99 - 3 * 0.01 is 0.96. The floor itself is the last level tried,
  /// even when it is not a whole number of steps below the start.
  bool enter_level(Index level) {
    double theta = c_.threshold - static_cast<double>(level) * c_.threshold_step;
    if (theta < c_.threshold_floor - 1e-12) {
      if (previous_ <= c_.threshold_floor + 1e-12) return false;
      theta = c_.threshold_floor;
    }
    previous_ = theta;
    theta_ = theta;
    best_.threshold = theta;
    return true;
  }

  /// Rounds of up to `parallel` initializations, max_inits of them at this threshold (within the budget).
  void run_level() {
    for (Index left = c_.max_inits; left > 0 && !accepted_ && !timed_out_;) {
      Index w = std::min(left, c_.parallel);
      if (c_.budget - total_inits_ < w) w = c_.budget - total_inits_;
      if (w <= 0) {
        out_of_budget_ = true;
        break;
      }
      run_one_round(w);
      left -= w;
    }
  }

  void run_one_round(Index w) {
    engine_.start(w, total_inits_, current_, rng_);
    round_ = rounds_;
    traced_ = -1;
    RoundOptions options;
    options.deadline = std::isfinite(c_.deadline) ? &deadline_ : nullptr;
    options.trace = c_.trace;
    const RoundResult r = run_round<T>(engine_, options, [this](Index pos, Index j, Index) { return consider(pos, j); });
    total_iterations_ += r.iterations;
    timed_out_ = r.timed_out;
    if (c_.trace && traced_ >= 0) best_.trace = r.traces[static_cast<std::size_t>(traced_)];
    if (round_ == 0) best_.first_init_iterations = r.column_iterations[0];
    total_inits_ += w;
    ++rounds_;
    if (best_.similarity >= theta_) {
      accepted_ = true;
      best_.converged = true;
      best_.first_round = round_ == 0;
      best_.reason = "accepted in round " + show(rounds_) + " (initializations " + show(total_inits_ - w + 1) + ".." +
                     show(total_inits_) + ") at threshold " + show_short(theta_);
    }
  }

  /// The read-out of column pos (initialization j of the round): kept when it is the best so far;
  /// accepted when admissible and at the threshold.
  bool consider(Index pos, Index j) {
    const auto idx = engine_.decode(pos);
    if (admissible_ && !admissible_(idx)) return false;  // as if it had missed the threshold
    const Similarity sim = engine_.product_similarity(idx);
    const double s = sim.by(c_.acceptance);
    if (s > best_.similarity) {
      best_.indices = idx;
      set_similarity(best_, sim, c_.acceptance);
      best_.factor_similarities = engine_.factor_similarities(pos, idx);
      traced_ = j;  // its trace is copied when the round ends (complete then)
    }
    if (round_ == 0 && j == 0 && s >= theta_) first_accepted_ = true;
    pool_.emplace(idx, s);
    return s >= theta_;
  }

  /// The pair ascent of the returned configuration (and of the next-best decodings).
  void polish() {
    if (!c_.polish || best_.indices.empty() || books_.count() < 2) return;
    if (timed_out_ || (std::isfinite(c_.deadline) && Clock::now() >= deadline_)) return;  // the deadline holds
    const double before = best_.similarity;
    const Ascent a = ascend_candidates<T>(books_, p_, c_, admissible_, {best_.indices, best_.similarity}, pool_);
    best_.indices = a.indices;
    set_similarity(best_, engine_.product_similarity(best_.indices), c_.acceptance);
    if (best_.similarity > before + 1e-9) best_.polished = true;
    if (!best_.converged && best_.similarity >= best_.threshold) {
      best_.converged = true;
      best_.reason = "accepted after the pair ascent raised the best configuration's similarity to " + show_short(best_.similarity);
    }
  }

  /// The returned configuration, then every other decoding at the final threshold, best first.
  void list_accepted() {
    if (best_.indices.empty()) return;
    best_.accepted.push_back(best_.indices);
    std::vector<std::pair<double, std::vector<Index>>> ranked;
    for (const auto& [idx, s] : pool_)
      if (s >= best_.threshold && idx != best_.indices) ranked.emplace_back(s, idx);
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (auto& r : ranked) best_.accepted.push_back(std::move(r.second));
  }

  void finish() {
    list_accepted();
    best_.inits = total_inits_;
    best_.iterations = total_iterations_;
    best_.rounds = rounds_;
    best_.first_init = best_.converged && first_accepted_;  // the first initialization itself cleared the first threshold
    const std::string why = timed_out_ ? "the deadline of " + show_short(c_.deadline) + " s passed after " + show(total_inits_) + " initializations"
                          : out_of_budget_ ? "the budget of " + show(c_.budget) + " initializations is spent"
                                           : "no configuration reached the threshold floor " + show_short(c_.threshold_floor) + " in " +
                                                 show(total_inits_) + " initializations";
    if (best_.indices.empty()) {
      best_.similarity = 0.0;
      best_.reason = (timed_out_ || out_of_budget_ ? why + "; " : "") + "no admissible configuration was decoded in " +
                     show(total_inits_) + " initializations";
    } else if (!best_.converged) {
      best_.reason = why + "; returning the best seen (similarity " + show(best_.similarity) + ")";
    }
  }

  const Codebooks<T>& books_;
  const Vector<T>& p_;
  const FactorizeConfig& c_;
  const std::vector<Index>& current_;
  const Admissible& admissible_;
  const Clock::time_point deadline_;  // taken before the engine is built
  Engine<T> engine_;
  Rng rng_;
  FactorizeResult best_;
  Index total_inits_ = 0, total_iterations_ = 0, rounds_ = 0, round_ = 0, traced_ = -1;
  bool timed_out_ = false, out_of_budget_ = false, accepted_ = false, first_accepted_ = false;
  double theta_ = 0.0, previous_ = 2.0;
  std::map<std::vector<Index>, double> pool_;  // distinct admissible decodings: polish_candidates, accepted
};

}  // namespace

template <class T>
FactorizeResult factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& target,
                          const FactorizeConfig& config, const std::vector<Index>& current,
                          const Admissible& admissible) {
  check_config(config);
  check_target(books, target, "p");
  if (!current.empty()) books.check_indices(current, "current");
  const Vector<T> p = well_scaled<T>(target);
  if (config.method == Method::Exhaustive) return exhaustive_factorize<T>(books, p, config, admissible);
  return Search<T>(books, p, config, current, admissible).run();
}

template FactorizeResult factorize<c64>(const Codebooks<c64>&, const Eigen::Ref<const Vector<c64>>&, const FactorizeConfig&,
                                        const std::vector<Index>&, const Admissible&);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template FactorizeResult factorize<c128>(const Codebooks<c128>&, const Eigen::Ref<const Vector<c128>>&, const FactorizeConfig&,
                                         const std::vector<Index>&, const Admissible&);
#endif

}  // namespace cmlarm
