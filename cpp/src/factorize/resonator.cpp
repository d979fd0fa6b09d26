// The resonator network (paper Eq. 16): x_k <- f( B_k B_k^H u ), f = elementwise x/|x|, with the cleanup
// through the adjoint (as printed) or a (ridge-regularized) least-squares projection (Projection::Pinv).
#include "factorize/engine.hpp"
#include "factorize/method.hpp"

namespace cmlarm {

namespace {

template <class T>
class Resonator final : public IterativeMethod<T> {
 public:
  using typename IterativeMethod<T>::Columns;
  using typename IterativeMethod<T>::Column;

  Resonator(const Codebooks<T>& books, const FactorizeConfig& c, Index K) : books_(books), c_(c) {
    if (c_.projection == Projection::Pinv) projection_ = books.projection(c_.ridge);
    coef_.resize(books.max_size(), K);
    coef2_.resize(books.max_size(), K);
  }

  void superposition(Index k, Column out) const override {
    out = normalize<T>(Matrix<T>(books_[k].rowwise().sum())).col(0);
  }

  void update(Index k, const Columns& u, Columns out, Engine<T>& engine) override {
    const Matrix<T>& b = books_[k];
    const Index m = b.cols(), w = u.cols();
    auto coef = coef_.topLeftCorner(m, w);
    if (!projection_) {
      coef.noalias() = b.adjoint() * u;  // B B^H U
      if (c_.decode_unbound) engine.store_cosines(k, coef, u, books_.unit_modulus());
    } else {
      coef.noalias() = projection_->coefficients_transposed[static_cast<std::size_t>(k)].transpose() * u;  // B B^+ U
      if (c_.decode_unbound) {
        auto h = coef2_.topLeftCorner(m, w);
        h.noalias() = projection_->gram[static_cast<std::size_t>(k)] * coef;  // = B^H U
        engine.store_cosines(k, h, u, books_.unit_modulus());
      }
    }
    out.noalias() = b * coef;
    normalize_in_place<T>(out);  // f of Eq. 16
  }

  /// With decode_unbound the decoding reads |b^H u|, the product the cleanup computes anyway.
  bool cosines_from_update() const override { return c_.decode_unbound; }

  bool checks_at(Index it) const override {
    return c_.readout_every_iteration || it % c_.check_every == 0 || it == c_.max_iterations;
  }

  /// Read out every iteration: settled when the decoding has not changed in check_every iterations;
  /// otherwise when it did not change between two checks check_every apart.
  bool settled(const Engine<T>&, Index, Index unchanged_for, bool changed) const override {
    return c_.readout_every_iteration ? unchanged_for >= c_.check_every : !changed;
  }

 private:
  const Codebooks<T>& books_;
  const FactorizeConfig& c_;
  std::shared_ptr<const ProjectionMatrices<T>> projection_;  // with Projection::Pinv
  Matrix<T> coef_, coef2_;                                   // scratch
};

}  // namespace

template <class T>
std::unique_ptr<IterativeMethod<T>> make_resonator(const Codebooks<T>& books, const FactorizeConfig& config, Index K) {
  return std::make_unique<Resonator<T>>(books, config, K);
}

template std::unique_ptr<IterativeMethod<c64>> make_resonator<c64>(const Codebooks<c64>&, const FactorizeConfig&, Index);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template std::unique_ptr<IterativeMethod<c128>> make_resonator<c128>(const Codebooks<c128>&, const FactorizeConfig&, Index);
#endif

}  // namespace cmlarm
