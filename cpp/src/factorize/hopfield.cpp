// The modern Hopfield network (paper Eq. 19): x_k <- B_k softmax( beta * sim(B_k, u) ), beta annealed
// from beta_start to beta over the first anneal_iterations of every initialization.
#include <algorithm>

#include "factorize/engine.hpp"
#include "factorize/method.hpp"

namespace cmlarm {

namespace {

template <class T>
class Hopfield final : public IterativeMethod<T> {
 public:
  using typename IterativeMethod<T>::Columns;
  using typename IterativeMethod<T>::Column;

  Hopfield(const Codebooks<T>& books, const FactorizeConfig& c, Index K) : books_(books), c_(c) {
    coef_.resize(books.max_size(), K);
    weights_.resize(books.max_size(), K);
  }

  /// Uniform softmax weights.
  void superposition(Index k, Column out) const override { out = books_[k].rowwise().mean(); }

  /// beta at iteration it (1-based) of an initialization: beta_start rising linearly to beta over the
  /// first anneal_iterations.
  void start_iteration(Index it) override {
    const double ramp = c_.anneal_iterations > 0 ? std::min(1.0, static_cast<double>(it - 1) / static_cast<double>(c_.anneal_iterations)) : 1.0;
    beta_now_ = c_.beta_start + (c_.beta - c_.beta_start) * ramp;
  }

  void update(Index k, const Columns& u, Columns out, Engine<T>&) override {
    const Matrix<T>& b = books_[k];
    const Index m = b.cols(), w = u.cols();
    auto coef = coef_.topLeftCorner(m, w);
    coef.noalias() = b.adjoint() * u;
    auto wts = weights_.topLeftCorner(m, w);
    for (Index j = 0; j < w; ++j) {
      const double un = static_cast<double>(u.col(j).norm());
      auto s = wts.col(j);
      s = coef.col(j).real().template cast<double>().cwiseQuotient(books_.norms(k));
      if (un > 0) s /= un;
      s = (beta_now_ * (s.array() - s.maxCoeff())).exp().matrix();
      s /= s.sum();
    }
    out.noalias() = b * wts.template cast<T>();
  }

  bool cosines_from_update() const override { return false; }
  bool checks_at(Index) const override { return true; }
  /// Converged when every factor's best |cosine| reaches hopfield_converged.
  bool settled(const Engine<T>& engine, Index pos, Index, bool) const override {
    return engine.cosines_reach(pos, c_.hopfield_converged);
  }

 private:
  const Codebooks<T>& books_;
  const FactorizeConfig& c_;
  double beta_now_ = 0;
  Matrix<T> coef_;           // scratch
  Eigen::MatrixXd weights_;  // scratch
};

}  // namespace

template <class T>
std::unique_ptr<IterativeMethod<T>> make_hopfield(const Codebooks<T>& books, const FactorizeConfig& config, Index K) {
  return std::make_unique<Hopfield<T>>(books, config, K);
}

template std::unique_ptr<IterativeMethod<c64>> make_hopfield<c64>(const Codebooks<c64>&, const FactorizeConfig&, Index);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template std::unique_ptr<IterativeMethod<c128>> make_hopfield<c128>(const Codebooks<c128>&, const FactorizeConfig&, Index);
#endif

}  // namespace cmlarm
