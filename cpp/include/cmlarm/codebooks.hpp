// Codebooks: the n matrices B_1..B_n (d x m_k each, the node states of the segment CMLs) that a
// factorizer decodes a product hypervector into, with what every factorization of them reuses: the
// column norms, the Gram matrices, and the (ridge-regularized) least-squares projections onto their spans.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

/// The matrices of a least-squares projection onto the span of each codebook, for the resonator's
/// Projection::Pinv: B (B^H B + lambda I)^-1 B^H u, or B B^+ u for lambda = 0.
template <class T>
struct ProjectionMatrices {
  /// Per codebook k, the coefficient map transposed (d x m_k): (B^+)^T, or ((G + lambda I)^-1 B^H)^T
  /// with G = B^H B, so that its product with u runs as m_k dot products of length d.
  std::vector<Matrix<T>> coefficients_transposed;
  /// Per codebook k, the matrix (m_k x m_k) that takes the coefficients back to B^H u: G, or G + lambda I.
  std::vector<Matrix<T>> gram;
};

/// n codebooks of possibly different sizes, all of dimension d (no padding). Immutable once built;
/// copies share the cache of ridge projections.
template <class T>
class Codebooks {
 public:
  explicit Codebooks(std::vector<Matrix<T>> books);
  Index dim() const { return books_.front().rows(); }
  Index count() const { return static_cast<Index>(books_.size()); }
  Index size(Index k) const { return books_[static_cast<std::size_t>(k)].cols(); }
  /// The largest size, max_k m_k.
  Index max_size() const { return max_size_; }
  const Matrix<T>& operator[](Index k) const { return books_[static_cast<std::size_t>(k)]; }
  const std::vector<Matrix<T>>& books() const { return books_; }
  /// (B_k^+)^T (d x m_k), for the resonator's Projection::Pinv with no ridge (computed on first use).
  /// Stored transposed so that B^+ u runs as m_k dot products of length d.
  const Matrix<T>& pinv_transposed(Index k) const { return projection(0)->coefficients_transposed[static_cast<std::size_t>(k)]; }
  /// The Gram matrix B_k^H B_k (m_k x m_k): B^H u = (B^H B) (B^+ u) for any u, so the resonator decodes
  /// from its cleanup's coefficients without a further product with the codebook.
  const Matrix<T>& gram(Index k) const { return grams_[static_cast<std::size_t>(k)]; }
  /// The projection with ridge factor `ridge` >= 0: lambda = ridge times the mean of diag(B_k^H B_k)
  /// (FactorizeConfig::ridge). They depend only on the codebooks and the ridge, so they are computed
  /// once: at construction for the default ridge, on first use for 0 (the pseudo-inverse: an SVD per
  /// codebook, which a ridge needs not; kept) and for any other (cached, thread-safely, for the last few values).
  std::shared_ptr<const ProjectionMatrices<T>> projection(double ridge) const;
  /// Column norms of codebook k.
  const Eigen::VectorXd& norms(Index k) const { return norms_[static_cast<std::size_t>(k)]; }
  /// Is every entry of every codebook a unit phasor (|b_ij| = 1 within 1e-4)? Then every product has norm sqrt(d).
  bool unit_modulus() const { return unit_modulus_; }
  /// The product of one entry per codebook (Eq. 17).
  Vector<T> product(const std::vector<Index>& indices) const;
  /// Number of configurations, prod m_k (as a double: it can be large).
  double configurations() const;
  void check_indices(const std::vector<Index>& indices, const std::string& name) const;

 private:
  /// Ridge projections of values other than 0 and the default, filled on first use.
  struct RidgeCache {
    std::mutex lock;
    std::shared_ptr<const ProjectionMatrices<T>> pinv;  // ridge 0, on first use
    std::map<double, std::shared_ptr<const ProjectionMatrices<T>>> by_ridge;
    std::vector<double> order;  // insertion order, for evicting the oldest
  };
  void check_entries(Index k) const;
  std::shared_ptr<const ProjectionMatrices<T>> ridge_projection(double ridge) const;

  std::vector<Matrix<T>> books_;
  std::vector<Matrix<T>> grams_;  // B_k^H B_k
  std::shared_ptr<const ProjectionMatrices<T>> default_ridge_;
  double default_ridge_value_ = 0;
  Index max_size_ = 0;
  std::shared_ptr<RidgeCache> cache_;
  std::vector<Eigen::VectorXd> norms_;
  bool unit_modulus_ = true;
};

}  // namespace cmlarm
