// Phasor hypervectors and their algebra (paper Sec. II.B).
//
// A hypervector is a column of d complex numbers; a set of hypervectors is a d x n matrix whose
// columns are the vectors (Eigen's column-major layout, so that numpy's C-ordered (n, d) array is the
// same memory). complex64 (std::complex<float>) is the default scalar; complex128 is available for
// every function through the template parameter.
//
//   bind(a, b)      = a (.) b                elementwise product (key-value pairing)
//   unbind(p, a)    = p (.) conj(a)          recovers b from p = a (.) b, for unit-modulus a
//   bundle(M)       = sum of the columns     superposition (Eq. 5)
//   normalize(a)    = a / |a| elementwise    a zero element becomes 1 (phase 0), never NaN
//   similarity(a,b) = Re(a^H b) / d          1 for equal phasor vectors, ~0 for random ones
//   similarity_magnitude(a,b) = |a^H b| / d  invariant to a global phase (and to sign)
//   cleanup(q, M, theta)                     Eq. 6: the most similar column of M, if above theta
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>

#include "cmlarm/check.hpp"

// CMLARM_COMPLEX128: 1 (the default) instantiates the CMLs, codebooks and factorizers for complex128 as well
// as complex64; 0 (CMake's -DCMLARM_COMPLEX128=OFF, which the Python module's build sets: Python's Cml,
// Codebooks and factorizers are complex64) leaves those out and halves their compile time. The array
// functions (random_phasors, the encoder, bind, similarity, ...) take both scalars either way.
#ifndef CMLARM_COMPLEX128
#define CMLARM_COMPLEX128 1
#endif

namespace cmlarm {

using Index = Eigen::Index;
using c64 = std::complex<float>;
using c128 = std::complex<double>;
template <class T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <class T>
using RealOf = typename T::value_type;

/// The library's pseudo-random generator: xoshiro256** (Blackman and Vigna, 2018), its 256-bit
/// state filled from the seed by SplitMix64. Only integer arithmetic is used, so a seed gives the
/// same sequence on every machine and compiler. uniform() takes the top 53 bits of a draw,
/// uniform() = (next() >> 11) * 2^-53, a double in [0, 1) that is also exact everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0);
  std::uint64_t next();
  /// A double in [0, 1), exact and portable.
  double uniform();
  /// An integer uniform in [0, n), by rejection (no modulo bias). n must be >= 1.
  std::uint64_t below(std::uint64_t n);

 private:
  std::uint64_t s_[4];
};

/// d x n matrix of random phasors exp(j 2 pi U), U drawn column by column from Rng(seed).
/// The phases U are bit-for-bit identical on every machine; the phasors are cos/sin of them in
/// double precision (within one ulp of the libm), then rounded to T.
template <class T>
Matrix<T> random_phasors(Index d, Index n, Rng& rng);
template <class T>
Matrix<T> random_phasors(Index d, Index n, std::uint64_t seed);

/// The pseudo-inverse of a (d x e; columns are vectors), computed in double precision from a singular value
/// decomposition; singular values at or below rcond times the largest are treated as zero.
template <class T>
Matrix<T> pseudo_inverse(const Eigen::Ref<const Matrix<T>>& a, double rcond = 1e-6);

/// Throws unless a and b have the same shape.
template <class A, class B>
void require_same_shape(const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b,
                        const std::string& name_a, const std::string& name_b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    fail(name_b, "has shape " + show(b.rows()) + " x " + show(b.cols()) + " but " + name_a +
                     " has " + show(a.rows()) + " x " + show(a.cols()));
}

/// Elementwise product a (.) b, written into out (same shape; out may alias a or b).
template <class T>
void bind_into(const Eigen::Ref<const Matrix<T>>& a, const Eigen::Ref<const Matrix<T>>& b,
               Eigen::Ref<Matrix<T>> out) {
  require_same_shape(a, b, "a", "b");
  require_same_shape(a, out, "a", "out");
  out = a.cwiseProduct(b);
}

/// Elementwise product a (.) b.
template <class T>
Matrix<T> bind(const Eigen::Ref<const Matrix<T>>& a, const Eigen::Ref<const Matrix<T>>& b) {
  Matrix<T> out(a.rows(), a.cols());
  bind_into<T>(a, b, out);
  return out;
}

/// p (.) conj(a), written into out (same shape; out may alias p or a).
template <class T>
void unbind_into(const Eigen::Ref<const Matrix<T>>& p, const Eigen::Ref<const Matrix<T>>& a,
                 Eigen::Ref<Matrix<T>> out) {
  require_same_shape(p, a, "p", "a");
  require_same_shape(p, out, "p", "out");
  out = p.cwiseProduct(a.conjugate());
}

/// Elementwise product with the conjugate, p (.) conj(a): the inverse of bind for phasors.
template <class T>
Matrix<T> unbind(const Eigen::Ref<const Matrix<T>>& p, const Eigen::Ref<const Matrix<T>>& a) {
  Matrix<T> out(p.rows(), p.cols());
  unbind_into<T>(p, a, out);
  return out;
}

/// Sum of the columns of m (d x n) -> d.
template <class T>
Vector<T> bundle(const Eigen::Ref<const Matrix<T>>& m) {
  require_nonempty(m, "vectors");
  return m.rowwise().sum();
}

