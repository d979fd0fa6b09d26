// Binding section for fpe.hpp.
#include "common.hpp"

#include "cmlarm/cml.hpp"
#include "cmlarm/fpe.hpp"

namespace cmlarm::py_bind {

namespace {

/// Points as an (N, axes) or (axes,) float array -> axes x N columns over the same memory.
Eigen::Map<const Eigen::MatrixXd> point_columns(const CArray<double>& a, const std::string& name) {
  if (a.ndim() == 1) return {a.data(), static_cast<Index>(a.shape(0)), 1};
  if (a.ndim() == 2) return {a.data(), static_cast<Index>(a.shape(1)), static_cast<Index>(a.shape(0))};
  fail(name, "has " + show(a.ndim()) + " dimensions; expected a point (axes,) or points (N, axes)");
}

CArray<double> as_points(const py::object& points, const std::string& name) {
  py::array raw = py::array::ensure(points);
  if (!raw) fail(name, "is not array-like");
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    fail(name, "has dtype " + std::string(py::str(raw.dtype())) + "; coordinates must be real numbers");
  return CArray<double>::ensure(raw);
}

}  // namespace

void init_fpe(py::module_& m) {
  py::class_<Encoder>(m, "Encoder",
                      "Fractional power encoder (Eq. 7-8): one random phasor base per axis, p = x^(a/L) y^(b/L).")
      .def(py::init([](const IntArg& d, const IntArg& axes, const IntArg& seed, double bandwidth) {
             return Encoder(to_index(d, "d", 1, kMaxDim), static_cast<int>(to_index(axes, "axes", 1, 1024)),
                            to_seed(seed, "seed"), bandwidth);
           }), py::arg("d") = 1024, py::arg("axes") = 2,
           py::arg("seed") = 0, py::arg("bandwidth") = 1.0)
      .def_property_readonly("d", &Encoder::dim)
      .def_property_readonly("axes", &Encoder::axes)
      .def_property_readonly("seed", &Encoder::seed)
      .def_property_readonly("bandwidth", &Encoder::bandwidth)
      .def_property_readonly("phases", [](const Encoder& e) {
        // (axes, d): row k is U for axis k.
        py::array_t<double> out({static_cast<py::ssize_t>(e.axes()), static_cast<py::ssize_t>(e.dim())});
        Eigen::Map<Eigen::MatrixXd>(out.mutable_data(), e.dim(), e.axes()) = e.phases();
        return out;
      }, "U of Eq. 7, shape (axes, d).")
      .def("bases", [](const Encoder& e, py::object dtype) -> py::array {
        return dispatch(parse_dtype(dtype), [&](auto tag) -> py::array {
          return to_numpy(e.bases<decltype(tag)>(), false);
        });
      }, py::arg("dtype") = "complex64", "The base vectors, shape (axes, d).")
      .def("encode", [](const Encoder& e, const py::object& points, py::object dtype) -> py::array {
        const auto c = as_points(points, "points");
        const auto cols = point_columns(c, "points");
        const bool one = c.ndim() == 1;
        return dispatch(parse_dtype(dtype), [&](auto tag) -> py::array {
          using T = decltype(tag);
          // encode_into checks the points (axes, emptiness, finiteness) before any work.
          py::array_t<T> out = one ? py::array_t<T>({static_cast<py::ssize_t>(e.dim())})
                                   : py::array_t<T>({static_cast<py::ssize_t>(cols.cols()),
                                                     static_cast<py::ssize_t>(e.dim())});
          Eigen::Map<Matrix<T>> view(out.mutable_data(), e.dim(), cols.cols());
          {
            py::gil_scoped_release release;
            e.encode_into<T>(cols, view);
          }
          return out;
        });
      }, py::arg("points"), py::arg("dtype") = "complex64",
      "Encode a point (axes,) -> (d,), or points (N, axes) -> (N, d), with no Python loop.")
      .def("kernel", [](const Encoder& e, const py::object& delta) {
        const auto c = as_points(delta, "delta");
        if (c.ndim() != 1) fail("delta", "must be one displacement of shape (axes,)");
        return e.kernel(Eigen::Map<const Eigen::VectorXd>(c.data(), c.shape(0)));
      }, py::arg("delta"), "Expected similarity of two encoded points at displacement delta.")
      .def("__repr__", [](const Encoder& e) {
        return "Encoder(d=" + show(e.dim()) + ", axes=" + show(e.axes()) + ", seed=" + show(e.seed()) +
               ", bandwidth=" + show(e.bandwidth()) + ")";
      });

  m.def("circular_states", [](const IntArg& d_arg, const IntArg& m_arg, const IntArg& seed_arg, bool literal,
                              py::object dtype) -> py::array {
        const Index d = to_index(d_arg, "d", 1, kMaxDim), m_states = to_index(m_arg, "m", 2, kMaxNodes);
        const std::uint64_t seed = to_seed(seed_arg, "seed");
        return dispatch(parse_dtype(dtype), [&](auto tag) -> py::array {
          return to_numpy(circular_states<decltype(tag)>(d, m_states, seed, literal), false);
        });
      }, py::arg("d"), py::arg("m"), py::arg("seed") = 0, py::arg("literal") = false,
      py::arg("dtype") = "complex64",
      "m circular states (Eq. 21-22), shape (m, d); row k - 1 is s_k. See fpe.hpp for literal.");

  m.def("circular_step", [](const py::array& states) -> py::array {
        return dispatch(dtype_of(states, "states"), [&](auto tag) -> py::array {
          using T = decltype(tag);
          const auto c = as_array<T>(states, "states");
          return to_numpy(circular_step<T>(rows<T>(c, "states")), true);
        });
      }, py::arg("states"), "The forward action binding s_k to s_{k+1}: (d,).");
}

}  // namespace cmlarm::py_bind
