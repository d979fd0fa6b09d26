#include "cmlarm/factorize.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <thread>

namespace cmlarm {

template <class T>
Codebooks<T>::Codebooks(std::vector<Matrix<T>> books) : books_(std::move(books)) {
  if (books_.empty()) fail("codebooks", "is empty; need at least one codebook");
  for (std::size_t k = 0; k < books_.size(); ++k) {
    const std::string name = "codebooks[" + show(k) + "]";
    require_nonempty(books_[k], name);
    require_finite(books_[k], name);
    if (books_[k].rows() != books_.front().rows())
      fail(name, "has dimension " + show(books_[k].rows()) + " but codebooks[0] has " + show(books_.front().rows()));
    for (Index j = 0; j < books_[k].cols(); ++j)
      if (books_[k].col(j).norm() == RealOf<T>(0)) fail(name, "entry " + show(j) + " is the zero vector");
    pinvs_.push_back(pseudo_inverse<T>(books_[k]).transpose());
    norms_.push_back(books_[k].colwise().norm().transpose().template cast<double>());
  }
}

template <class T>
void Codebooks<T>::check_indices(const std::vector<Index>& indices, const std::string& name) const {
  if (static_cast<Index>(indices.size()) != count())
    fail(name, "has " + show(indices.size()) + " indices for " + show(count()) + " codebooks");
  for (Index k = 0; k < count(); ++k)
    if (indices[static_cast<std::size_t>(k)] < 0 || indices[static_cast<std::size_t>(k)] >= size(k))
      fail(name, "index " + show(indices[static_cast<std::size_t>(k)]) + " of codebook " + show(k) +
                     " is outside 0.." + show(size(k) - 1));
}

template <class T>
Vector<T> Codebooks<T>::product(const std::vector<Index>& indices) const {
  check_indices(indices, "indices");
  Vector<T> out = books_[0].col(indices[0]);
  for (Index k = 1; k < count(); ++k) out = out.cwiseProduct(books_[static_cast<std::size_t>(k)].col(indices[static_cast<std::size_t>(k)]));
  return out;
}

template <class T>
double Codebooks<T>::configurations() const {
  double c = 1.0;
  for (const auto& b : books_) c *= static_cast<double>(b.cols());
  return c;
}

void check_config(const FactorizeConfig& c) {
  require_positive_count(c.max_iterations, "max_iterations");
  require_positive_count(c.check_every, "check_every");
  require_positive_count(c.max_inits, "max_inits");
  if (!(std::isfinite(c.threshold) && c.threshold > 0 && c.threshold <= 1))
    fail("threshold", "is " + show(c.threshold) + "; must be in (0, 1]");
  if (!(std::isfinite(c.threshold_floor) && c.threshold_floor > 0 && c.threshold_floor <= c.threshold))
    fail("threshold_floor", "is " + show(c.threshold_floor) + "; must be in (0, threshold]");
  if (!(std::isfinite(c.threshold_step) && c.threshold_step > 0))
    fail("threshold_step", "is " + show(c.threshold_step) + "; must be > 0");
  if (!(std::isfinite(c.beta) && c.beta > 0)) fail("beta", "is " + show(c.beta) + "; must be finite and > 0");
  if (!(std::isfinite(c.hopfield_converged) && c.hopfield_converged > 0 && c.hopfield_converged <= 1))
    fail("hopfield_converged", "is " + show(c.hopfield_converged) + "; must be in (0, 1]");
  if (!(std::isfinite(c.randomize_probability) && c.randomize_probability >= 0 && c.randomize_probability <= 1))
    fail("randomize_probability", "is " + show(c.randomize_probability) + "; must be in [0, 1]");
}

namespace {

template <class T>
void check_target(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const std::string& name) {
  require_rows(p, books.dim(), name);
  require_finite(p, name);
  for (Index i = 0; i < p.size(); ++i)
    if (p(i) == T(0)) fail(name, "element " + show(i) + " is zero; a target must be a phasor vector");
}

/// One factorization engine: codebooks with their column norms, the target, and scratch space.
template <class T>
class Engine {
 public:
  Engine(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const FactorizeConfig& c)
      : books_(books), p_(p), c_(c), n_(books.count()), x_(static_cast<std::size_t>(n_)) {
    p_norm_ = static_cast<double>(p_.norm());
  }