/// z / |z|, with 0 -> 1 (phase 0) and NaN -> NaN. |z| as sqrt(re^2 + im^2): std::abs's overflow-safe
/// hypot is several times slower, so it is used only where re^2 + im^2 over- or underflows.
template <class T>
T unit(const T& z) {
  const auto r2 = z.real() * z.real() + z.imag() * z.imag();
  if (r2 > RealOf<T>(0) && r2 < std::numeric_limits<RealOf<T>>::infinity()) return T(z / std::sqrt(r2));  // the usual case
  if (z == T(0)) return T(1);
  if (std::isnan(r2)) return z;  // NaN stays NaN
  return T(z / std::abs(z));     // |z|^2 overflowed or underflowed: the overflow-safe modulus
}

/// Elementwise a / |a| in place; an element of modulus 0 becomes exactly 1.
/// Columns stored contiguously run in chunks through Eigen's vectorized square root (the scalar loop was
/// the largest share of a resonator iteration); a chunk with a zero, a NaN or an over- or underflowing
/// |z|^2 is redone element by element with `unit`.
template <class T, class Derived>
void normalize_in_place(Eigen::MatrixBase<Derived>& a) {
  using R = RealOf<T>;
  if (a.innerStride() != 1) {
    for (Index c = 0; c < a.cols(); ++c)
      for (Index r = 0; r < a.rows(); ++r) a(r, c) = unit(T(a(r, c)));
    return;
  }
  constexpr Index kChunk = 256;
  alignas(64) R buf[kChunk];
  Eigen::Map<Eigen::Array<R, Eigen::Dynamic, 1>, Eigen::Aligned64> all(buf, kChunk);
  for (Index c = 0; c < a.cols(); ++c) {
    T* col = &a.coeffRef(0, c);
    for (Index start = 0; start < a.rows(); start += kChunk) {
      const Index len = std::min(kChunk, a.rows() - start);
      R* z = reinterpret_cast<R*>(col + start);  // re, im interleaved (std::complex's guaranteed layout)
      for (Index i = 0; i < len; ++i) buf[i] = z[2 * i] * z[2 * i] + z[2 * i + 1] * z[2 * i + 1];
      auto r2 = all.head(len);
      if (!(r2.allFinite() && r2.minCoeff() > R(0))) {
        for (Index i = 0; i < len; ++i) col[start + i] = unit(col[start + i]);
        continue;
      }
      r2 = r2.sqrt().inverse();
      for (Index i = 0; i < len; ++i) z[2 * i] *= buf[i], z[2 * i + 1] *= buf[i];
    }
  }
}

/// Elementwise a / |a|; an element of modulus 0 becomes exactly 1 (phase 0).
template <class T>
Matrix<T> normalize(const Eigen::Ref<const Matrix<T>>& a) {
  Matrix<T> out = a;
  normalize_in_place<T>(out);
  return out;
}

/// a^H b summed in double precision (float products of large entries overflow: 1.8e19^2 is beyond float).
template <class T>
std::complex<double> dot_double(const Eigen::Ref<const Vector<T>>& a, const Eigen::Ref<const Vector<T>>& b) {
  std::complex<double> sum = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    sum += std::conj(static_cast<std::complex<double>>(a(i))) * static_cast<std::complex<double>>(b(i));
  return sum;
}

/// Re(a^H b) / d for two vectors of length d.
template <class T>
double similarity(const Eigen::Ref<const Vector<T>>& a, const Eigen::Ref<const Vector<T>>& b) {
  require_same_shape(a, b, "a", "b");
  require_nonempty(a, "a");
  return dot_double<T>(a, b).real() / static_cast<double>(a.size());
}

/// |a^H b| / d for two vectors of length d.
template <class T>
double similarity_magnitude(const Eigen::Ref<const Vector<T>>& a,
                            const Eigen::Ref<const Vector<T>>& b) {
  require_same_shape(a, b, "a", "b");
  require_nonempty(a, "a");
  return std::abs(dot_double<T>(a, b)) / static_cast<double>(a.size());
}

/// The complex similarities M^H q / d of q against every column of M (d x n) -> n.
template <class T>
Vector<T> similarity_all_complex(const Eigen::Ref<const Vector<T>>& q,
                                 const Eigen::Ref<const Matrix<T>>& m) {
  require_nonempty(m, "codebook");
  require_rows(q, m.rows(), "query");
  return (m.adjoint() * q) / RealOf<T>(m.rows());
}

/// Re(M^H q) / d, or |M^H q| / d when magnitude is true: n similarities.
template <class T>
Eigen::VectorXd similarity_all(const Eigen::Ref<const Vector<T>>& q,
                               const Eigen::Ref<const Matrix<T>>& m, bool magnitude = false) {
  const Vector<T> c = similarity_all_complex<T>(q, m);
  if (magnitude) return c.cwiseAbs().template cast<double>();
  return c.real().template cast<double>();
}

/// The outcome of a cleanup (Eq. 6): the index of the best column, its similarity, and whether
/// that similarity reached the threshold. index is -1 exactly when found is false and the codebook
/// had no column at all; otherwise it is the best column even below the threshold.
struct Match {
  Index index = -1;
  double similarity = 0.0;
  bool found = false;
};

/// Eq. 6: the column of M most similar to q; found only if its similarity is >= threshold.
template <class T>
Match cleanup(const Eigen::Ref<const Vector<T>>& q, const Eigen::Ref<const Matrix<T>>& m,
              double threshold, bool magnitude = false) {
  require_finite(q, "query");
  if (!std::isfinite(threshold)) fail("threshold", "is " + show(threshold) + "; must be finite");
  const Eigen::VectorXd s = similarity_all<T>(q, m, magnitude);
  Match r;
  r.similarity = s.maxCoeff(&r.index);
  r.found = r.similarity >= threshold;
  return r;
}

}  // namespace cmlarm
