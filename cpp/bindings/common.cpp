#include "common.hpp"

namespace cmlarm::py_bind {

Dtype parse_dtype(const py::object& dtype, const std::string& name) {
  py::dtype dt;
  try {
    dt = py::dtype::from_args(dtype);
  } catch (const py::error_already_set&) {
    fail(name, "is " + std::string(py::str(dtype)) + ", not a dtype; use complex64 or complex128");
  }
  if (dt.is(py::dtype::of<c64>()) || dt.equal(py::dtype::of<c64>())) return Dtype::c64;
  if (dt.equal(py::dtype::of<c128>())) return Dtype::c128;
  fail(name, "is " + std::string(py::str(dt)) + "; use complex64 or complex128");
}

Dtype dtype_of(const py::array& a, const std::string& name) {
  const py::dtype dt = a.dtype();
  if (dt.equal(py::dtype::of<c64>())) return Dtype::c64;
  if (dt.equal(py::dtype::of<c128>())) return Dtype::c128;
  fail(name, "has dtype " + std::string(py::str(dt)) +
                 "; hypervectors are complex64 or complex128 (convert with .astype(np.complex64))");
}

py::array_t<double> to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  Eigen::Map<Eigen::VectorXd>(out.mutable_data(), v.size()) = v;
  return out;
}

namespace {
py::object as_python_int(const IntArg& a, const std::string& name) {
  PyObject* o = a.value.ptr();
  if (!o || PyBool_Check(o) || PyFloat_Check(o) || !PyIndex_Check(o))
    fail(name, "must be an integer, got " + std::string(py::repr(a.value)));
  PyObject* i = PyNumber_Index(o);
  if (!i) {
    PyErr_Clear();
    fail(name, "must be an integer, got " + std::string(py::repr(a.value)));
  }
  return py::reinterpret_steal<py::object>(i);
}
}  // namespace

Index to_index(const IntArg& a, const std::string& name, Index lo, Index hi) {
  const py::object i = as_python_int(a, name);
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0 || v < lo || v > hi)
    fail(name, "is " + std::string(py::str(i)) + "; must be in " + show(lo) + ".." + show(hi));
  return static_cast<Index>(v);
}

std::uint64_t to_seed(const IntArg& a, const std::string& name) {
  const py::object i = as_python_int(a, name);
  const unsigned long long v = PyLong_AsUnsignedLongLong(i.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    fail(name, "is " + std::string(py::str(i)) + "; a seed is an integer in 0..18446744073709551615");
  }
  return static_cast<std::uint64_t>(v);
}

CArray<double> real_array(const py::object& obj) {
  const py::array raw = py::array::ensure(obj);
  if (!raw || raw.dtype().kind() == 'b') return CArray<double>();
  return CArray<double>::ensure(raw);
}

double number_arg(const py::object& value, const char* name) {
  PyObject* o = value.ptr();
  const bool boolean = PyBool_Check(o) || (py::hasattr(value, "dtype") && py::str(value.attr("dtype").attr("kind")).cast<std::string>() == "b");
  if (boolean || PyUnicode_Check(o) || PyBytes_Check(o) || !PyNumber_Check(o))
    fail(name, "is " + std::string(py::repr(value)) + "; must be a number");
  const double v = PyFloat_AsDouble(o);
  if (PyErr_Occurred()) {  // an int too large for a float, a complex
    PyErr_Clear();
    fail(name, "is " + std::string(py::repr(value)).substr(0, 40) + "; must be a real number a float holds");
  }
  return v;
}

}  // namespace cmlarm::py_bind