  /// Estimates for an initialization: superposition / current entry, or random phasors where drawn.
  void init(const std::vector<Index>& current, const std::vector<char>& randomize, Rng& rng) {
    for (Index k = 0; k < n_; ++k) {
      auto& x = x_[static_cast<std::size_t>(k)];
      if (randomize[static_cast<std::size_t>(k)]) {
        x = random_phasors<T>(books_.dim(), 1, rng).col(0);
      } else if (!current.empty()) {
        x = books_[k].col(current[static_cast<std::size_t>(k)]);
      } else if (c_.method == Method::Hopfield) {
        x = books_[k].rowwise().mean();  // uniform softmax weights
      } else {
        x = normalize<T>(Matrix<T>(books_[k].rowwise().sum())).col(0);
      }
    }
  }

  /// Runs one initialization from the current estimates; returns the iterations used.
  Index run(std::vector<Eigen::MatrixXd>* trace) {
    if (trace) {
      trace->assign(static_cast<std::size_t>(n_), {});
      for (Index k = 0; k < n_; ++k) (*trace)[static_cast<std::size_t>(k)].resize(c_.max_iterations + 1, books_.size(k));
      record(*trace, 0);
    }
    std::vector<Index> last_check = decode();
    std::vector<Vector<T>> next(x_.size());
    Index it = 0;
    while (it < c_.max_iterations) {
      ++it;
      for (Index k = 0; k < n_; ++k)
        update(k, c_.order == Order::Sequential ? x_[static_cast<std::size_t>(k)] : next[static_cast<std::size_t>(k)]);
      if (c_.order == Order::Synchronous) std::swap(x_, next);
      if (trace) record(*trace, it);
      if (c_.method == Method::Resonator) {
        if (it % c_.check_every == 0) {
          const auto now = decode();
          if (now == last_check) break;
          last_check = now;
        }
      } else if (hopfield_converged()) {
        break;
      }
    }
    if (trace)
      for (auto& t : *trace) t.conservativeResize(it + 1, Eigen::NoChange);
    return it;
  }

  /// The decoded indices: largest |b^H x| / (|b| |x|) per codebook.
  std::vector<Index> decode() const {
    std::vector<Index> idx(static_cast<std::size_t>(n_));
    for (Index k = 0; k < n_; ++k) abs_cos(k).maxCoeff(&idx[static_cast<std::size_t>(k)]);
    return idx;
  }

  std::vector<double> factor_similarities(const std::vector<Index>& idx) const {
    std::vector<double> s;
    for (Index k = 0; k < n_; ++k) s.push_back(abs_cos(k)(idx[static_cast<std::size_t>(k)]));
    return s;
  }

  /// Real and magnitude similarity of the product of the entries with p.
  std::pair<double, double> product_similarity(const std::vector<Index>& idx) const {
    const Vector<T> q = books_.product(idx);
    const auto dot = p_.dot(q);  // p^H q
    const double scale = p_norm_ * static_cast<double>(q.norm());
    return {static_cast<double>(dot.real()) / scale, static_cast<double>(std::abs(dot)) / scale};
  }

 private:
  /// u = p (.) prod_{j != k} conj(x_j), into the scratch vector u_.
  void unbind_others(Index k) {
    u_ = p_;
    for (Index j = 0; j < n_; ++j)
      if (j != k) u_.array() *= x_[static_cast<std::size_t>(j)].array().conjugate();
  }

