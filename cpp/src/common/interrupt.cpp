#include "cmlarm/interrupt.hpp"

#include <atomic>
#include <chrono>

namespace cmlarm {

namespace {
std::atomic<InterruptCheck> installed{nullptr};
}  // namespace

void set_interrupt_check(InterruptCheck check) { installed.store(check); }

void poll_interrupt() {
  const InterruptCheck check = installed.load(std::memory_order_relaxed);
  if (!check) return;
  using Clock = std::chrono::steady_clock;
  thread_local Clock::time_point last{};
  const auto now = Clock::now();
  if (now - last < std::chrono::milliseconds(50)) return;
  last = now;
  if (check()) throw Interrupted();
}

}  // namespace cmlarm
