#include "cmlarm/hypervector.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace cmlarm {

void fail(const std::string& name, const std::string& what) {
  throw std::invalid_argument(name + ": " + what);
}

void check_deadline(double seconds, const std::string& what) {
  if (!(seconds > 0 && (seconds <= kMaxDeadline || std::isinf(seconds))))
    fail("deadline", "is " + show(seconds) + "; " + what + "must be > 0 seconds, at most " + show(kMaxDeadline) +
                         " (inf for none)");
}

void require_positive_count(long long v, const std::string& name) {
  if (v < 1) fail(name, "is " + show(v) + "; must be >= 1");
}

void require_count(long long v, long long most, const std::string& name) {
  if (v < 1 || v > most) fail(name, "is " + show(v) + "; must be in 1.." + show(most));
}

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(std::uint64_t seed) {
  for (auto& s : s_) s = splitmix64(seed);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

std::uint64_t Rng::below(std::uint64_t n) {
  if (n == 0) fail("n", "is 0; must be >= 1");
  const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n: draws below it are rejected
  for (;;) {
    const std::uint64_t r = next();
    if (r >= threshold) return r % n;
  }
}

template <class T>
Matrix<T> random_phasors(Index d, Index n, Rng& rng) {
  require_count(d, kMaxDim, "d");
  if (static_cast<double>(d) * static_cast<double>(n) > 268435456.0)
    fail("n", "is " + show(n) + ": " + show(static_cast<double>(d) * static_cast<double>(n)) +
                  " phasors; at most 2^28 in one array");
  require_positive_count(n, "n");
  constexpr double two_pi = 6.283185307179586476925286766559;
  Matrix<T> out(d, n);
  for (Index c = 0; c < n; ++c)
    for (Index r = 0; r < d; ++r) {
      const double phase = two_pi * rng.uniform();
      out(r, c) = T(static_cast<RealOf<T>>(std::cos(phase)), static_cast<RealOf<T>>(std::sin(phase)));
    }
  return out;
}

template <class T>
Matrix<T> random_phasors(Index d, Index n, std::uint64_t seed) {
  Rng rng(seed);
  return random_phasors<T>(d, n, rng);
}

template <class T>
Matrix<T> pseudo_inverse(const Eigen::Ref<const Matrix<T>>& a, double rcond) {
  require_nonempty(a, "matrix");
  require_finite(a, "matrix");
  if (!(rcond >= 0 && rcond < 1)) fail("rcond", "is " + show(rcond) + "; must be in [0, 1)");
  const Matrix<c128> ad = a.template cast<c128>();
  if (ad.rows() == 1 || ad.cols() == 1) {  // a vector v: v^+ = v^H / |v|^2 (Eigen's bidiagonalization of a
    const double n2 = ad.squaredNorm();    // single row or column binds a null reference: UBSan)
    if (n2 == 0.0) return Matrix<T>::Zero(a.cols(), a.rows());
    return (ad.adjoint() / n2).template cast<T>();
  }
  Eigen::BDCSVD<Matrix<c128>> svd(ad, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double cut = sv.size() ? rcond * sv(0) : 0.0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
  for (Index i = 0; i < sv.size(); ++i)
    if (sv(i) > cut) inv(i) = 1.0 / sv(i);
  return (svd.matrixV() * inv.asDiagonal() * svd.matrixU().adjoint()).template cast<T>();
}

template Matrix<c64> pseudo_inverse<c64>(const Eigen::Ref<const Matrix<c64>>&, double);
template Matrix<c128> pseudo_inverse<c128>(const Eigen::Ref<const Matrix<c128>>&, double);
template Matrix<c64> random_phasors<c64>(Index, Index, Rng&);
template Matrix<c128> random_phasors<c128>(Index, Index, Rng&);
template Matrix<c64> random_phasors<c64>(Index, Index, std::uint64_t);
template Matrix<c128> random_phasors<c128>(Index, Index, std::uint64_t);

}  // namespace cmlarm