  /// The new estimate of factor k, written into out (no allocation once the scratch has grown).
  void update(Index k, Vector<T>& out) {
    unbind_others(k);
    const Matrix<T>& b = books_[k];
    if (c_.method == Method::Resonator) {
      if (c_.projection == Projection::Adjoint)
        coef_.noalias() = b.adjoint() * u_;  // B B^H u
      else
        coef_.noalias() = books_.pinv_transposed(k).transpose() * u_;  // B B^+ u
      out.noalias() = b * coef_;
      normalize_in_place<T>(out);  // f of Eq. 16
      return;
    }
    const double un = static_cast<double>(u_.norm());
    coef_.noalias() = b.adjoint() * u_;
    Eigen::VectorXd s = coef_.real().template cast<double>().cwiseQuotient(books_.norms(k));
    if (un > 0) s /= un;
    s = (c_.beta * (s.array() - s.maxCoeff())).exp().matrix();
    s /= s.sum();
    out.noalias() = b * s.template cast<T>();
  }

  /// Complex cosines b_j^H x / (|b_j| |x|) of factor k's estimate with every entry of its codebook.
  Vector<T> cosines(Index k) const {
    const auto& x = x_[static_cast<std::size_t>(k)];
    const double xn = static_cast<double>(x.norm());
    Vector<T> c = (books_[k].adjoint() * x).cwiseQuotient(books_.norms(k).template cast<T>());
    return xn > 0 ? Vector<T>(c / RealOf<T>(xn)) : c;
  }
  Eigen::VectorXd abs_cos(Index k) const { return cosines(k).cwiseAbs().template cast<double>(); }
  Eigen::VectorXd real_cos(Index k) const { return cosines(k).real().template cast<double>(); }

  bool hopfield_converged() const {
    for (Index k = 0; k < n_; ++k)
      if (abs_cos(k).maxCoeff() < c_.hopfield_converged) return false;
    return true;
  }

  void record(std::vector<Eigen::MatrixXd>& trace, Index row) const {
    for (Index k = 0; k < n_; ++k) trace[static_cast<std::size_t>(k)].row(row) = real_cos(k).transpose();
  }

  const Codebooks<T>& books_;
  const Eigen::Ref<const Vector<T>> p_;
  const FactorizeConfig& c_;
  Index n_;
  std::vector<Vector<T>> x_;
  Vector<T> u_, coef_;  // scratch
  double p_norm_ = 1.0;
};

/// Which factors a restart re-draws: each with the configured probability, at least one.
std::vector<char> draw_subset(Index n, double prob, Rng& rng) {
  std::vector<char> r(static_cast<std::size_t>(n), 0);
  bool any = false;
  for (auto& v : r) any |= (v = rng.uniform() < prob);
  if (!any) r[rng.below(static_cast<std::uint64_t>(n))] = 1;
  return r;
}

}  // namespace

template <class T>
FactorizeResult factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                          const FactorizeConfig& config, const std::vector<Index>& current,
                          const Admissible& admissible) {
  check_config(config);
  check_target(books, p, "p");
  if (!current.empty()) books.check_indices(current, "current");
  Engine<T> engine(books, p, config);
  Rng rng(config.seed);
  const Index n = books.count();
  FactorizeResult best;
  best.similarity = -2.0;
  std::vector<Eigen::MatrixXd> trace;
  Index total_inits = 0, total_iterations = 0;
  // Thresholds are computed from the start value, not by repeated subtraction, so 0.99 - 3 * 0.01 is 0.96.
  // The floor itself is the last level tried, even when it is not a whole number of steps below the start.
  double previous = 2.0;
  for (Index level = 0;; ++level) {
    double theta = config.threshold - static_cast<double>(level) * config.threshold_step;
    if (theta < config.threshold_floor - 1e-12) {
      if (previous <= config.threshold_floor + 1e-12) break;
      theta = config.threshold_floor;
    }
    previous = theta;
    if (level > 0 && best.similarity >= theta) {  // the best seen clears the relaxed threshold
      best.threshold = theta;
      best.converged = true;
      best.reason = "accepted the best configuration seen (similarity " + show_short(best.similarity) +
                    ") at the relaxed threshold " + show_short(theta);
      break;
    }
    bool accepted = false;
    for (Index i = 0; i < config.max_inits; ++i) {
      const bool first = total_inits == 0;
      engine.init(current, first ? std::vector<char>(static_cast<std::size_t>(n), 0)
                                 : draw_subset(n, config.randomize_probability, rng), rng);
      const Index iters = engine.run(config.trace ? &trace : nullptr);
      ++total_inits;
      total_iterations += iters;
      if (first) best.first_init_iterations = iters;
      const auto idx = engine.decode();
      if (admissible && !admissible(idx)) continue;  // as if it had missed the threshold
      const auto [sr, sm] = engine.product_similarity(idx);
      const double s = config.acceptance == Acceptance::Real ? sr : sm;
      if (s > best.similarity) {
        best.indices = idx;
        best.similarity = s;
        best.similarity_real = sr;
        best.similarity_magnitude = sm;
        best.factor_similarities = engine.factor_similarities(idx);
        if (config.trace) best.trace = trace;
      }
      if (s >= theta) {
        best.threshold = theta;
        best.converged = true;
        best.first_init = total_inits == 1;
        best.reason = "accepted on initialization " + show(total_inits) + " at threshold " + show_short(theta);
        accepted = true;
        break;
      }
    }
    if (accepted) break;
    best.threshold = theta;
  }
  best.inits = total_inits;
  best.iterations = total_iterations;
  if (best.indices.empty()) {
    best.similarity = 0.0;
    best.reason = "no admissible configuration was decoded in " + show(total_inits) + " initializations";
  } else if (!best.converged)
    best.reason = "no configuration reached the threshold floor " + show_short(config.threshold_floor) + " in " +
                  show(total_inits) + " initializations; returning the best seen (similarity " +
                  show(best.similarity) + ")";
  return best;
}

