#include "cmlarm/factorize.hpp"
#include "cmlarm/interrupt.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <numeric>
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
    for (Index j = 0; j < books_[k].cols(); ++j) {
      if (books_[k].col(j).norm() == RealOf<T>(0)) fail(name, "entry " + show(j) + " is the zero vector");
      // products of entries multiply their scales: keep them where float sums neither over- nor underflow
      const double rms = std::sqrt(books_[k].col(j).template cast<std::complex<double>>().squaredNorm() /
                                   static_cast<double>(books_[k].rows()));
      if (!(rms >= 1e-6 && rms <= 1e6))
        fail(name, "entry " + show(j) + " has RMS modulus " + show(rms) + "; entries must be within 1e-6..1e6 "
                   "(codebooks hold phasor-like vectors)");
    }
    pinvs_.push_back(pseudo_inverse<T>(books_[k]).transpose());
    grams_.push_back(books_[k].adjoint() * books_[k]);
    norms_.push_back(books_[k].colwise().norm().transpose().template cast<double>());
    unit_modulus_ = unit_modulus_ && ((books_[k].cwiseAbs().array() - RealOf<T>(1)).abs() < RealOf<T>(1e-4)).all();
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
  require_count(c.max_iterations, kMaxIterations, "max_iterations");
  require_positive_count(c.check_every, "check_every");
  require_count(c.max_inits, kMaxInits, "max_inits");
  if (!(std::isfinite(c.threshold) && c.threshold > 0 && c.threshold <= 1))
    fail("threshold", "is " + show(c.threshold) + "; must be in (0, 1]");
  if (!(std::isfinite(c.threshold_floor) && c.threshold_floor > 0 && c.threshold_floor <= c.threshold))
    fail("threshold_floor", "is " + show(c.threshold_floor) + "; must be in (0, threshold]");
  if (!(std::isfinite(c.threshold_step) && c.threshold_step > 0))
    fail("threshold_step", "is " + show(c.threshold_step) + "; must be > 0");
  if ((c.threshold - c.threshold_floor) / c.threshold_step > 1e4)
    fail("threshold_step", "is " + show(c.threshold_step) + ": " + show((c.threshold - c.threshold_floor) / c.threshold_step) +
                               " levels from threshold to threshold_floor; at most 10,000");
  if (!(std::isfinite(c.beta) && c.beta > 0)) fail("beta", "is " + show(c.beta) + "; must be finite and > 0");
  if (!(std::isfinite(c.beta_start) && c.beta_start > 0)) fail("beta_start", "is " + show(c.beta_start) + "; must be finite and > 0");
  if (c.anneal_iterations < 0 || c.anneal_iterations > kMaxIterations)
    fail("anneal_iterations", "is " + show(c.anneal_iterations) + "; must be in 0.." + show(kMaxIterations));
  if (!(std::isfinite(c.hopfield_converged) && c.hopfield_converged > 0 && c.hopfield_converged <= 1))
    fail("hopfield_converged", "is " + show(c.hopfield_converged) + "; must be in (0, 1]");
  if (!(std::isfinite(c.randomize_probability) && c.randomize_probability >= 0 && c.randomize_probability <= 1))
    fail("randomize_probability", "is " + show(c.randomize_probability) + "; must be in [0, 1]");
  require_positive_count(c.parallel, "parallel");
  if (c.parallel > 4096) fail("parallel", "is " + show(c.parallel) + "; at most 4096 initializations per round");
  require_positive_count(c.budget, "budget");
  if (!(c.deadline > 0)) fail("deadline", "is " + show(c.deadline) + "; must be > 0 seconds (inf for none)");
  if (!(std::isfinite(c.ridge) && c.ridge >= 0)) fail("ridge", "is " + show(c.ridge) + "; must be finite and >= 0");
  require_positive_count(c.polish_candidates, "polish_candidates");
  if (c.polish_candidates > 4096) fail("polish_candidates", "is " + show(c.polish_candidates) + "; at most 4096");
  if (!(c.exhaustive_limit > 0)) fail("exhaustive_limit", "is " + show(c.exhaustive_limit) + "; must be > 0");
}

