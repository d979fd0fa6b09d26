// The factorization engine (internal): a block of K estimates per factor advanced together (column j of
// X_k is factor k's estimate in the j-th initialization of a round), so that every codebook product is
// one matrix-matrix product (m_k x d)(d x w) through Eigen's GEMM. A round uses the first w <= K
// columns. The method-specific step is an IterativeMethod; the engine owns the estimates, their
// restarts, the decoding and the similarities. Allocation-free per iteration once constructed.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize_config.hpp"
#include "factorize/method.hpp"
#include "factorize/target.hpp"

namespace cmlarm {

template <class T>
class Engine {
 public:
  Engine(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const FactorizeConfig& c, Index K);

  const FactorizeConfig& config() const { return c_; }
  const Codebooks<T>& books() const { return books_; }
  const IterativeMethod<T>& method() const { return *method_; }
  Index width() const { return w_; }
  void set_width(Index w) { w_ = std::clamp<Index>(w, 1, K_); }
  /// Exchanges the estimates of columns a and b (to keep the running columns first).
  void swap_columns(Index a, Index b);

  /// Starts a round of w initializations, numbered first.. of the call: the first of the call from the
  /// superposition (or `current`), the others with a random subset of the factors re-drawn.
  void start(Index w, Index first, const std::vector<Index>& current, Rng& rng);
  /// Column j's estimates for an initialization: superposition / current entry, or random phasors where drawn.
  void init(Index j, const std::vector<Index>& current, const std::vector<char>& randomize, Rng& rng);
  /// Before iteration it (1-based) of the round.
  void start_iteration(Index it) { method_->start_iteration(it); }
  /// One iteration of every column: sequential (each factor sees the others' newest estimates) or synchronous.
  void iterate();

  /// After an iteration: the cosines that a check (`check`) and a trace (`trace`) read.
  void refresh_cosines(bool check, bool trace);
  /// |b^H x| / (|b| |x|) of every factor's estimates with its entries, for the decoding (one GEMM per factor);
  /// with decoding = false only the real parts kept for traces.
  void compute_cosines(bool decoding = true);
  void keep_real_cosines(bool on);
  /// Real cosines of factor k (m_k x w), valid after compute_cosines with keep_real_cosines(true).
  const Eigen::MatrixXd& real_cosines(Index k) const { return real_[static_cast<std::size_t>(k)]; }
  /// cos_[k] = |coef| / (|b| |v|) column by column: the cosines of the vectors v whose products coef = B^H v are.
  /// With unit_norm_v every column of v is known to have the norm of p (v = p (.) unit phasors).
  template <class C, class V>
  void store_cosines(Index k, const C& coef, const V& v, bool unit_norm_v = false);
  /// Does every factor's best |cosine| in column j reach `level`?
  bool cosines_reach(Index j, double level) const;

  /// Column j's decoded indices: the largest |cosine| per codebook (after compute_cosines).
  std::vector<Index> decode(Index j) const;
  /// |b^H x| / (|b| |x|) of column j's estimate of each factor with its decoded entry (O(n d): only the entries
  /// idx, from the estimates themselves, also when the decoding came from the unbound vectors).
  std::vector<double> factor_similarities(Index j, const std::vector<Index>& idx) const;
  /// Real and magnitude similarity of the product of the entries with p.
  Similarity product_similarity(const std::vector<Index>& idx) const {
    return cmlarm::product_similarity<T>(books_, p_, p_norm_, idx);
  }

 private:
  /// U = p (.) prod_{j != k} conj(X_j), for the round's columns, into the scratch block u_.
  void unbind_others(Index k);

  const Codebooks<T>& books_;
  const Eigen::Ref<const Vector<T>> p_;
  const FactorizeConfig& c_;
  Index n_, K_, w_;
  std::unique_ptr<IterativeMethod<T>> method_;
  std::vector<Matrix<T>> x_, next_;
  std::vector<Eigen::MatrixXd> cos_, real_;
  Matrix<T> u_, coef_;  // scratch
  Matrix<T> superposition_;
  bool trace_real_ = false;
  double p_norm_ = 1.0;
};

template <class T>
template <class C, class V>
void Engine<T>::store_cosines(Index k, const C& coef, const V& v, bool unit_norm_v) {
  auto cs = cos_[static_cast<std::size_t>(k)].leftCols(w_);
  cs = coef.cwiseAbs2().template cast<double>().cwiseSqrt();
  for (Index j = 0; j < w_; ++j) {
    const double vn = unit_norm_v ? p_norm_ : static_cast<double>(v.col(j).norm());
    cs.col(j).array() /= books_.norms(k).array() * (vn > 0 ? vn : 1.0);
  }
}

}  // namespace cmlarm