template <class T>
std::vector<FactorizeResult> factorize_batch(const Codebooks<T>& books, const Eigen::Ref<const Matrix<T>>& targets,
                                             const FactorizeConfig& config, unsigned threads,
                                             const std::vector<std::vector<Index>>& current) {
  check_config(config);
  require_rows(targets, books.dim(), "targets");
  if (targets.cols() == 0) fail("targets", "is empty (no targets)");
  if (!current.empty() && static_cast<Index>(current.size()) != targets.cols())
    fail("current", "has " + show(current.size()) + " configurations for " + show(targets.cols()) + " targets");
  for (Index i = 0; i < targets.cols(); ++i) {
    check_target<T>(books, targets.col(i), "targets");
    if (!current.empty()) books.check_indices(current[static_cast<std::size_t>(i)], "current");
  }
  std::vector<FactorizeResult> out(static_cast<std::size_t>(targets.cols()));
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(targets.cols()));
  std::atomic<Index> next{0};
  auto work = [&] {
    for (Index i; (i = next++) < targets.cols();) {
      FactorizeConfig c = config;
      c.seed = config.seed + static_cast<std::uint64_t>(i);
      out[static_cast<std::size_t>(i)] =
          factorize<T>(books, Vector<T>(targets.col(i)), c, current.empty() ? std::vector<Index>{} : current[static_cast<std::size_t>(i)]);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return out;
}

template <class T>
std::vector<FactorizeResult> factorize_solutions(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                                 Index inits, const FactorizeConfig& config,
                                                 const std::vector<Index>& current) {
  check_config(config);
  require_positive_count(inits, "inits");
  check_target(books, p, "p");
  if (!current.empty()) books.check_indices(current, "current");
  Engine<T> engine(books, p, config);
  Rng rng(config.seed);
  const Index n = books.count();
  std::map<std::vector<Index>, FactorizeResult> found;
  for (Index i = 0; i < inits; ++i) {
    engine.init(current, i == 0 ? std::vector<char>(static_cast<std::size_t>(n), 0)
                                : draw_subset(n, config.randomize_probability, rng), rng);
    const Index iters = engine.run(nullptr);
    const auto idx = engine.decode();
    const auto [sr, sm] = engine.product_similarity(idx);
    const double s = config.acceptance == Acceptance::Real ? sr : sm;
    if (s < config.threshold || found.count(idx)) continue;
    FactorizeResult r;
    r.indices = idx;
    r.similarity = s;
    r.similarity_real = sr;
    r.similarity_magnitude = sm;
    r.threshold = config.threshold;
    r.inits = i + 1;
    r.iterations = iters;
    r.converged = true;
    r.first_init = i == 0;
    r.factor_similarities = engine.factor_similarities(idx);
    r.reason = "found on initialization " + show(i + 1);
    found.emplace(idx, std::move(r));
  }
  std::vector<FactorizeResult> out;
  for (auto& kv : found) out.push_back(std::move(kv.second));
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.similarity > b.similarity; });
  return out;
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

