#include "factorize/engine.hpp"

#include <algorithm>

namespace cmlarm {

namespace {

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
Engine<T>::Engine(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const FactorizeConfig& c, Index K)
    : books_(books), p_(p), c_(c), n_(books.count()), K_(K), w_(K), method_(make_method<T>(books, c, K)),
      x_(static_cast<std::size_t>(n_)), next_(static_cast<std::size_t>(n_)), cos_(static_cast<std::size_t>(n_)) {
  const Index d = books.dim();
  for (Index k = 0; k < n_; ++k) {
    x_[static_cast<std::size_t>(k)].resize(d, K);
    if (c_.order == Order::Synchronous) next_[static_cast<std::size_t>(k)].resize(d, K);
    cos_[static_cast<std::size_t>(k)].resize(books.size(k), K);
  }
  u_.resize(d, K);
  coef_.resize(books.max_size(), K);
  p_norm_ = static_cast<double>(p_.norm());
  superposition_.resize(d, n_);  // the first initialization of each factor
  for (Index k = 0; k < n_; ++k) method_->superposition(k, superposition_.col(k));
}

template <class T>
void Engine<T>::swap_columns(Index a, Index b) {
  if (a == b) return;
  for (auto& x : x_) x.col(a).swap(x.col(b));
}

template <class T>
void Engine<T>::start(Index w, Index first, const std::vector<Index>& current, Rng& rng) {
  set_width(w);
  for (Index j = 0; j < w; ++j)
    init(j, current, first + j == 0 ? std::vector<char>(static_cast<std::size_t>(n_), 0)
                                    : draw_subset(n_, c_.randomize_probability, rng), rng);
}

template <class T>
void Engine<T>::init(Index j, const std::vector<Index>& current, const std::vector<char>& randomize, Rng& rng) {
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

template <class T>
void Engine<T>::iterate() {
  for (Index k = 0; k < n_; ++k) {
    auto& out = c_.order == Order::Sequential ? x_[static_cast<std::size_t>(k)] : next_[static_cast<std::size_t>(k)];
    unbind_others(k);
    method_->update(k, u_.leftCols(w_), out.leftCols(w_), *this);
  }
  if (c_.order == Order::Synchronous) std::swap(x_, next_);
}

template <class T>
void Engine<T>::unbind_others(Index k) {
  auto u = u_.leftCols(w_);
  u.colwise() = p_;
  for (Index j = 0; j < n_; ++j)
    if (j != k) u.array() *= x_[static_cast<std::size_t>(j)].leftCols(w_).array().conjugate();
}

template <class T>
void Engine<T>::refresh_cosines(bool check, bool trace) {
  if (method_->cosines_from_update()) {
    if (trace) compute_cosines(false);
  } else if (trace || check) {
    compute_cosines();
  }
}

template <class T>
void Engine<T>::compute_cosines(bool decoding) {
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

template <class T>
void Engine<T>::keep_real_cosines(bool on) {
  trace_real_ = on;
  real_.assign(static_cast<std::size_t>(n_), {});
}

template <class T>
bool Engine<T>::cosines_reach(Index j, double level) const {
  for (Index k = 0; k < n_; ++k)
    if (cos_[static_cast<std::size_t>(k)].col(j).maxCoeff() < level) return false;
  return true;
}

template <class T>
std::vector<Index> Engine<T>::decode(Index j) const {
  std::vector<Index> idx(static_cast<std::size_t>(n_));
  for (Index k = 0; k < n_; ++k) cos_[static_cast<std::size_t>(k)].col(j).maxCoeff(&idx[static_cast<std::size_t>(k)]);
  return idx;
}

template <class T>
std::vector<double> Engine<T>::factor_similarities(Index j, const std::vector<Index>& idx) const {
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

template class Engine<c64>;
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template class Engine<c128>;
#endif

}  // namespace cmlarm
