#include "cmlarm/batch.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "cmlarm/factorize.hpp"
#include "cmlarm/interrupt.hpp"
#include "factorize/target.hpp"

namespace cmlarm {

namespace {

/// Throws unless every target (column) and every current configuration is usable.
template <class T>
void check_batch(const Codebooks<T>& books, const Eigen::Ref<const Matrix<T>>& targets,
                 const std::vector<std::vector<Index>>& current) {
  require_rows(targets, books.dim(), "targets");
  if (targets.cols() == 0) fail("targets", "is empty (no targets)");
  if (!current.empty() && static_cast<Index>(current.size()) != targets.cols())
    fail("current", "has " + show(current.size()) + " configurations for " + show(targets.cols()) + " targets");
  for (Index i = 0; i < targets.cols(); ++i) {
    check_target<T>(books, targets.col(i), "targets[" + show(i) + "]");  // row i in Python
    if (!current.empty()) books.check_indices(current[static_cast<std::size_t>(i)], "current");
  }
}

/// Runs job(i) for i = 0..count-1 on `threads` threads (this one included), taking the next i as each
/// finishes; the first exception of any job is rethrown here after all have joined.
template <class Job>
void run_parallel(Index count, unsigned threads, Job&& job) {
  std::atomic<Index> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_lock;
  auto work = [&] {
    for (Index i; !failed && (i = next++) < count;) {
      try {
        job(i);
      } catch (...) {
        const std::lock_guard<std::mutex> hold(error_lock);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

template <class T>
std::vector<FactorizeResult> factorize_batch(const Codebooks<T>& books, const Eigen::Ref<const Matrix<T>>& targets,
                                             const FactorizeConfig& config, unsigned threads,
                                             const std::vector<std::vector<Index>>& current) {
  check_config(config);
  check_batch<T>(books, targets, current);
  std::vector<FactorizeResult> out(static_cast<std::size_t>(targets.cols()));
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(targets.cols()));
  run_parallel(targets.cols(), threads, [&](Index i) {
    poll_interrupt();
    FactorizeConfig c = config;
    c.seed = config.seed + static_cast<std::uint64_t>(i);
    out[static_cast<std::size_t>(i)] = factorize<T>(books, Vector<T>(targets.col(i)), c,
                                                    current.empty() ? std::vector<Index>{} : current[static_cast<std::size_t>(i)]);
  });
  return out;
}

template std::vector<FactorizeResult> factorize_batch<c64>(const Codebooks<c64>&, const Eigen::Ref<const Matrix<c64>>&,
                                                           const FactorizeConfig&, unsigned,
                                                           const std::vector<std::vector<Index>>&);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template std::vector<FactorizeResult> factorize_batch<c128>(const Codebooks<c128>&, const Eigen::Ref<const Matrix<c128>>&,
                                                            const FactorizeConfig&, unsigned,
                                                            const std::vector<std::vector<Index>>&);
#endif

}  // namespace cmlarm
