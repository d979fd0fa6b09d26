// Input validation shared by every part of the library.
//
// Every public entry point validates its arguments before doing any work and throws
// std::invalid_argument whose message names the argument and its bad value. pybind11 turns these
// into Python's ValueError.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cmlarm {

/// The farthest a target may lie from the base (any coordinate, 2D or 3D): displacements near the largest double
/// would overflow.
constexpr double kMaxTargetDistance = 1e300;
/// kMaxTargetDistance as the messages write it.
constexpr const char* kMaxTargetDistanceText = "1e300";

/// The longest finite time budget (seconds, some 11.6 days): a clock's time point of a larger one would overflow.
constexpr double kMaxDeadline = 1e6;

/// Throws std::invalid_argument("<name>: <what>").
[[noreturn]] void fail(const std::string& name, const std::string& what);

/// Throws unless `seconds` is a time budget: > 0 and at most kMaxDeadline, or inf for none. `what` says whose.
void check_deadline(double seconds, const std::string& what = "");

/// Formats a value for an error message.
template <class V>
std::string show(const V& v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

/// Formats a vector's entries for an error message: "(x, y, z)".
template <class V>
std::string show_entries(const V& v) {
  std::string out = "(";
  for (decltype(v.size()) i = 0; i < v.size(); ++i) out += (i ? ", " : "") + show(v(i));
  return out + ")";
}

/// A number for a human-readable reason: 4 significant digits.
inline std::string show_short(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

inline bool finite_value(double v) { return std::isfinite(v); }
inline bool finite_value(float v) { return std::isfinite(v); }
template <class R>
bool finite_value(const std::complex<R>& v) {
  return std::isfinite(v.real()) && std::isfinite(v.imag());
}

/// Throws unless every entry of m is finite; the message gives the first bad entry's position.
template <class Derived>
void require_finite(const Eigen::DenseBase<Derived>& m, const std::string& name) {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      if (!finite_value(m(r, c)))
        fail(name, "entry (" + show(r) + ", " + show(c) + ") is " + show(m(r, c)) +
                       "; every entry must be finite");
}

/// Throws unless m has the given number of rows (a hypervector dimension, usually).
template <class Derived>
void require_rows(const Eigen::DenseBase<Derived>& m, Eigen::Index rows, const std::string& name) {
  if (m.rows() != rows)
    fail(name, "has dimension " + show(m.rows()) + ", expected " + show(rows));
}

/// Throws unless m has at least one column and one row.
template <class Derived>
void require_nonempty(const Eigen::DenseBase<Derived>& m, const std::string& name) {
  if (m.rows() == 0 || m.cols() == 0)
    fail(name, "is empty (" + show(m.rows()) + " x " + show(m.cols()) + ")");
}

/// Throws unless v >= 1 (a dimension or a count).
void require_positive_count(long long v, const std::string& name);

/// Throws unless 1 <= v <= most (a count whose work or memory grows with it).
void require_count(long long v, long long most, const std::string& name);

/// The largest hypervector dimension: 2^20 (an arm of 3 segments at this d holds some 8 GB).
constexpr long long kMaxDim = 1LL << 20;
/// The most iterations per initialization, and initializations per threshold or per call.
constexpr long long kMaxIterations = 1000000;
constexpr long long kMaxInits = 1000000;

}  // namespace cmlarm
