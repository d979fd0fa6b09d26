#include "factorize/target.hpp"

#include <cmath>

namespace cmlarm {

template <class T>
void check_target(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, const std::string& name) {
  require_rows(p, books.dim(), name);
  require_finite(p, name);
  for (Index i = 0; i < p.size(); ++i)
    if (p(i) == T(0)) fail(name, "element " + show(i) + " is zero; a target must be a phasor vector");
}

template <class T>
Vector<T> well_scaled(const Eigen::Ref<const Vector<T>>& p) {
  const double rms = std::sqrt(p.template cast<std::complex<double>>().squaredNorm() / static_cast<double>(p.size()));
  if (rms >= 1e-12 && rms <= 1e12) return p;
  return (p.template cast<std::complex<double>>() / rms).template cast<T>();
}

template <class T>
Similarity product_similarity(const Codebooks<T>& books, const Eigen::Ref<const Vector<T>>& p, double p_norm,
                              const std::vector<Index>& indices) {
  const Vector<T> q = books.product(indices);
  const auto dot = p.dot(q);  // p^H q
  const double scale = p_norm * static_cast<double>(q.norm());
  return {static_cast<double>(dot.real()) / scale, static_cast<double>(std::abs(dot)) / scale};
}

void set_similarity(FactorizeResult& r, const Similarity& s, Acceptance acceptance) {
  r.similarity = s.by(acceptance);
  r.similarity_real = s.real;
  r.similarity_magnitude = s.magnitude;
}

#define CMLARM_INSTANTIATE(T)                                                                                   \
  template void check_target<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, const std::string&); \
  template Vector<T> well_scaled<T>(const Eigen::Ref<const Vector<T>>&);                                       \
  template Similarity product_similarity<T>(const Codebooks<T>&, const Eigen::Ref<const Vector<T>>&, double,   \
                                            const std::vector<Index>&);
CMLARM_INSTANTIATE(c64)
#if CMLARM_COMPLEX128  // (hypervector.hpp)
CMLARM_INSTANTIATE(c128)
#endif
#undef CMLARM_INSTANTIATE

}  // namespace cmlarm
