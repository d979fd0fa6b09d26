#include "cmlarm/codebooks.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "cmlarm/factorize_config.hpp"

namespace cmlarm {

namespace {

/// How many ridge values besides 0 and the default a Codebooks keeps projections for.
constexpr std::size_t kRidgeCacheSize = 8;

/// The pseudo-inverse projection: (B^+)^T and B^H B per codebook.
template <class T>
std::shared_ptr<const ProjectionMatrices<T>> pinv_projection(const std::vector<Matrix<T>>& books,
                                                             const std::vector<Matrix<T>>& grams) {
  auto m = std::make_shared<ProjectionMatrices<T>>();
  for (const Matrix<T>& b : books) m->coefficients_transposed.push_back(pseudo_inverse<T>(b).transpose());
  m->gram = grams;
  return m;
}

/// The ridge projection of factor `ridge` > 0, from the Gram matrices: per codebook,
/// ((G + lambda I)^-1 B^H)^T (one GEMM) and G + lambda I, lambda = ridge * mean(diag G).
template <class T>
std::shared_ptr<const ProjectionMatrices<T>> ridge_matrices(const std::vector<Matrix<T>>& books,
                                                            const std::vector<Matrix<T>>& grams, double ridge) {
  auto m = std::make_shared<ProjectionMatrices<T>>();
  for (std::size_t k = 0; k < books.size(); ++k) {
    Matrix<T> g = grams[k];
    g.diagonal().array() += static_cast<RealOf<T>>(ridge) * g.diagonal().real().mean();
    const Matrix<T> g_inv = g.ldlt().solve(Matrix<T>::Identity(g.rows(), g.cols()));
    m->coefficients_transposed.push_back(books[k].conjugate() * g_inv.transpose());
    m->gram.push_back(std::move(g));
  }
  return m;
}

}  // namespace

template <class T>
Codebooks<T>::Codebooks(std::vector<Matrix<T>> books) : books_(std::move(books)), cache_(std::make_shared<RidgeCache>()) {
  if (books_.empty()) fail("codebooks", "is empty; need at least one codebook");
  for (Index k = 0; k < count(); ++k) {
    check_entries(k);
    const Matrix<T>& b = books_[static_cast<std::size_t>(k)];
    max_size_ = std::max(max_size_, b.cols());
    norms_.push_back(b.colwise().norm().transpose().template cast<double>());
    unit_modulus_ = unit_modulus_ && ((b.cwiseAbs().array() - RealOf<T>(1)).abs() < RealOf<T>(1e-4)).all();
  }
  for (const Matrix<T>& b : books_) grams_.push_back(b.adjoint() * b);
  default_ridge_value_ = FactorizeConfig{}.ridge;
  if (default_ridge_value_ > 0) default_ridge_ = ridge_matrices<T>(books_, grams_, default_ridge_value_);
}

template <class T>
void Codebooks<T>::check_entries(Index k) const {
  const Matrix<T>& b = books_[static_cast<std::size_t>(k)];
  const std::string name = "codebooks[" + show(k) + "]";
  require_nonempty(b, name);
  require_finite(b, name);
  if (b.rows() != books_.front().rows())
    fail(name, "has dimension " + show(b.rows()) + " but codebooks[0] has " + show(books_.front().rows()));
  for (Index j = 0; j < b.cols(); ++j) {
    if (b.col(j).norm() == RealOf<T>(0)) fail(name, "entry " + show(j) + " is the zero vector");
    // products of entries multiply their scales: keep them where float sums neither over- nor underflow
    const double rms = std::sqrt(b.col(j).template cast<std::complex<double>>().squaredNorm() / static_cast<double>(b.rows()));
    if (!(rms >= 1e-6 && rms <= 1e6))
      fail(name, "entry " + show(j) + " has RMS modulus " + show(rms) + "; entries must be within 1e-6..1e6 "
                 "(codebooks hold phasor-like vectors)");
  }
}

template <class T>
std::shared_ptr<const ProjectionMatrices<T>> Codebooks<T>::projection(double ridge) const {
  if (!(std::isfinite(ridge) && ridge >= 0)) fail("ridge", "is " + show(ridge) + "; must be finite and >= 0");
  if (ridge == 0) {  // the pseudo-inverse (an SVD per codebook): on first use, once
    const std::lock_guard<std::mutex> hold(cache_->lock);
    if (!cache_->pinv) cache_->pinv = pinv_projection<T>(books_, grams_);
    return cache_->pinv;
  }
  if (ridge == default_ridge_value_) return default_ridge_;
  return ridge_projection(ridge);
}

template <class T>
std::shared_ptr<const ProjectionMatrices<T>> Codebooks<T>::ridge_projection(double ridge) const {
  const std::lock_guard<std::mutex> hold(cache_->lock);
  auto found = cache_->by_ridge.find(ridge);
  if (found != cache_->by_ridge.end()) return found->second;
  if (cache_->order.size() >= kRidgeCacheSize) {  // forget the oldest (its users keep their own pointer)
    cache_->by_ridge.erase(cache_->order.front());
    cache_->order.erase(cache_->order.begin());
  }
  auto m = ridge_matrices<T>(books_, grams_, ridge);
  cache_->by_ridge.emplace(ridge, m);
  cache_->order.push_back(ridge);
  return m;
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

template class Codebooks<c64>;
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template class Codebooks<c128>;
#endif

}  // namespace cmlarm