namespace {

template <class T>
void check_target(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const std::string& name) {
  require_rows(p, books.dim(), name);
  require_finite(p, name);
  for (Index i = 0; i < p.size(); ++i)
    if (p(i) == T(0)) fail(name, "element " + show(i) + " is zero; a target must be a phasor vector");
}

/// p itself, or p divided by its RMS modulus when that is below 1e-12 or above 1e12: the similarities do not
/// depend on the scale, but float sums of squares would under- or overflow (p * 1e-30 gave similarity inf).
template <class T>
Vector<T> well_scaled(const Eigen::Ref<const Vector<T>>& p) {
  const double rms = std::sqrt(p.template cast<std::complex<double>>().squaredNorm() / static_cast<double>(p.size()));
  if (rms >= 1e-12 && rms <= 1e12) return p;
  return (p.template cast<std::complex<double>>() / rms).template cast<T>();
}

/// Random phasors for a restart, in place: phases on a grid of 4,096 steps (12 bits each, five from one 64-bit
/// draw) looked up in a table, several times faster than a cosine and sine per element (the restarts' phasors
/// were the largest cost of a round after the products). Portable: the same draws on every machine.
template <class T, class Col>
void restart_phasors(Col&& x, Rng& rng) {
  static const std::vector<T> table = [] {
    std::vector<T> t(4096);
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double phase = 6.283185307179586476925286766559 * static_cast<double>(i) / 4096.0;
      t[i] = T(static_cast<RealOf<T>>(std::cos(phase)), static_cast<RealOf<T>>(std::sin(phase)));
    }
    return t;
  }();
  std::uint64_t bits = 0;
  for (Index i = 0; i < x.size(); ++i) {
    if (i % 5 == 0) bits = rng.next();
    x(i) = table[bits & 4095u];
    bits >>= 12;
  }
}

/// The factorization engine: a block of K estimates per factor advanced together (column j of X_k is
/// factor k's estimate in the j-th initialization of a round), so that every codebook product is one
/// matrix-matrix product (m_k x d)(d x w) through Eigen's GEMM. A round uses the first w <= K columns.
/// Allocation-free per iteration once constructed.
template <class T>
class Engine {
 public:
  Engine(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const FactorizeConfig& c, Index K)
      : books_(books), p_(p), c_(c), n_(books.count()), K_(K), w_(K), x_(static_cast<std::size_t>(n_)),
        next_(static_cast<std::size_t>(n_)), cos_(static_cast<std::size_t>(n_)) {
    const Index d = books.dim();
    for (Index k = 0; k < n_; ++k) {
      x_[static_cast<std::size_t>(k)].resize(d, K);
      if (c_.order == Order::Synchronous) next_[static_cast<std::size_t>(k)].resize(d, K);
      cos_[static_cast<std::size_t>(k)].resize(books.size(k), K);
    }
    u_.resize(d, K);
    Index m_max = 0;
    for (Index k = 0; k < n_; ++k) m_max = std::max(m_max, books.size(k));
    coef_.resize(m_max, K);
    coef2_.resize(m_max, K);
    weights_.resize(m_max, K);
    p_norm_ = static_cast<double>(p_.norm());
    if (c_.method == Method::Resonator && c_.projection == Projection::Pinv && c_.ridge > 0) {
      for (Index k = 0; k < n_; ++k) {  // (G + lambda I)^-1 B^H, transposed like Codebooks::pinv_transposed
        const Matrix<T>& b = books[k];
        Matrix<T> g = books.gram(k);
        g.diagonal().array() += static_cast<RealOf<T>>(c_.ridge) * g.diagonal().real().mean();
        const Matrix<T> g_inv = g.ldlt().solve(Matrix<T>::Identity(g.rows(), g.cols()));
        ridge_pinvs_.push_back(b.conjugate() * g_inv.transpose());  // ((G + lambda I)^-1 B^H)^T, one GEMM
        ridge_grams_.push_back(std::move(g));
      }
    }
    superposition_.resize(d, n_);  // the first initialization of each factor
    for (Index k = 0; k < n_; ++k)
      if (c_.method == Method::Hopfield)
        superposition_.col(k) = books.books()[static_cast<std::size_t>(k)].rowwise().mean();  // uniform softmax weights
      else
        superposition_.col(k) = normalize<T>(Matrix<T>(books[k].rowwise().sum())).col(0);
  }

  /// Hopfield's beta at iteration it (1-based) of an initialization: beta_start rising linearly to beta over
  /// the first anneal_iterations.
  void set_iteration(Index it) {
    const double ramp = c_.anneal_iterations > 0 ? std::min(1.0, static_cast<double>(it - 1) / static_cast<double>(c_.anneal_iterations)) : 1.0;
    beta_now_ = c_.beta_start + (c_.beta - c_.beta_start) * ramp;
  }

  Index width() const { return w_; }
  void set_width(Index w) { w_ = std::clamp<Index>(w, 1, K_); }
  /// Exchanges the estimates of columns a and b (to keep the running columns first).
  void swap_columns(Index a, Index b) {
    if (a == b) return;
    for (auto& x : x_) x.col(a).swap(x.col(b));
  }

