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

}  // namespace cmlarm::py_bind
