#include "factorize/round.hpp"

#include <utility>

#include "cmlarm/interrupt.hpp"

namespace cmlarm {

namespace {

/// A round in progress. Finished columns are swapped behind the running ones and the block shrinks:
/// columns_[pos] describes the initialization whose estimates sit in column pos.
template <class T>
class Round {
 public:
  Round(Engine<T>& engine, const RoundOptions& options, const OnDone& on_done)
      : engine_(engine), c_(engine.config()), options_(options), on_done_(on_done), active_(engine.width()) {
    columns_.resize(static_cast<std::size_t>(active_));
    for (Index pos = 0; pos < active_; ++pos) columns_[static_cast<std::size_t>(pos)].id = pos;
    result_.column_iterations.assign(static_cast<std::size_t>(active_), 0);
    if (options_.trace) allocate_traces();
  }

  RoundResult run() {
    start();
    for (Index it = 1; it <= c_.max_iterations && active_ > 0; ++it) {
      poll_interrupt();
      engine_.start_iteration(it);
      engine_.iterate();
      const bool check = engine_.method().checks_at(it);
      engine_.refresh_cosines(check, options_.trace);
      if (options_.trace) record(it);
      if (!check) continue;
      const bool accepted = check_columns(it);
      compact();
      result_.timed_out = options_.deadline && Clock::now() >= *options_.deadline;
      if ((accepted && options_.stop_on_accept) || result_.timed_out) {
        for (Index pos = 0; pos < active_; ++pos) finish_column(pos, it);  // the columns still running stop here
        break;
      }
    }
    return std::move(result_);
  }

 private:
  struct Column {
    Index id = 0;              // the initialization (0..w-1)
    std::vector<Index> last;   // its decoding at the last check
    Index changed_at = 0;      // the iteration where its decoding last changed
    bool finished = false;
  };

  /// Per column, per factor, (max_iterations + 1) x m_k rows for the traces.
  void allocate_traces() {
    result_.traces.resize(static_cast<std::size_t>(active_));
    for (auto& col : result_.traces)
      for (Index k = 0; k < engine_.books().count(); ++k) col.emplace_back(c_.max_iterations + 1, engine_.books().size(k));
  }

  void start() {
    engine_.compute_cosines();
    if (options_.trace) record(0);
    // With a read-out every iteration the first iteration's decoding always counts as new, so it is tested.
    if (!c_.readout_every_iteration)
      for (Index pos = 0; pos < active_; ++pos) columns_[static_cast<std::size_t>(pos)].last = engine_.decode(pos);
  }

  void record(Index row) {
    for (Index pos = 0; pos < active_; ++pos) {
      auto& t = result_.traces[static_cast<std::size_t>(columns_[static_cast<std::size_t>(pos)].id)];
      for (std::size_t k = 0; k < t.size(); ++k) t[k].row(row) = engine_.real_cosines(static_cast<Index>(k)).col(pos).transpose();
    }
  }

  /// Reads out and judges every running column; returns whether one was accepted.
  bool check_columns(Index it) {
    bool accepted = false;
    for (Index pos = 0; pos < active_; ++pos) {
      const bool ok = check_column(pos, it);
      accepted = accepted || ok;
    }
    return accepted;
  }

  /// Read out every new decoding and stop when it is accepted or has settled; or, without the read-out
  /// every iteration, stop when it has settled and read out then. Returns whether it was accepted.
  bool check_column(Index pos, Index it) {
    Column& col = columns_[static_cast<std::size_t>(pos)];
    const bool changed = track(col, pos, it);
    const auto settled = [&] { return engine_.method().settled(engine_, pos, it - col.changed_at, changed); };
    bool done = it == c_.max_iterations, ok = false;
    if (c_.readout_every_iteration) {
      if (changed) ok = on_done_(pos, col.id, it);
      done = done || ok || settled();
    } else {
      done = done || settled();
      if (done) ok = on_done_(pos, col.id, it);
    }
    col.finished = done;
    if (done) finish_column(pos, it);
    return ok;
  }

  /// Decodes column pos; returns whether the decoding changed since the last check.
  bool track(Column& col, Index pos, Index it) {
    auto now = engine_.decode(pos);
    const bool changed = now != col.last;
    if (changed) col.changed_at = it;
    col.last = std::move(now);
    return changed;
  }

  void finish_column(Index pos, Index it) {
    const Index id = columns_[static_cast<std::size_t>(pos)].id;
    result_.iterations += it;
    result_.column_iterations[static_cast<std::size_t>(id)] = it;
    if (options_.trace)
      for (auto& t : result_.traces[static_cast<std::size_t>(id)]) t.conservativeResize(it + 1, Eigen::NoChange);
  }

  /// The running columns first; the block shrinks to them.
  void compact() {
    for (Index pos = active_ - 1; pos >= 0; --pos) {
      if (!columns_[static_cast<std::size_t>(pos)].finished) continue;
      const Index tail = active_ - 1;
      engine_.swap_columns(pos, tail);
      if (pos != tail) std::swap(columns_[static_cast<std::size_t>(pos)], columns_[static_cast<std::size_t>(tail)]);
      columns_[static_cast<std::size_t>(tail)].finished = false;
      --active_;
    }
    if (active_ > 0) engine_.set_width(active_);
  }

  Engine<T>& engine_;
  const FactorizeConfig& c_;
  const RoundOptions& options_;
  const OnDone& on_done_;
  Index active_;
  std::vector<Column> columns_;
  RoundResult result_;
};

}  // namespace

template <class T>
RoundResult run_round(Engine<T>& engine, const RoundOptions& options, const OnDone& on_done) {
  return Round<T>(engine, options, on_done).run();
}

template RoundResult run_round<c64>(Engine<c64>&, const RoundOptions&, const OnDone&);
#if CMLARM_COMPLEX128  // (hypervector.hpp)
template RoundResult run_round<c128>(Engine<c128>&, const RoundOptions&, const OnDone&);
#endif

}  // namespace cmlarm
