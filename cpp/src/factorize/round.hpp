// One round of a factorization (internal): the engine's first w columns, initialized, advanced together
// until each has settled (IterativeMethod::settled) or reached max_iterations.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <vector>

#include "factorize/engine.hpp"

namespace cmlarm {

using Clock = std::chrono::steady_clock;

struct RoundOptions {
  /// End the round at the check where the first column is accepted (else run every column to its end).
  bool stop_on_accept = true;
  /// Stop at the first check past this time (none when null).
  const Clock::time_point* deadline = nullptr;
  /// Record every iteration's real cosines (the engine must keep_real_cosines).
  bool trace = false;
};

struct RoundResult {
  Index iterations = 0;                  ///< iterations run, summed over the columns
  std::vector<Index> column_iterations;  ///< per initialization of the round (0..w-1), its iterations
  bool timed_out = false;                ///< the deadline passed
  /// With options.trace: per initialization, per factor, (iterations + 1) x m_k real cosines.
  std::vector<std::vector<Eigen::MatrixXd>> traces;
};

/// on_done(pos, init, iteration) evaluates the decoding of column pos (initialization init of the round)
/// when it is read out, and returns whether it was accepted.
using OnDone = std::function<bool(Index pos, Index init, Index iteration)>;

/// Runs one round on the engine's started columns. A column is read out when it finishes or, with
/// readout_every_iteration, at every check where its decoding changed.
template <class T>
RoundResult run_round(Engine<T>& engine, const RoundOptions& options, const OnDone& on_done);

}  // namespace cmlarm