  /// Column j's estimates for an initialization: superposition / current entry, or random phasors where drawn.
  void init(Index j, const std::vector<Index>& current, const std::vector<char>& randomize, Rng& rng) {
    for (Index k = 0; k < n_; ++k) {
      auto x = x_[static_cast<std::size_t>(k)].col(j);
      if (randomize[static_cast<std::size_t>(k)]) {
        restart_phasors<T>(x, rng);
      } else if (!current.empty()) {
        x = books_[k].col(current[static_cast<std::size_t>(k)]);
      } else {
        x = superposition_.col(k);
      }
    }
  }

  /// One iteration of every column: sequential (each factor sees the others' newest estimates) or synchronous.
  void iterate() {
    for (Index k = 0; k < n_; ++k) {
      auto& out = c_.order == Order::Sequential ? x_[static_cast<std::size_t>(k)] : next_[static_cast<std::size_t>(k)];
      update(k, out);
    }
    if (c_.order == Order::Synchronous) std::swap(x_, next_);
  }

  /// Does the update itself leave the decoding's cosines (the resonator's, from B^H U)? Then the estimates'
  /// own cosines are needed only at the start of a round and for traces.
  bool cosines_from_update() const { return c_.method == Method::Resonator && c_.decode_unbound; }

  /// |b^H x| / (|b| |x|) of every factor's estimates with its entries, for the decoding (one GEMM per factor);
  /// with decoding = false only the real parts kept for traces.
  void compute_cosines(bool decoding = true) {
    for (Index k = 0; k < n_; ++k) {
      const auto x = x_[static_cast<std::size_t>(k)].leftCols(w_);
      coef_.topLeftCorner(books_.size(k), w_).noalias() = books_[k].adjoint() * x;
      if (decoding) store_cosines(k, coef_.topLeftCorner(books_.size(k), w_), x);
      if (trace_real_) {  // the real parts too, for Fig. 5
        auto& rs = real_[static_cast<std::size_t>(k)];
        rs.resize(books_.size(k), w_);
        rs = coef_.topLeftCorner(books_.size(k), w_).real().template cast<double>();
        for (Index j = 0; j < w_; ++j) {
          const double xn = static_cast<double>(x.col(j).norm());
          rs.col(j).array() /= books_.norms(k).array() * (xn > 0 ? xn : 1.0);
        }
      }
    }
  }
  void keep_real_cosines(bool on) {
    trace_real_ = on;
    real_.assign(static_cast<std::size_t>(n_), {});
  }
  /// Real cosines of factor k (m_k x w), valid after compute_cosines with keep_real_cosines(true).
  const Eigen::MatrixXd& real_cosines(Index k) const { return real_[static_cast<std::size_t>(k)]; }

  /// Column j's decoded indices: the largest |cosine| per codebook (after compute_cosines).
  std::vector<Index> decode(Index j) const {
    std::vector<Index> idx(static_cast<std::size_t>(n_));
    for (Index k = 0; k < n_; ++k) cos_[static_cast<std::size_t>(k)].col(j).maxCoeff(&idx[static_cast<std::size_t>(k)]);
    return idx;
  }
  /// |b^H x| / (|b| |x|) of column j's estimate of each factor with its decoded entry (O(n d): only the entries
  /// idx, from the estimates themselves, also when the decoding came from the unbound vectors).
  std::vector<double> factor_similarities(Index j, const std::vector<Index>& idx) const {
    std::vector<double> s;
    for (Index k = 0; k < n_; ++k) {
      const auto x = x_[static_cast<std::size_t>(k)].col(j);
      const Index e = idx[static_cast<std::size_t>(k)];
      const double xn = static_cast<double>(x.norm());
      s.push_back(std::abs(static_cast<std::complex<double>>(books_[k].col(e).dot(x))) /
                  (books_.norms(k)(e) * (xn > 0 ? xn : 1.0)));
    }
    return s;
  }
  bool hopfield_converged(Index j) const {
    for (Index k = 0; k < n_; ++k)
      if (cos_[static_cast<std::size_t>(k)].col(j).maxCoeff() < c_.hopfield_converged) return false;
    return true;
  }

  /// Real and magnitude similarity of the product of the entries with p.
  std::pair<double, double> product_similarity(const std::vector<Index>& idx) const {
    const Vector<T> q = books_.product(idx);
    const auto dot = p_.dot(q);  // p^H q
    const double scale = p_norm_ * static_cast<double>(q.norm());
    return {static_cast<double>(dot.real()) / scale, static_cast<double>(std::abs(dot)) / scale};
  }