template <class T>
ExhaustiveResult exhaustive_search(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, double threshold,
                                   Acceptance acceptance) {
  check_target(books, p, "p");
  if (!std::isfinite(threshold)) fail("threshold", "is " + show(threshold) + "; must be finite");
  if (books.configurations() > 1e9)
    fail("codebooks", "have " + show(books.configurations()) + " configurations; exhaustive search is capped at 1e9");
  const Index n = books.count();
  ExhaustiveResult r;
  r.configurations = books.configurations();
  r.similarity = -2.0;
  std::vector<Index> idx(static_cast<std::size_t>(n), 0);
  const Matrix<T>& last = books[n - 1];
  const Matrix<RealOf<T>> last_abs2 = last.cwiseAbs2();
  const double p_norm = static_cast<double>(p.norm());
  Vector<T> v(p.size()), prefix(p.size());
  // Odometer over all but the last codebook; the last one in one matrix-vector product.
  for (;;) {
    prefix.setOnes();
    for (Index k = 0; k + 1 < n; ++k) prefix = prefix.cwiseProduct(books[k].col(idx[static_cast<std::size_t>(k)]));
    v = p.cwiseProduct(prefix.conjugate());
    const Vector<T> c = last.adjoint() * v;  // conj(p^H (prefix (.) last_j)) for every j
    // |prefix (.) last_j|^2 = sum_i |prefix_i|^2 |last_ij|^2, for every j at once.
    const Eigen::VectorXd norms = (last_abs2.transpose() * prefix.cwiseAbs2()).template cast<double>().cwiseSqrt();
    for (Index j = 0; j < last.cols(); ++j) {
      const double dot = acceptance == Acceptance::Real ? static_cast<double>(c(j).real()) : static_cast<double>(std::abs(c(j)));
      const double s = dot / (p_norm * norms(j));
      if (s >= threshold) ++r.above_threshold;
      if (s > r.similarity) {
        r.similarity = s;
        r.indices = idx;
        r.indices.back() = j;
      }
    }
    Index k = n - 2;
    while (k >= 0 && ++idx[static_cast<std::size_t>(k)] == books.size(k)) idx[static_cast<std::size_t>(k--)] = 0;
    if (k < 0) break;
  }
  return r;
}

#define CMLARM_INSTANTIATE(T)                                                                                     \
  template class Codebooks<T>;                                                                                    \
  template FactorizeResult factorize<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&,                  \
                                        const FactorizeConfig&, const std::vector<Index>&, const Admissible&);    \
  template std::vector<FactorizeResult> factorize_batch<T>(const Codebooks<T>&, const Eigen::Ref<const Matrix<T>>&, \
                                                           const FactorizeConfig&, unsigned,                      \
                                                           const std::vector<std::vector<Index>>&);               \
  template std::vector<FactorizeResult> factorize_solutions<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, \
                                                               Index, const FactorizeConfig&, const std::vector<Index>&); \
  template ExhaustiveResult exhaustive_search<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, double, Acceptance);
CMLARM_INSTANTIATE(c64)
CMLARM_INSTANTIATE(c128)
#undef CMLARM_INSTANTIATE

}  // namespace cmlarm
