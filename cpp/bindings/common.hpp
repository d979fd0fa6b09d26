// Conversions shared by the binding sections: numpy (N, d) rows <-> Eigen d x N columns (same
// memory), dtype dispatch, and argument checks that belong to the Python boundary only.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <limits>
#include <string>

#include "cmlarm/check.hpp"
#include "cmlarm/hypervector.hpp"

namespace cmlarm::py_bind {

namespace py = pybind11;

template <class T>
using CArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

enum class Dtype { c64, c128 };

/// Parses a dtype argument (np.complex64, "complex128", np.dtype(...)).
Dtype parse_dtype(const py::object& dtype, const std::string& name = "dtype");

/// The complex dtype of an array argument; ValueError for anything that is not complex64/128.
Dtype dtype_of(const py::array& a, const std::string& name);

/// complex128 if either argument is complex128, else complex64.
inline Dtype promote(Dtype a, Dtype b) { return (a == Dtype::c128 || b == Dtype::c128) ? Dtype::c128 : Dtype::c64; }

/// Calls f(T{}) with T = c64 or c128.
template <class F>
auto dispatch(Dtype t, F&& f) {
  if (t == Dtype::c128) return f(c128{});
  return f(c64{});
}

/// A (d,) or (N, d) array as d x N columns over the same memory. vectors_ndim(a) tells which.
template <class T>
Eigen::Map<const Matrix<T>> columns(const CArray<T>& a, const std::string& name) {
  if (a.ndim() == 1) return {a.data(), static_cast<Index>(a.shape(0)), 1};
  if (a.ndim() == 2) return {a.data(), static_cast<Index>(a.shape(1)), static_cast<Index>(a.shape(0))};
  fail(name, "has " + show(a.ndim()) + " dimensions; expected a vector (d,) or rows (N, d)");
}

/// A (d,) array as a vector.
template <class T>
Eigen::Map<const Vector<T>> vector(const CArray<T>& a, const std::string& name) {
  if (a.ndim() != 1) fail(name, "has " + show(a.ndim()) + " dimensions; expected a vector (d,)");
  return {a.data(), static_cast<Index>(a.shape(0))};
}

/// An (N, d) array (a 1-D (d,) array counts as N = 1) as d x N columns.
template <class T>
Eigen::Map<const Matrix<T>> rows(const CArray<T>& a, const std::string& name) {
  if (a.ndim() == 1) return {a.data(), static_cast<Index>(a.shape(0)), 1};
  if (a.ndim() != 2) fail(name, "has " + show(a.ndim()) + " dimensions; expected rows (N, d)");
  return {a.data(), static_cast<Index>(a.shape(1)), static_cast<Index>(a.shape(0))};
}

/// Converts a d x N Eigen result to numpy: (d,) if as_vector, else (N, d).
template <class Derived>
py::array_t<typename Derived::Scalar> to_numpy(const Eigen::DenseBase<Derived>& m, bool as_vector) {
  using T = typename Derived::Scalar;
  py::array_t<T> out = as_vector ? py::array_t<T>({static_cast<py::ssize_t>(m.rows())})
                                 : py::array_t<T>({static_cast<py::ssize_t>(m.cols()),
                                                   static_cast<py::ssize_t>(m.rows())});
  Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>(out.mutable_data(), m.rows(), m.cols()) = m;
  return out;
}

/// A real vector to a 1-D numpy array.
py::array_t<double> to_numpy(const Eigen::VectorXd& v);

/// numpy's float64 copy of a real array argument; null (for the caller's message) when numpy cannot convert
/// it and for booleans, which are no coordinates.
CArray<double> real_array(const py::object& obj);

/// A point argument of R coordinates, (x, y) or (x, y, z); ValueError naming it otherwise.
template <int R>
Eigen::Matrix<double, R, 1> point_arg(const py::object& obj, const char* name) {
  const auto a = real_array(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != R) fail(name, R == 2 ? "must be a point (x, y)" : "must be a point (x, y, z)");
  return Eigen::Map<const Eigen::Matrix<double, R, 1>>(a.data());
}

/// A point argument (x, y, z); ValueError naming it otherwise.
inline Eigen::Vector3d point3_arg(const py::object& obj, const char* name) { return point_arg<3>(obj, name); }

/// A real number argument (an int or a float, not a bool); ValueError naming it otherwise.
double number_arg(const py::object& value, const char* name);

/// Points (k, R) as the R x k matrix of their columns: k >= 1, finite; ValueError naming `name` ("must be
/// `shape`") otherwise.
template <int R>
Eigen::Matrix<double, R, Eigen::Dynamic> points_arg(const py::object& obj, const char* name, const std::string& shape) {
  const auto a = real_array(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != R || a.shape(0) < 1) fail(name, "must be " + shape);
  Eigen::Matrix<double, R, Eigen::Dynamic> p =
      Eigen::Map<const Eigen::Matrix<double, R, Eigen::Dynamic>>(a.data(), R, static_cast<Index>(a.shape(0)));
  if (!p.allFinite()) fail(name, "must be finite");
  return p;
}

/// Converts an array argument to the C-contiguous array of the given complex type; ValueError naming the
/// argument when numpy cannot convert it (strings, objects), instead of a null array used later.
template <class T>
CArray<T> as_array(const py::array& a, const std::string& name = "array") {
  CArray<T> c = a ? CArray<T>::ensure(a) : CArray<T>();
  if (!c)
    fail(name, std::string("must be a numeric array") +
                   (a ? " (got dtype " + std::string(py::str(a.dtype())) + ")" : ""));
  return c;
}

/// An integer argument taken as the Python object it is and converted in the function body, so that a
/// bad one (a float, a string, a bool, out of range, -1 for a seed) is a ValueError naming it, not
/// pybind11's list of overloads. Python ints, numpy integers and anything with __index__ convert.
struct IntArg {
  py::object value;
};
/// The integer in [lo, hi], or ValueError naming the argument.
Index to_index(const IntArg& a, const std::string& name, Index lo, Index hi);
/// A seed: an integer in 0 .. 2^64 - 1, or ValueError naming the argument.
std::uint64_t to_seed(const IntArg& a, const std::string& name);

}  // namespace cmlarm::py_bind

namespace pybind11::detail {
template <>
struct type_caster<cmlarm::py_bind::IntArg> {
  PYBIND11_TYPE_CASTER(cmlarm::py_bind::IntArg, const_name("int"));
  bool load(handle src, bool) {
    value.value = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const cmlarm::py_bind::IntArg& v, return_value_policy, handle) { return v.value.inc_ref(); }
};
}  // namespace pybind11::detail

namespace cmlarm::py_bind {

void init_hypervector(py::module_& m);
void init_fpe(py::module_& m);
void init_cml(py::module_& m);
void init_factorize(py::module_& m);
void init_arm(py::module_& m);
void init_rotating_base(py::module_& m);
void init_scene(py::module_& m);
void init_scene3d(py::module_& m);

}  // namespace cmlarm::py_bind