 private:
  /// cos_[k] = |coef| / (|b| |v|) column by column: the cosines of the vectors v whose products coef = B^H v are.
  /// With unit_norm_v every column of v is known to have the norm of p (v = p (.) unit phasors).
  template <class C, class V>
  void store_cosines(Index k, const C& coef, const V& v, bool unit_norm_v = false) {
    auto cs = cos_[static_cast<std::size_t>(k)].leftCols(w_);
    cs = coef.cwiseAbs2().template cast<double>().cwiseSqrt();
    for (Index j = 0; j < w_; ++j) {
      const double vn = unit_norm_v ? p_norm_ : static_cast<double>(v.col(j).norm());
      cs.col(j).array() /= books_.norms(k).array() * (vn > 0 ? vn : 1.0);
    }
  }

  /// U = p (.) prod_{j != k} conj(X_j), for the round's columns, into the scratch block u_.
  void unbind_others(Index k) {
    auto u = u_.leftCols(w_);
    u.colwise() = p_;
    for (Index j = 0; j < n_; ++j)
      if (j != k) u.array() *= x_[static_cast<std::size_t>(j)].leftCols(w_).array().conjugate();
  }

  /// The new estimates of factor k, written into out.
  void update(Index k, Matrix<T>& out) {
    unbind_others(k);
    const auto u = u_.leftCols(w_);
    const Matrix<T>& b = books_[k];
    const Index m = b.cols();
    auto coef = coef_.topLeftCorner(m, w_);
    auto o = out.leftCols(w_);
    if (c_.method == Method::Resonator) {
      if (c_.projection == Projection::Adjoint) {
        coef.noalias() = b.adjoint() * u;  // B B^H U
        if (cosines_from_update()) store_cosines(k, coef, u, books_.unit_modulus());
      } else {
        const bool ridge = !ridge_pinvs_.empty();
        coef.noalias() = (ridge ? ridge_pinvs_[static_cast<std::size_t>(k)] : books_.pinv_transposed(k)).transpose() * u;  // B B^+ U
        if (cosines_from_update()) {
          auto h = coef2_.topLeftCorner(m, w_);
          h.noalias() = (ridge ? ridge_grams_[static_cast<std::size_t>(k)] : books_.gram(k)) * coef;  // = B^H U
          store_cosines(k, h, u, books_.unit_modulus());
        }
      }
      o.noalias() = b * coef;
      normalize_in_place<T>(o);  // f of Eq. 16
      return;
    }
    coef.noalias() = b.adjoint() * u;
    auto wts = weights_.topLeftCorner(m, w_);
    for (Index j = 0; j < w_; ++j) {
      const double un = static_cast<double>(u.col(j).norm());
      auto s = wts.col(j);
      s = coef.col(j).real().template cast<double>().cwiseQuotient(books_.norms(k));
      if (un > 0) s /= un;
      s = (beta_now_ * (s.array() - s.maxCoeff())).exp().matrix();
      s /= s.sum();
    }
    o.noalias() = b * wts.template cast<T>();
  }

