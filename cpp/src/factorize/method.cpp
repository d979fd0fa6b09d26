#include "factorize/method.hpp"

namespace cmlarm {

template <class T>
std::unique_ptr<IterativeMethod<T>> make_method(const Codebooks<T>& books, const FactorizeConfig& config, Index K) {
  switch (config.method) {
    case Method::Resonator: return make_resonator<T>(books, config, K);
    case Method::Hopfield: return make_hopfield<T>(books, config, K);
    case Method::Exhaustive: break;
  }
  fail("method", "is 'exhaustive'; solutions come from restarts of an iterative method");
}

template std::unique_ptr<IterativeMethod<c64>> make_method<c64>(const Codebooks<c64>&, const FactorizeConfig&, Index);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template std::unique_ptr<IterativeMethod<c128>> make_method<c128>(const Codebooks<c128>&, const FactorizeConfig&, Index);
#endif

}  // namespace cmlarm
