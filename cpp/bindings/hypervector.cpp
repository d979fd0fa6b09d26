// Binding section for hypervector.hpp.
#include "common.hpp"

namespace cmlarm::py_bind {

namespace {

/// Shared shape for the elementwise binary operations bind / unbind: the result is written
/// straight into a new numpy array of the inputs' shape.
template <class Op>
py::array elementwise(const py::array& a, const py::array& b, const char* name_a, const char* name_b, Op op) {
  const Dtype t = promote(dtype_of(a, name_a), dtype_of(b, name_b));
  if (a.ndim() != b.ndim() || !std::equal(a.shape(), a.shape() + a.ndim(), b.shape()))
    fail(name_b, "has a different shape from " + std::string(name_a));
  return dispatch(t, [&](auto tag) -> py::array {
    using T = decltype(tag);
    const auto ca = as_array<T>(a), cb = as_array<T>(b);
    const auto ma = columns<T>(ca, name_a), mb = columns<T>(cb, name_b);
    py::array_t<T> out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
    Eigen::Map<Matrix<T>> view(out.mutable_data(), ma.rows(), ma.cols());
    {
      py::gil_scoped_release release;
      op(ma, mb, view, tag);
    }
    return std::move(out);
  });
}

template <class T>
double sim_pair(const py::array& a, const py::array& b, bool magnitude) {
  const auto ca = as_array<T>(a), cb = as_array<T>(b);
  const auto va = vector<T>(ca, "a"), vb = vector<T>(cb, "b");
  require_finite(va, "a");  // a NaN would otherwise come back as the similarity
  require_finite(vb, "b");
  return magnitude ? similarity_magnitude<T>(va, vb) : similarity<T>(va, vb);
}

}  // namespace

void init_hypervector(py::module_& m) {
  py::class_<Rng>(m, "Rng", "xoshiro256** seeded by SplitMix64: the same numbers for a seed on every machine.")
      .def(py::init([](const IntArg& seed) { return Rng(to_seed(seed, "seed")); }), py::arg("seed") = 0)
      .def("next_u64", &Rng::next, "The next 64-bit draw.")
      .def("uniform", &Rng::uniform, "A float in [0, 1): (next_u64() >> 11) * 2**-53.")
      .def("below", [](Rng& r, long long n) {
            require_positive_count(n, "n");
            return r.below(static_cast<std::uint64_t>(n));
          }, py::arg("n"), "An integer uniform in [0, n).");

  m.def("random_phasors", [](const IntArg& d_arg, py::object n, const IntArg& seed_arg, py::object dtype) -> py::array {
        const Index d = to_index(d_arg, "d", 1, kMaxDim);
        const bool one = n.is_none();
        const Index count = one ? 1 : to_index(IntArg{n}, "n", 1, std::numeric_limits<Index>::max());
        const std::uint64_t seed = to_seed(seed_arg, "seed");
        return dispatch(parse_dtype(dtype), [&](auto tag) -> py::array {
          using T = decltype(tag);
          return to_numpy(random_phasors<T>(d, count, seed), one);
        });
      }, py::arg("d"), py::arg("n") = py::none(), py::arg("seed") = 0, py::arg("dtype") = "complex64",
      "Random phasors exp(j 2 pi U): shape (d,) when n is None, else (n, d).");

  m.def("bind", [](const py::array& a, const py::array& b) {
        return elementwise(a, b, "a", "b", [](const auto& x, const auto& y, auto& out, auto tag) {
          using T = decltype(tag);
          cmlarm::bind_into<T>(x, y, out);
        });
      }, py::arg("a"), py::arg("b"), "Elementwise product a * b (same shape, (d,) or (N, d)).");

  m.def("unbind", [](const py::array& p, const py::array& a) {
        return elementwise(p, a, "p", "a", [](const auto& x, const auto& y, auto& out, auto tag) {
          using T = decltype(tag);
          cmlarm::unbind_into<T>(x, y, out);
        });
      }, py::arg("p"), py::arg("a"), "p * conj(a): recovers b from p = bind(a, b).");

  m.def("bundle", [](const py::array& vectors) -> py::array {
        return dispatch(dtype_of(vectors, "vectors"), [&](auto tag) -> py::array {
          using T = decltype(tag);
          const auto c = as_array<T>(vectors);
          return to_numpy(bundle<T>(rows<T>(c, "vectors")), true);
        });
      }, py::arg("vectors"), "Sum of the rows of an (N, d) array: (d,).");

  m.def("normalize", [](const py::array& a) -> py::array {
        return dispatch(dtype_of(a, "a"), [&](auto tag) -> py::array {
          using T = decltype(tag);
          const auto c = as_array<T>(a, "a");
          const auto m = columns<T>(c, "a");
          require_finite(m, "a");
          return to_numpy(normalize<T>(m), a.ndim() == 1);
        });
      }, py::arg("a"), "a / |a| elementwise; an element 0 becomes 1.");

  m.def("similarity", [](const py::array& a, const py::array& b) {
        return dispatch(promote(dtype_of(a, "a"), dtype_of(b, "b")), [&](auto tag) {
          return sim_pair<decltype(tag)>(a, b, false);
        });
      }, py::arg("a"), py::arg("b"), "Re(a^H b) / d.");

  m.def("similarity_magnitude", [](const py::array& a, const py::array& b) {
        return dispatch(promote(dtype_of(a, "a"), dtype_of(b, "b")), [&](auto tag) {
          return sim_pair<decltype(tag)>(a, b, true);
        });
      }, py::arg("a"), py::arg("b"), "|a^H b| / d.");

  m.def("similarity_all", [](const py::array& query, const py::array& vectors, bool magnitude) {
        return dispatch(promote(dtype_of(query, "query"), dtype_of(vectors, "vectors")), [&](auto tag) {
          using T = decltype(tag);
          const auto cq = as_array<T>(query);
          const auto cm = as_array<T>(vectors);
          const auto q = vector<T>(cq, "query");
          const auto mm = rows<T>(cm, "vectors");
          require_finite(q, "query");
          require_finite(mm, "vectors");
          Eigen::VectorXd s;
          {
            py::gil_scoped_release release;
            s = similarity_all<T>(q, mm, magnitude);
          }
          return to_numpy(s);
        });
      }, py::arg("query"), py::arg("vectors"), py::arg("magnitude") = false,
      "Similarity of query (d,) against every row of vectors (n, d): (n,). Real part, or modulus.");

  py::class_<Match>(m, "Match", "The outcome of cleanup: best index, its similarity, and whether it reached the threshold.")
      .def_readonly("index", &Match::index)
      .def_readonly("similarity", &Match::similarity)
      .def_readonly("found", &Match::found)
      .def("__bool__", [](const Match& r) { return r.found; })
      .def("__repr__", [](const Match& r) {
        return "Match(index=" + show(r.index) + ", similarity=" + show(r.similarity) +
               ", found=" + (r.found ? "True" : "False") + ")";
      });

  m.def("cleanup", [](const py::array& query, const py::array& vectors, double threshold, bool magnitude) {
        return dispatch(promote(dtype_of(query, "query"), dtype_of(vectors, "vectors")), [&](auto tag) {
          using T = decltype(tag);
          const auto cq = as_array<T>(query);
          const auto cm = as_array<T>(vectors);
          const auto q = vector<T>(cq, "query");
          const auto mm = rows<T>(cm, "vectors");
          require_finite(q, "query");
          require_finite(mm, "vectors");
          return cleanup<T>(q, mm, threshold, magnitude);
        });
      }, py::arg("query"), py::arg("vectors"), py::arg("threshold"), py::arg("magnitude") = false,
      "Eq. 6: the row of vectors most similar to query; Match.found is False below threshold.");
}

}  // namespace cmlarm::py_bind