  const Codebooks<T>& books_;
  const Eigen::Ref<const Vector<T>> p_;
  const FactorizeConfig& c_;
  Index n_, K_, w_;
  std::vector<Matrix<T>> x_, next_;
  std::vector<Eigen::MatrixXd> cos_, real_;
  Matrix<T> u_, coef_, coef2_;  // scratch
  Matrix<T> superposition_;
  std::vector<Matrix<T>> ridge_pinvs_, ridge_grams_;  // with config.ridge > 0
  double beta_now_ = 0;
  Eigen::MatrixXd weights_;
  bool trace_real_ = false;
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

namespace {

using Clock = std::chrono::steady_clock;

template <class T>
FactorizeResult exhaustive_factorize(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p,
                                     const FactorizeConfig& config, const Admissible& admissible);

/// One round: the engine's first w columns, initialized, advanced together until each has converged
/// (resonator: the same decoding at two checks check_every apart; Hopfield: every factor's best
/// |cosine| >= hopfield_converged) or reached max_iterations. on_done(j, iterations) evaluates column j
/// when it finishes and returns whether it was accepted; with stop_on_accept the round ends at the check
/// where the first column is accepted. traces (optional): per column, per factor, the real cosines of
/// every iteration. Returns the iterations run, summed over the columns.
template <class T, class OnDone>
Index run_round(Engine<T>& engine, const FactorizeConfig& c, bool stop_on_accept, const Clock::time_point* deadline,
                std::vector<std::vector<Eigen::MatrixXd>>* traces, OnDone&& on_done, bool& timed_out,
                std::vector<Index>* iters = nullptr) {
  Index active = engine.width();
  std::vector<Index> changed_at(static_cast<std::size_t>(active), 0);
  if (iters) iters->assign(static_cast<std::size_t>(active), 0);
  // Finished columns are swapped behind the running ones and the block shrinks: id[pos] is the
  // initialization (0..w-1) whose estimates sit in column pos.
  std::vector<Index> id(static_cast<std::size_t>(active));
  std::iota(id.begin(), id.end(), Index{0});
  std::vector<std::vector<Index>> last(static_cast<std::size_t>(active));
  std::vector<char> finished(static_cast<std::size_t>(active), 0);
  engine.compute_cosines();
  const auto record = [&](Index row) {
    for (Index pos = 0; pos < active; ++pos)
      for (std::size_t k = 0; k < (*traces)[static_cast<std::size_t>(id[pos])].size(); ++k)
        (*traces)[static_cast<std::size_t>(id[pos])][k].row(row) = engine.real_cosines(static_cast<Index>(k)).col(pos).transpose();
  };
  if (traces) record(0);
  // With a read-out every iteration the first iteration's decoding always counts as new, so it is tested.
  if (!c.readout_every_iteration)
    for (Index pos = 0; pos < active; ++pos) last[static_cast<std::size_t>(pos)] = engine.decode(pos);
  Index iterations = 0;
  for (Index it = 1; it <= c.max_iterations && active > 0; ++it) {
    poll_interrupt();
    engine.set_iteration(it);
    engine.iterate();
    const bool check = c.method == Method::Hopfield || c.readout_every_iteration || it % c.check_every == 0 ||
                       it == c.max_iterations;
    if (engine.cosines_from_update()) {
      if (traces) engine.compute_cosines(false);
    } else if (traces || check) {
      engine.compute_cosines();
    }
    if (traces) record(it);
    if (!check) continue;
    bool accepted = false;
    for (Index pos = 0; pos < active; ++pos) {
      bool done = it == c.max_iterations, ok = false;
      if (c.method == Method::Resonator) {
        auto now = engine.decode(pos);
        const bool changed = now != last[static_cast<std::size_t>(pos)];
        if (changed) changed_at[static_cast<std::size_t>(id[pos])] = it;
        last[static_cast<std::size_t>(pos)] = std::move(now);
        if (c.readout_every_iteration) {
          // Read out every new decoding; stop when it is accepted, or when it has not changed in check_every iterations.
          if (changed) ok = on_done(pos, id[pos], it);
          done = done || ok || it - changed_at[static_cast<std::size_t>(id[pos])] >= c.check_every;
        } else {
          done = done || !changed;
          if (done) ok = on_done(pos, id[pos], it);
        }
      } else if (c.readout_every_iteration) {  // Hopfield: read out every new decoding; stop when accepted or converged
        auto now = engine.decode(pos);
        const bool changed = now != last[static_cast<std::size_t>(pos)];
        last[static_cast<std::size_t>(pos)] = std::move(now);
        const bool converged = engine.hopfield_converged(pos);
        if (changed) ok = on_done(pos, id[pos], it);
        done = done || ok || converged;
      } else {
        done = done || engine.hopfield_converged(pos);
        if (done) ok = on_done(pos, id[pos], it);
      }
      finished[static_cast<std::size_t>(pos)] = done;
      accepted = accepted || ok;
      if (!done) continue;
      iterations += it;
      if (iters) (*iters)[static_cast<std::size_t>(id[pos])] = it;
      if (traces)
        for (auto& t : (*traces)[static_cast<std::size_t>(id[pos])]) t.conservativeResize(it + 1, Eigen::NoChange);
    }
    for (Index pos = active - 1; pos >= 0; --pos) {  // compact: the running columns first
      if (!finished[static_cast<std::size_t>(pos)]) continue;
      const Index tail = active - 1;
      engine.swap_columns(pos, tail);
      std::swap(id[pos], id[tail]);
      std::swap(last[static_cast<std::size_t>(pos)], last[static_cast<std::size_t>(tail)]);
      finished[static_cast<std::size_t>(pos)] = finished[static_cast<std::size_t>(tail)];
      finished[static_cast<std::size_t>(tail)] = 0;
      --active;
    }
    if (active > 0) engine.set_width(active);
    timed_out = deadline && Clock::now() >= *deadline;
    if ((accepted && stop_on_accept) || timed_out) {
      iterations += active * it;  // the columns still running stop here
      for (Index pos = 0; pos < active; ++pos) {
        if (iters) (*iters)[static_cast<std::size_t>(id[pos])] = it;
        if (traces)
          for (auto& t : (*traces)[static_cast<std::size_t>(id[pos])]) t.conservativeResize(it + 1, Eigen::NoChange);
      }
      break;
    }
  }
  return iterations;
}

/// Per column, per factor, (max_iterations + 1) x m_k rows for the traces of a round.
template <class T>
std::vector<std::vector<Eigen::MatrixXd>> trace_buffers(const Codebooks<T>& books, const FactorizeConfig& c, Index w) {
  std::vector<std::vector<Eigen::MatrixXd>> t(static_cast<std::size_t>(w));
  for (auto& col : t)
    for (Index k = 0; k < books.count(); ++k) col.emplace_back(c.max_iterations + 1, books.size(k));
  return t;
}

/// Pair ascent from idx: for every pair of factors (k, l), the best entries of both with the others
/// fixed, all m_k x m_l of them in one product (m_k x d)(d x m_l); a move is taken when it raises the
/// similarity (and is admissible); sweeps repeat while one does, at most n of them. Returns the similarity.
template <class T>
double polish_pairs(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, std::vector<Index>& idx,
                    Acceptance acceptance, const Admissible& admissible, double similarity) {
  using R = RealOf<T>;
  const Index n = books.count();
  const double p_norm = static_cast<double>(p.norm());
  const Eigen::Matrix<R, Eigen::Dynamic, 1> p_abs2 = p.cwiseAbs2();
  const bool unit = books.unit_modulus();  // then every product of entries has norm sqrt(d)
  const double sqrt_d = std::sqrt(static_cast<double>(books.dim()));
  Vector<T> r(books.dim());
  Matrix<T> left, z;
  Eigen::Matrix<R, Eigen::Dynamic, Eigen::Dynamic> left_abs2, norms;
  // fresh(k, l): the pair was searched and no other factor has moved since, so searching it again finds nothing.
  std::vector<char> fresh(static_cast<std::size_t>(n * n), 0);
  for (Index sweep = 0; sweep < std::max<Index>(n, 1); ++sweep) {
    bool moved = false;
    for (Index k = 0; k < n; ++k)
      for (Index l = k + 1; l < n; ++l) {
        if (fresh[static_cast<std::size_t>(k * n + l)]) continue;
        fresh[static_cast<std::size_t>(k * n + l)] = 1;
        r = p.conjugate();  // conj(p) (.) the entries of the other factors
        for (Index j = 0; j < n; ++j)
          if (j != k && j != l) r.array() *= books[j].col(idx[static_cast<std::size_t>(j)]).array();
        left = books[k].array().colwise() * r.array();       // d x m_k
        z.noalias() = left.transpose() * books[l];            // m_k x m_l: p^H (others (.) b_a (.) b_c)
        if (!unit) {  // |others (.) b_a (.) b_c|^2 = sum_r |others (.) b_a|_r^2 |b_c|_r^2
          left_abs2 = left.cwiseAbs2();
          left_abs2.array().colwise() /= p_abs2.array();
          norms.noalias() = left_abs2.transpose() * books[l].cwiseAbs2();
        }
        Index best_a = idx[static_cast<std::size_t>(k)], best_c = idx[static_cast<std::size_t>(l)];
        double best = similarity;
        for (Index a = 0; a < z.rows(); ++a)
          for (Index c = 0; c < z.cols(); ++c) {
            const double dot = acceptance == Acceptance::Real ? static_cast<double>(z(a, c).real())
                                                              : std::sqrt(static_cast<double>(std::norm(z(a, c))));
            const double sim = dot / (p_norm * (unit ? sqrt_d : std::sqrt(static_cast<double>(norms(a, c)))));
            if (sim > best + 1e-9) {
              std::vector<Index> cand = idx;
              cand[static_cast<std::size_t>(k)] = a, cand[static_cast<std::size_t>(l)] = c;
              if (admissible && !admissible(cand)) continue;
              best = sim, best_a = a, best_c = c;
            }
          }
        if (best > similarity + 1e-9) {
          for (const auto& [f, to] : {std::pair<Index, Index>{k, best_a}, std::pair<Index, Index>{l, best_c}}) {
            if (idx[static_cast<std::size_t>(f)] == to) continue;
            for (Index a = 0; a < n; ++a)  // every pair without factor f depends on it
              for (Index b = a + 1; b < n; ++b)
                if (a != f && b != f) fresh[static_cast<std::size_t>(a * n + b)] = 0;
          }
          idx[static_cast<std::size_t>(k)] = best_a, idx[static_cast<std::size_t>(l)] = best_c;
          similarity = best;
          moved = true;
        }
      }
    if (!moved) break;
  }
  return similarity;
}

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
  const auto start = Clock::now();
  const bool timed = std::isfinite(config.deadline);
  const Clock::time_point deadline =
      timed ? start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.deadline)) : start;
  Engine<T> engine(books, p, config, config.parallel);
  if (config.trace) engine.keep_real_cosines(true);
  Rng rng(config.seed);
  const Index n = books.count();
  FactorizeResult best;
  best.similarity = -2.0;
  Index total_inits = 0, total_iterations = 0, rounds = 0;
  bool timed_out = false, out_of_budget = false, accepted = false, first_accepted = false;
  std::map<std::vector<Index>, double> pool;  // distinct admissible decodings, for polish_candidates
  // Thresholds are computed from the start value, not by repeated subtraction, so 0.99 - 3 * 0.01 is 0.96.
  // The floor itself is the last level tried, even when it is not a whole number of steps below the start.
  double previous = 2.0;
  for (Index level = 0; !accepted && !timed_out && !out_of_budget; ++level) {
    double theta = config.threshold - static_cast<double>(level) * config.threshold_step;
    if (theta < config.threshold_floor - 1e-12) {
      if (previous <= config.threshold_floor + 1e-12) break;
      theta = config.threshold_floor;
    }
    previous = theta;
    best.threshold = theta;
    if (level > 0 && best.similarity >= theta) {  // the best seen clears the relaxed threshold
      best.converged = true;
      best.reason = "accepted the best configuration seen (similarity " + show_short(best.similarity) +
                    ") at the relaxed threshold " + show_short(theta);
      accepted = true;
      break;
    }
    // Rounds of up to `parallel` initializations, max_inits of them at this threshold.
    for (Index left = config.max_inits; left > 0 && !accepted && !timed_out;) {
      Index w = std::min(left, config.parallel);
      if (config.budget - total_inits < w) w = config.budget - total_inits;
      if (w <= 0) {
        out_of_budget = true;
        break;
      }
      engine.set_width(w);
      for (Index j = 0; j < w; ++j) {
        const bool first = total_inits + j == 0;
        engine.init(j, current, first ? std::vector<char>(static_cast<std::size_t>(n), 0)
                                      : draw_subset(n, config.randomize_probability, rng), rng);
      }
      auto traces = config.trace ? trace_buffers(books, config, w) : std::vector<std::vector<Eigen::MatrixXd>>{};
      const Index round = rounds;
      Index traced = -1;
      const auto on_done = [&](Index pos, Index j, Index) {
        const auto idx = engine.decode(pos);
        if (admissible && !admissible(idx)) return false;  // as if it had missed the threshold
        const auto [sr, sm] = engine.product_similarity(idx);
        const double s = config.acceptance == Acceptance::Real ? sr : sm;
        if (s > best.similarity) {
          best.indices = idx;
          best.similarity = s;
          best.similarity_real = sr;
          best.similarity_magnitude = sm;
          best.factor_similarities = engine.factor_similarities(pos, idx);
          traced = j;  // its trace is copied when the round ends (complete then)
        }
        if (round == 0 && j == 0 && s >= theta) first_accepted = true;
        if (config.polish_candidates > 1) pool.emplace(idx, s);
        return s >= theta;
      };
      std::vector<Index> iters;
      total_iterations += run_round(engine, config, true, timed ? &deadline : nullptr,
                                    config.trace ? &traces : nullptr, on_done, timed_out, &iters);
      if (config.trace && traced >= 0) best.trace = traces[static_cast<std::size_t>(traced)];
      if (round == 0) best.first_init_iterations = iters[0];
      total_inits += w;
      left -= w;
      ++rounds;
      if (best.similarity >= theta) {
        accepted = true;
        best.converged = true;
        best.first_round = round == 0;
        best.reason = "accepted in round " + show(rounds) + " (initializations " + show(total_inits - w + 1) + ".." +
                      show(total_inits) + ") at threshold " + show_short(theta);
      }
    }
  }
  const std::vector<Index> best_decoded = best.indices;
  if (config.polish && !best.indices.empty() && n >= 2) {  // pair ascent of the returned configuration
    const double before = best.similarity;
    best.similarity = polish_pairs<T>(books, p, best.indices, config.acceptance, admissible, best.similarity);
    if (config.polish_candidates > 1) {  // and of the next-best decodings not within one pair move of it
      std::vector<std::pair<double, std::vector<Index>>> ranked;
      for (const auto& [idx, s] : pool) ranked.emplace_back(s, idx);
      std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      Index tried = 1;
      for (auto& [s, idx] : ranked) {
        if (tried >= config.polish_candidates) break;
        Index differ = 0;  // a decoding within one pair move of the best is in the best's own ascent
        for (Index k = 0; k < n; ++k) differ += idx[static_cast<std::size_t>(k)] != best_decoded[static_cast<std::size_t>(k)];
        if (differ <= 2) continue;
        ++tried;
        const double after = polish_pairs<T>(books, p, idx, config.acceptance, admissible, s);
        if (after > best.similarity + 1e-9) best.indices = idx, best.similarity = after;
      }
    }
    const auto [sr, sm] = engine.product_similarity(best.indices);
    best.similarity = config.acceptance == Acceptance::Real ? sr : sm;
    best.similarity_real = sr;
    best.similarity_magnitude = sm;
    if (best.similarity > before + 1e-9) best.polished = true;
    if (!best.converged && best.similarity >= best.threshold) {
      best.converged = true;
      best.reason = "accepted after the pair ascent raised the best configuration's similarity to " + show_short(best.similarity);
    }
  }
  best.inits = total_inits;
  best.iterations = total_iterations;
  best.rounds = rounds;
  best.first_init = best.converged && first_accepted;  // the first initialization itself cleared the first threshold
  const std::string why = timed_out ? "the deadline of " + show_short(config.deadline) + " s passed after " + show(total_inits) + " initializations"
                        : out_of_budget ? "the budget of " + show(config.budget) + " initializations is spent"
                                        : "no configuration reached the threshold floor " + show_short(config.threshold_floor) + " in " +
                                              show(total_inits) + " initializations";
  if (best.indices.empty()) {
    best.similarity = 0.0;
    best.reason = (timed_out || out_of_budget ? why + "; " : "") + "no admissible configuration was decoded in " +
                  show(total_inits) + " initializations";
  } else if (!best.converged) {
    best.reason = why + "; returning the best seen (similarity " + show(best.similarity) + ")";
  }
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
    check_target<T>(books, targets.col(i), "targets[" + show(i) + "]");  // row i in Python
    if (!current.empty()) books.check_indices(current[static_cast<std::size_t>(i)], "current");
  }
  std::vector<FactorizeResult> out(static_cast<std::size_t>(targets.cols()));
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(targets.cols()));
  std::atomic<Index> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;  // the first exception of any worker, rethrown here after all have joined
  std::mutex error_lock;
  auto work = [&] {
    for (Index i; !failed && (i = next++) < targets.cols();) {
      try {
        poll_interrupt();
        FactorizeConfig c = config;
        c.seed = config.seed + static_cast<std::uint64_t>(i);
        out[static_cast<std::size_t>(i)] = factorize<T>(books, Vector<T>(targets.col(i)), c,
                                                        current.empty() ? std::vector<Index>{} : current[static_cast<std::size_t>(i)]);
      } catch (...) {
        const std::lock_guard<std::mutex> hold(error_lock);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

template <class T>
std::vector<FactorizeResult> factorize_solutions(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& target,
                                                 Index inits, const FactorizeConfig& config,
                                                 const std::vector<Index>& current) {
  check_config(config);
  require_count(inits, kMaxInits, "inits");
  check_target(books, target, "p");
  if (!current.empty()) books.check_indices(current, "current");
  const Vector<T> p = well_scaled<T>(target);
  if (config.method == Method::Exhaustive) fail("method", "is 'exhaustive'; solutions come from restarts of an iterative method");
  Engine<T> engine(books, p, config, config.parallel);
  Rng rng(config.seed);
  const Index n = books.count();
  std::map<std::vector<Index>, FactorizeResult> found;
  bool timed_out = false;
  for (Index done = 0; done < inits;) {
    const Index w = std::min(config.parallel, inits - done);
    engine.set_width(w);
    for (Index j = 0; j < w; ++j)
      engine.init(j, current, done + j == 0 ? std::vector<char>(static_cast<std::size_t>(n), 0)
                                            : draw_subset(n, config.randomize_probability, rng), rng);
    const auto on_done = [&](Index pos, Index j, Index iters) {
      const auto idx = engine.decode(pos);
      const auto [sr, sm] = engine.product_similarity(idx);
      const double s = config.acceptance == Acceptance::Real ? sr : sm;
      if (s < config.threshold || found.count(idx)) return false;
      FactorizeResult r;
      r.indices = idx;
      r.similarity = s;
      r.similarity_real = sr;
      r.similarity_magnitude = sm;
      r.threshold = config.threshold;
      r.inits = done + j + 1;
      r.iterations = iters;
      r.converged = true;
      r.first_init = done + j == 0;
      r.factor_similarities = engine.factor_similarities(pos, idx);
      r.reason = "found on initialization " + show(done + j + 1);
      found.emplace(idx, std::move(r));
      return true;
    };
    run_round(engine, config, false, nullptr, nullptr, on_done, timed_out);
    done += w;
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

namespace {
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
  Engine<T> engine(books, p, config, 1);
  const auto [sr, sm] = engine.product_similarity(r.indices);
  r.similarity = config.acceptance == Acceptance::Real ? sr : sm;
  r.similarity_real = sr;
  r.similarity_magnitude = sm;
  r.converged = r.similarity >= config.threshold_floor;
  r.first_init = r.first_round = r.converged;
  r.reason = "the best of all " + show(books.configurations()) + " configurations (exhaustive search)";
  return r;
}
}  // namespace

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
