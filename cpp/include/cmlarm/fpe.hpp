// Fractional power encoding (paper Sec. III.A, Eq. 7-8) and circular encoding (Eq. 21-22).
//
// An Encoder holds one random base phasor vector per axis, drawn once from a seed:
//   x = exp(j 2 pi U_x), y = exp(j 2 pi U_y) (, z = ...),  U ~ uniform [0, 1)  (Eq. 7)
// and encodes a point (a, b) as p = x^(a/L) (.) y^(b/L)  (Eq. 8), where L is the bandwidth (length
// scale). The paper uses L = 1. Elementwise, p_i = exp(j 2 pi (U_xi a + U_yi b) / L), so encoding is
// additive in the exponent: enc(u) (.) enc(v) = enc(u + v) and conj(enc(u)) = enc(-u) (Eq. 9).
//
// The similarity of two encoded points depends only on their displacement delta and, for U uniform
// on [0, 1), has expectation  K(delta) = Re prod_k (exp(j 2 pi delta_k / L) - 1) / (j 2 pi delta_k / L)
// (each factor is 1 at delta_k = 0); kernel() returns it.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "cmlarm/hypervector.hpp"

namespace cmlarm {

class Encoder {
 public:
  /// d >= 1 elements per hypervector, axes >= 1 (2 for the plane, 3 for space), bandwidth L >= 1e-100.
  /// Points (and kernel displacements) must stay within 1e12 bandwidths of the origin.
  /// The bases are drawn from Rng(seed): all of x first, then all of y, then z.
  explicit Encoder(Index d = 1024, int axes = 2, std::uint64_t seed = 0, double bandwidth = 1.0);

  Index dim() const { return phases_.rows(); }
  int axes() const { return static_cast<int>(phases_.cols()); }
  double bandwidth() const { return bandwidth_; }
  std::uint64_t seed() const { return seed_; }
  /// The d x axes matrix of U (Eq. 7).
  const Eigen::MatrixXd& phases() const { return phases_; }
  /// The d x axes matrix of base vectors x, y (, z).
  template <class T>
  Matrix<T> bases() const;

  /// Encodes the columns of points (axes x N) into out (d x N). No allocation beyond out.
  template <class T>
  void encode_into(const Eigen::Ref<const Eigen::MatrixXd>& points, Eigen::Ref<Matrix<T>> out) const;
  /// Encodes the columns of points (axes x N): d x N.
  template <class T>
  Matrix<T> encode(const Eigen::Ref<const Eigen::MatrixXd>& points) const;
  /// Encodes one point of `axes` coordinates: d.
  template <class T>
  Vector<T> encode_point(const Eigen::Ref<const Eigen::VectorXd>& point) const;

  /// The expected similarity of two encoded points at displacement delta (axes entries).
  double kernel(const Eigen::Ref<const Eigen::VectorXd>& delta) const;

 private:
  void check_points(const Eigen::Ref<const Eigen::MatrixXd>& points, const std::string& name) const;
  void check_range(const Eigen::Ref<const Eigen::MatrixXd>& points, const std::string& name) const;
  Eigen::MatrixXd phases_;
  double bandwidth_;
  std::uint64_t seed_;
};

/// m circular states on a ring (Eq. 21-22), as a d x m matrix whose column k - 1 is state s_k.
///
/// s_1 = exp(j 2 pi K / m) with K a vector of integers uniform in {1, ..., m} drawn from Rng(seed)
/// (Eq. 21). Eq. 22, s_{k+1} = s_k (.) exp(j 2 pi / m), is read in one of two ways:
///  - literal = false (default): the step is s_1 itself, so s_k = exp(j 2 pi K k / m). Each element
///    turns at its own integer frequency, the states repeat after m steps (s_m = 1, s_1 = s_m (.) s_1),
///    and distinct states are orthogonal in expectation (mean of cos(2 pi K delta / m) over K = 0).
///  - literal = true: the step is the scalar exp(j 2 pi / m), so every state is s_1 times a global
///    phase. The states still repeat after m steps, but they are all parallel: their real similarity
///    is cos(2 pi delta / m) and their magnitude similarity is 1, so a magnitude cleanup cannot tell
///    them apart. Kept to reproduce the equation as printed.
template <class T>
Matrix<T> circular_states(Index d, Index m, std::uint64_t seed, bool literal = false);

/// The forward step of a circular code: the vector that binds s_k to s_{k+1}
/// (s_1 for the default reading, the constant exp(j 2 pi / m) for the literal one).
template <class T>
Vector<T> circular_step(const Eigen::Ref<const Matrix<T>>& states);

}  // namespace cmlarm
