#include "cmlarm/fpe.hpp"

#include <cmath>

#include "common/pi.hpp"

namespace cmlarm {

namespace {

template <class T>
T phasor(double phase) {
  return T(static_cast<RealOf<T>>(std::cos(phase)), static_cast<RealOf<T>>(std::sin(phase)));
}
}  // namespace

Encoder::Encoder(Index d, int axes, std::uint64_t seed, double bandwidth)
    : bandwidth_(bandwidth), seed_(seed) {
  require_count(d, kMaxDim, "d");
  require_positive_count(axes, "axes");
  if (!(std::isfinite(bandwidth) && bandwidth >= 1e-100))
    fail("bandwidth", "is " + show(bandwidth) + "; must be finite and >= 1e-100 (2 pi / bandwidth must be finite)");
  Rng rng(seed);
  phases_.resize(d, axes);
  for (int a = 0; a < axes; ++a)
    for (Index i = 0; i < d; ++i) phases_(i, a) = rng.uniform();
}

template <class T>
Matrix<T> Encoder::bases() const {
  return phases_.unaryExpr([](double u) { return phasor<T>(kTwoPi * u); });
}

void Encoder::check_points(const Eigen::Ref<const Eigen::MatrixXd>& points,
                           const std::string& name) const {
  if (points.rows() != axes())
    fail(name, "has " + show(points.rows()) + " coordinates per point, the encoder has " +
                   show(axes()) + " axes");
  if (points.cols() == 0) fail(name, "is empty (no points)");
  require_finite(points, name);
  check_range(points, name);
}

void Encoder::check_range(const Eigen::Ref<const Eigen::MatrixXd>& points, const std::string& name) const {
  // Beyond 1e12 bandwidths the phase 2 pi U x / L keeps no digit of the point (and overflows near 1e308).
  const double largest = points.cwiseAbs().maxCoeff();
  if (largest / bandwidth_ > 1e12)
    fail(name, "has a coordinate of magnitude " + show(largest) + ", more than 1e12 bandwidths (" +
                   show(bandwidth_) + "); the encoding would be meaningless");
}

template <class T>
void Encoder::encode_into(const Eigen::Ref<const Eigen::MatrixXd>& points,
                          Eigen::Ref<Matrix<T>> out) const {
  check_points(points, "points");
  if (out.rows() != dim() || out.cols() != points.cols())
    fail("out", "has shape " + show(out.rows()) + " x " + show(out.cols()) + ", expected " +
                    show(dim()) + " x " + show(points.cols()));
  const double scale = kTwoPi / bandwidth_;
  Eigen::VectorXd phase(dim());
  for (Index c = 0; c < points.cols(); ++c) {
    phase.noalias() = phases_ * points.col(c);
    for (Index i = 0; i < dim(); ++i) out(i, c) = phasor<T>(scale * phase(i));
  }
}

template <class T>
Matrix<T> Encoder::encode(const Eigen::Ref<const Eigen::MatrixXd>& points) const {
  check_points(points, "points");
  Matrix<T> out(dim(), points.cols());
  encode_into<T>(points, out);
  return out;
}

template <class T>
Vector<T> Encoder::encode_point(const Eigen::Ref<const Eigen::VectorXd>& point) const {
  check_points(point, "point");
  Matrix<T> out(dim(), 1);
  encode_into<T>(point, out);
  return out.col(0);
}

double Encoder::kernel(const Eigen::Ref<const Eigen::VectorXd>& delta) const {
  if (delta.size() != axes())
    fail("delta", "has " + show(delta.size()) + " coordinates, the encoder has " + show(axes()) +
                      " axes");
  require_finite(delta, "delta");
  check_range(delta, "delta");
  std::complex<double> k(1.0, 0.0);
  for (Index a = 0; a < delta.size(); ++a) {
    const double w = kTwoPi * delta(a) / bandwidth_;
    if (w != 0.0) k *= (std::exp(std::complex<double>(0.0, w)) - 1.0) / std::complex<double>(0.0, w);
  }
  return k.real();
}

template <class T>
Matrix<T> circular_states(Index d, Index m, std::uint64_t seed, bool literal) {
  require_count(d, kMaxDim, "d");
  if (m < 2) fail("m", "is " + show(m) + "; a circular code needs m >= 2 states");
  Rng rng(seed);
  Eigen::VectorXd freq(d);  // K in {1, ..., m}
  for (Index i = 0; i < d; ++i) freq(i) = static_cast<double>(rng.below(m) + 1);
  Matrix<T> s(d, m);
  for (Index k = 1; k <= m; ++k)
    for (Index i = 0; i < d; ++i) {
      // literal: s_k = s_1 * exp(j 2 pi (k - 1) / m); default: s_k = s_1^k. Phases are reduced
      // modulo m before scaling so that s_m is exactly the same as s_0 up to rounding.
      const double turns = literal ? freq(i) + static_cast<double>(k - 1)
                                   : std::fmod(freq(i) * static_cast<double>(k), static_cast<double>(m));
      s(i, k - 1) = phasor<T>(kTwoPi * turns / static_cast<double>(m));
    }
  return s;
}

template <class T>
Vector<T> circular_step(const Eigen::Ref<const Matrix<T>>& states) {
  if (states.cols() < 2) fail("states", "has " + show(states.cols()) + " states; need >= 2");
  return states.col(1).cwiseProduct(states.col(0).conjugate());
}

template Matrix<c64> Encoder::bases<c64>() const;
template Matrix<c128> Encoder::bases<c128>() const;
template void Encoder::encode_into<c64>(const Eigen::Ref<const Eigen::MatrixXd>&, Eigen::Ref<Matrix<c64>>) const;
template void Encoder::encode_into<c128>(const Eigen::Ref<const Eigen::MatrixXd>&, Eigen::Ref<Matrix<c128>>) const;
template Matrix<c64> Encoder::encode<c64>(const Eigen::Ref<const Eigen::MatrixXd>&) const;
template Matrix<c128> Encoder::encode<c128>(const Eigen::Ref<const Eigen::MatrixXd>&) const;
template Vector<c64> Encoder::encode_point<c64>(const Eigen::Ref<const Eigen::VectorXd>&) const;
template Vector<c128> Encoder::encode_point<c128>(const Eigen::Ref<const Eigen::VectorXd>&) const;
template Matrix<c64> circular_states<c64>(Index, Index, std::uint64_t, bool);
template Matrix<c128> circular_states<c128>(Index, Index, std::uint64_t, bool);
template Vector<c64> circular_step<c64>(const Eigen::Ref<const Matrix<c64>>&);
template Vector<c128> circular_step<c128>(const Eigen::Ref<const Matrix<c128>>&);

}  // namespace cmlarm
