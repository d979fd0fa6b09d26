// cmlarm._core: the compiled core. Thin: conversions only; every algorithm lives in cpp/src.
#include <thread>

#include "cmlarm/interrupt.hpp"
#include "common.hpp"

namespace {

std::thread::id python_main_thread;

/// Ctrl-C: Python runs its signal handlers in the main thread only; a pending KeyboardInterrupt stops
/// the C++ work there (poll_interrupt throws Interrupted, translated back to KeyboardInterrupt).
bool python_interrupt_requested() {
  if (std::this_thread::get_id() != python_main_thread) return false;
  pybind11::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() == 0) return false;
  PyErr_Clear();
  return true;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "cmlarm's C++ core (Eigen). Use the cmlarm package, which re-exports it.";
  m.attr("__version__") = CMLARM_VERSION;
  python_main_thread = std::this_thread::get_id();
  cmlarm::set_interrupt_check(&python_interrupt_requested);
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cmlarm::Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
  cmlarm::py_bind::init_hypervector(m);
  cmlarm::py_bind::init_fpe(m);
  cmlarm::py_bind::init_cml(m);
  cmlarm::py_bind::init_factorize(m);
  cmlarm::py_bind::init_arm(m);
  cmlarm::py_bind::init_rotating_base(m);
  cmlarm::py_bind::init_scene(m);
  cmlarm::py_bind::init_scene3d(m);
}
