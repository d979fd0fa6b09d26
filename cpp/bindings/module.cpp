// cmlarm._core: the compiled core. Thin: conversions only; every algorithm lives in cpp/src.
#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "cmlarm's C++ core (Eigen). Use the cmlarm package, which re-exports it.";
  m.attr("__version__") = CMLARM_VERSION;
  cmlarm::py_bind::init_hypervector(m);
  cmlarm::py_bind::init_fpe(m);
  cmlarm::py_bind::init_cml(m);
  cmlarm::py_bind::init_factorize(m);
  cmlarm::py_bind::init_arm(m);
}
