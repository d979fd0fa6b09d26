// What an iterative factorization method does, behind one small interface (internal): its first
// estimate, the update of one factor, when its estimates are checked and when they have settled.
// The engine, the round, the threshold ladder and the result are written once for both methods, as
// roboticstoolbox's IKSolver.solve owns the search loop and each solver implements only its step.
//
//   resonator (Eq. 16):       x_k <- f( B_k B_k^H u ),  u = p (.) prod_{j != k} conj(x_j), f = x/|x|
//   modern Hopfield (Eq. 19): x_k <- B_k softmax( beta * sim(B_k, u) )
#pragma once

#include <Eigen/Core>
#include <memory>

#include "cmlarm/codebooks.hpp"
#include "cmlarm/factorize_config.hpp"

namespace cmlarm {

template <class T>
class Engine;

template <class T>
class IterativeMethod {
 public:
  /// The first w columns of a d x K block (the round's estimates of one factor).
  using Columns = typename Matrix<T>::ColsBlockXpr;
  using Column = typename Matrix<T>::ColXpr;

  virtual ~IterativeMethod() = default;
  /// Factor k's first estimate, written into out: the superposition of its codebook's entries.
  virtual void superposition(Index k, Column out) const = 0;
  /// Called before iteration it (1-based) of the round's initializations.
  virtual void start_iteration(Index /*it*/) {}
  /// Factor k's new estimates from its unbound estimates u = p (.) prod_{j != k} conj(x_j), both d x w,
  /// into out. A method whose cosines_from_update() is true also leaves the decoding's cosines with
  /// engine.store_cosines.
  virtual void update(Index k, const Columns& u, Columns out, Engine<T>& engine) = 0;
  /// Does update leave the decoding's cosines (then the estimates' own are needed only at the start of a
  /// round and for traces)?
  virtual bool cosines_from_update() const = 0;
  /// Is iteration it a check (a decoding of every running estimate)?
  virtual bool checks_at(Index it) const = 0;
  /// At a check: has column pos settled, so that its initialization stops? `unchanged_for` is the
  /// iterations since its decoding last changed, `changed` whether it changed since the last check.
  virtual bool settled(const Engine<T>& engine, Index pos, Index unchanged_for, bool changed) const = 0;
};

/// The method of config.method (Resonator or Hopfield) for blocks of up to K estimates: the one place
/// that reads the method. Throws for Method::Exhaustive, which is not iterative.
template <class T>
std::unique_ptr<IterativeMethod<T>> make_method(const Codebooks<T>& books, const FactorizeConfig& config, Index K);

template <class T>
std::unique_ptr<IterativeMethod<T>> make_resonator(const Codebooks<T>& books, const FactorizeConfig& config, Index K);
template <class T>
std::unique_ptr<IterativeMethod<T>> make_hopfield(const Codebooks<T>& books, const FactorizeConfig& config, Index K);

}  // namespace cmlarm
