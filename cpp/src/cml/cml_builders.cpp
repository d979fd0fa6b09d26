// CMLs of arm segments (FPE-encoded angle states on a ring or a range) and of circular codes.
#include <cmath>

#include "cmlarm/cml.hpp"
#include "common/pi.hpp"

namespace cmlarm {

Eigen::VectorXd ring_angles(Index m, double offset) {
  if (m < 2) fail("m", "is " + show(m) + "; a segment needs m >= 2 states");
  if (!std::isfinite(offset)) fail("offset", "is " + show(offset) + "; must be finite");
  Eigen::VectorXd a(m);
  for (Index k = 0; k < m; ++k) a(k) = offset + kTwoPi * static_cast<double>(k) / static_cast<double>(m);
  return a;
}

Eigen::VectorXd range_angles(Index m, double start, double stop) {
  if (m < 2) fail("m", "is " + show(m) + "; a segment needs m >= 2 states");
  if (!std::isfinite(start)) fail("start", "is " + show(start) + "; must be finite");
  if (!std::isfinite(stop)) fail("stop", "is " + show(stop) + "; must be finite");
  if (!(stop > start)) fail("stop", "is " + show(stop) + "; the range [start, stop] must not be empty or inverted (start = " + show(start) + ")");
  if (stop - start > kTwoPi + 1e-12) fail("stop", "gives a range wider than 2 pi; use a ring");
  Eigen::VectorXd a(m);
  for (Index k = 0; k < m; ++k) a(k) = start + (stop - start) * static_cast<double>(k) / static_cast<double>(m - 1);
  return a;
}

template <class T>
Cml<T> segment_cml(const Encoder& encoder, const Eigen::VectorXd& angles, double radius, bool ring) {
  if (!(std::isfinite(radius) && radius > 0)) fail("radius", "is " + show(radius) + "; must be finite and > 0");
  if (radius > 1e12 * encoder.bandwidth())
    fail("radius", "is " + show(radius) + ", more than 1e12 bandwidths (" + show(encoder.bandwidth()) +
                       "); the encoding of its states would be meaningless");
  if (encoder.axes() != 2) fail("encoder", "has " + show(encoder.axes()) + " axes; arm segments live in the plane (2)");
  if (angles.size() < 2) fail("angles", "has " + show(angles.size()) + " entries; a segment needs >= 2 states");
  require_finite(angles, "angles");
  Eigen::MatrixXd pts(2, angles.size());
  pts.row(0) = radius * angles.array().cos().matrix().transpose();
  pts.row(1) = radius * angles.array().sin().matrix().transpose();
  const Index m = angles.size();
  return Cml<T>(encoder.encode<T>(pts), ring ? ring_edges(m) : linear_edges(m), angles);
}

template <class T>
Cml<T> ring_cml(const Encoder& encoder, Index m, double radius, double offset) {
  return segment_cml<T>(encoder, ring_angles(m, offset), radius, true);
}

template <class T>
Cml<T> linear_cml(const Encoder& encoder, Index m, double radius, double start, double stop) {
  return segment_cml<T>(encoder, range_angles(m, start, stop), radius, false);
}

template <class T>
Cml<T> circular_cml(Index d, Index m, std::uint64_t seed, double offset, bool literal) {
  return Cml<T>(circular_states<T>(d, m, seed, literal), ring_edges(m), ring_angles(m, offset));
}

#define CMLARM_INSTANTIATE(T)                                                                        \
  template Cml<T> segment_cml<T>(const Encoder&, const Eigen::VectorXd&, double, bool);              \
  template Cml<T> ring_cml<T>(const Encoder&, Index, double, double);                                \
  template Cml<T> linear_cml<T>(const Encoder&, Index, double, double, double);                      \
  template Cml<T> circular_cml<T>(Index, Index, std::uint64_t, double, bool);
CMLARM_INSTANTIATE(c64)
#if CMLARM_COMPLEX128  // (hypervector.hpp)
CMLARM_INSTANTIATE(c128)
#endif
#undef CMLARM_INSTANTIATE

}  // namespace cmlarm
