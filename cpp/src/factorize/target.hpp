// A target hypervector p, as every factorizer entry point takes it: checked, brought to a safe scale,
// and compared with the product of a configuration's entries (internal).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize_config.hpp"
#include "cmlarm/factorize_result.hpp"

namespace cmlarm {

/// Throws unless p has the codebooks' dimension and finite, non-zero elements.
template <class T>
void check_target(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const std::string& name);

/// p itself, or p divided by its RMS modulus when that is below 1e-12 or above 1e12: the similarities do not
/// depend on the scale, but float sums of squares would under- or overflow (p * 1e-30 gave similarity inf).
template <class T>
Vector<T> well_scaled(const Eigen::Ref<const Vector<T>>& p);

/// The similarity of the product of a configuration's entries with p, by both measures.
struct Similarity {
  double real = 0.0;       ///< Re(p^H q) / (|p| |q|)
  double magnitude = 0.0;  ///< |p^H q| / (|p| |q|)
  double by(Acceptance acceptance) const { return acceptance == Acceptance::Real ? real : magnitude; }
};

/// The similarity of books.product(indices) with p, whose norm is p_norm.
template <class T>
Similarity product_similarity(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, double p_norm,
                              const std::vector<Index>& indices);

/// Sets r's similarity (by `acceptance`), similarity_real and similarity_magnitude from s.
void set_similarity(FactorizeResult& r, const Similarity& s, Acceptance acceptance);

}  // namespace cmlarm
