// Stopping long work on request: the library's long loops (factorizer rounds and iterations, the
// exhaustive scan, the workspace table, learning a CML) call poll_interrupt(); a host installs a check
// that says whether its user asked to stop (the Python bindings: Ctrl-C). With no check installed, polling
// costs one atomic load.
#pragma once

#include <stdexcept>

namespace cmlarm {

/// Thrown by poll_interrupt() when the installed check asks to stop; the work is abandoned.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Returns true when the work should stop. Called from the thread doing the work, at most every 50 ms.
using InterruptCheck = bool (*)();

/// Installs (or, with nullptr, removes) the check for every thread.
void set_interrupt_check(InterruptCheck check);

/// Throws Interrupted if the installed check, called at most every 50 ms per thread, asks to stop.
void poll_interrupt();

}  // namespace cmlarm
