// Binding section for factorize.hpp. Python sees complex64 codebooks only (see README: the scalar story).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "factorize_settings.hpp"

#include "cmlarm/factorize.hpp"
#include "cmlarm/local_search.hpp"

#include <cmath>
#include <optional>

namespace cmlarm::py_bind {

namespace {
py::dict result_dict(const FactorizeResult& r) {
  py::dict d;
  d["indices"] = r.indices;
  d["similarity"] = r.similarity;
  d["similarity_real"] = r.similarity_real;
  d["similarity_magnitude"] = r.similarity_magnitude;
  d["threshold"] = r.threshold;
  d["inits"] = r.inits;
  d["iterations"] = r.iterations;
  d["first_init_iterations"] = r.first_init_iterations;
  d["converged"] = r.converged;
  d["first_init"] = r.first_init;
  d["first_round"] = r.first_round;
  d["rounds"] = r.rounds;
  d["polished"] = r.polished;
  d["reason"] = r.reason;
  d["factor_similarities"] = r.factor_similarities;
  return d;
}

template <class T>
Vector<T> target_arg(const py::array& a, const char* name) {
  const auto c = as_array<T>(a, name);
  return vector<T>(c, name);
}

/// A Python callable admissible(indices) -> bool as an Admissible (it takes the GIL for each call; it lives as
/// long as the binding's call that made it). None: no check. Anything but a bool back is a TypeError naming it.
Admissible python_admissible(const py::object& f) {
  if (f.is_none()) return {};
  if (!PyCallable_Check(f.ptr())) throw py::type_error("admissible: must be callable or None, got " + std::string(py::repr(f)));
  PyObject* fp = f.ptr();
  return [fp](const std::vector<Index>& idx) {
    py::gil_scoped_acquire gil;
    const py::object r = py::reinterpret_borrow<py::object>(fp)(py::cast(idx));
    const py::object np_bool = py::module_::import("numpy").attr("bool_");
    if (!PyBool_Check(r.ptr()) && !py::isinstance(r, np_bool))
      throw py::type_error("admissible: must return a bool, got " + std::string(py::repr(r)));
    return r.cast<bool>();
  };
}

template <class T>
void bind_codebooks(py::module_& m, const char* name) {
  using B = Codebooks<T>;
  py::class_<B>(m, name, "Codebooks of possibly different sizes m_k, one (m_k, d) array each (no padding).")
      .def(py::init([](const std::vector<py::array>& books) {
             std::vector<Matrix<T>> mats;
             for (std::size_t k = 0; k < books.size(); ++k) {
               const std::string nm = "codebooks[" + show(k) + "]";
               dtype_of(books[k], nm);
               const auto c = as_array<T>(books[k], nm);
               if (c.ndim() != 2) fail(nm, "must be a 2-D array (m, d)");
               mats.push_back(rows<T>(c, nm));
             }
             return B(std::move(mats));
           }),
           py::arg("codebooks"))
      .def_property_readonly("d", &B::dim)
      .def_property_readonly("count", &B::count)
      .def_property_readonly("sizes", [](const B& b) {
        std::vector<Index> s;
        for (Index k = 0; k < b.count(); ++k) s.push_back(b.size(k));
        return s;
      })
      .def_property_readonly("configurations", &B::configurations)
      .def("book", [](const B& b, Index k) {
        if (k < 0 || k >= b.count()) fail("k", "is " + show(k) + "; codebooks are 0.." + show(b.count() - 1));
        return to_numpy(b[k], false);
      }, py::arg("k"), "Codebook k as (m_k, d).")
      .def("product", [](const B& b, const std::vector<Index>& idx) { return to_numpy(b.product(idx), true); },
           py::arg("indices"), "The product of one entry per codebook (Eq. 17).")
      .def("__len__", &B::count);
}

template <class T>
void bind_factorize_functions(py::module_& m) {
  using B = Codebooks<T>;
  m.def("factorize", [](const B& books, const py::array& p, const FactorizeConfig& config,
                        const std::vector<Index>& current, const py::object& admissible) {
          const Vector<T> pv = target_arg<T>(p, "p");
          const Admissible check = python_admissible(admissible);
          py::gil_scoped_release release;  // a Python `admissible` takes the GIL back for each call
          return factorize<T>(books, pv, config, current, check);
        }, py::arg("codebooks"), py::arg("p"), py::arg_v("config", FactorizeConfig{}, "FactorizeConfig()"),
        py::arg("current") = std::vector<Index>{}, py::arg("admissible") = py::none(),
        "Factorize p into one index per codebook with the restart and threshold-relaxation policy. "
        "admissible(indices) -> bool, if given, rejects configurations as if they missed the threshold.");
  m.def("factorize_batch", [](const B& books, const py::array& targets, const FactorizeConfig& config,
                              const IntArg& threads_arg, const std::vector<std::vector<Index>>& current) {
          const auto threads = static_cast<unsigned>(to_index(threads_arg, "threads", 0, 1024));
          const auto c = as_array<T>(targets, "targets");
          if (c.ndim() != 2) fail("targets", "must be (N, d)");
          const Matrix<T> t = rows<T>(c, "targets");
          py::gil_scoped_release release;
          return factorize_batch<T>(books, t, config, threads, current);
        }, py::arg("codebooks"), py::arg("targets"), py::arg_v("config", FactorizeConfig{}, "FactorizeConfig()"), py::arg("threads") = 0,
        py::arg("current") = std::vector<std::vector<Index>>{},
        "Factorize every row of targets (N, d); target i uses seed config.seed + i.");
  m.def("factorize_solutions", [](const B& books, const py::array& p, const IntArg& inits_arg, const FactorizeConfig& config,
                                  const std::vector<Index>& current) {
          const Index inits = to_index(inits_arg, "inits", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
          const Vector<T> pv = target_arg<T>(p, "p");
          py::gil_scoped_release release;
          return factorize_solutions<T>(books, pv, inits, config, current);
        }, py::arg("codebooks"), py::arg("p"), py::arg("inits") = 20, py::arg_v("config", FactorizeConfig{}, "FactorizeConfig()"),
        py::arg("current") = std::vector<Index>{},
        "Run `inits` initializations at the config's threshold; the distinct accepted configurations.");
  m.def("exhaustive_search", [](const B& books, const py::array& p, double threshold, const std::string& acceptance) {
          const Vector<T> pv = target_arg<T>(p, "p");
          const Acceptance a = parse_name<Acceptance>(acceptance, "acceptance");
          py::gil_scoped_release release;
          return exhaustive_search<T>(books, pv, threshold, a);
        }, py::arg("codebooks"), py::arg("p"), py::arg("threshold") = 0.99, py::arg("acceptance") = "real",
        "The best configuration over the full product of the codebooks, and how many reach threshold.");
}

/// The local factorization (local_search.hpp) and the state distances it works in.
void bind_local_search(py::module_& m) {
  bind_settings<LocalSearchConfig>(m);
  py::class_<Candidate>(m, "Candidate", "A scored configuration.")
      .def_readonly("indices", &Candidate::indices)
      .def_readonly("similarity", &Candidate::similarity)
      .def_readonly("steps", &Candidate::steps, "State steps from the current configuration.");
  py::class_<LocalSearchResult>(m, "LocalSearchResult", "What a local factorization found.")
      .def_readonly("accepted", &LocalSearchResult::accepted, "At the smallest radius that has any, best similarity first.")
      .def_readonly("radius", &LocalSearchResult::radius)
      .def_readonly("searched_radius", &LocalSearchResult::searched_radius)
      .def_readonly("scored", &LocalSearchResult::scored)
      .def_readonly("best", &LocalSearchResult::best, "The admissible configuration of highest similarity scored.")
      .def_readonly("timed_out", &LocalSearchResult::timed_out)
      .def_readonly("exhausted", &LocalSearchResult::exhausted);
  m.def("local_search", [](const Codebooks<c64>& books, const py::array& p, const std::vector<Index>& current,
                           const std::vector<bool>& ring, const LocalSearchConfig& config, const py::object& admissible) {
          const Vector<c64> pv = target_arg<c64>(p, "p");
          const Admissible check = python_admissible(admissible);
          py::gil_scoped_release release;
          return local_search<c64>(books, pv, current, ring, config, check);
        }, py::arg("codebooks"), py::arg("p"), py::arg("current"), py::arg("ring"),
        py::arg_v("config", LocalSearchConfig{}, "LocalSearchConfig()"), py::arg("admissible") = py::none(),
        "The configurations fewest state steps from current whose product clears config.threshold with p.");
  m.def("state_steps", &state_steps, py::arg("a"), py::arg("b"), py::arg("sizes"), py::arg("ring"),
        "State steps between two configurations, summed over factors (rings the shorter way).");
  m.def("largest_step", &largest_step, py::arg("a"), py::arg("b"), py::arg("sizes"), py::arg("ring"),
        "The largest single-factor change between two configurations.");
}

}  // namespace

void init_factorize(py::module_& m) {
  bind_settings<FactorizeConfig>(m);
  export_names<Method>(m);
  export_names<Order>(m);
  export_names<Projection>(m);
  export_names<Acceptance>(m);

  py::class_<FactorizeResult>(m, "FactorizeResult", "What a factorization achieved.")
      .def_readonly("indices", &FactorizeResult::indices)
      .def_readonly("similarity", &FactorizeResult::similarity)
      .def_readonly("similarity_real", &FactorizeResult::similarity_real)
      .def_readonly("similarity_magnitude", &FactorizeResult::similarity_magnitude)
      .def_readonly("threshold", &FactorizeResult::threshold)
      .def_readonly("inits", &FactorizeResult::inits)
      .def_readonly("iterations", &FactorizeResult::iterations)
      .def_readonly("first_init_iterations", &FactorizeResult::first_init_iterations)
      .def_readonly("converged", &FactorizeResult::converged)
      .def_readonly("first_init", &FactorizeResult::first_init)
      .def_readonly("first_round", &FactorizeResult::first_round)
      .def_readonly("rounds", &FactorizeResult::rounds)
      .def_readonly("polished", &FactorizeResult::polished)
      .def_readonly("reason", &FactorizeResult::reason)
      .def_readonly("factor_similarities", &FactorizeResult::factor_similarities)
      .def_readonly("accepted", &FactorizeResult::accepted,
                    "Every distinct admissible configuration decoded at the final threshold, the returned one first.")
      .def_property_readonly("trace", [](const FactorizeResult& r) {
        py::list out;
        for (const auto& t : r.trace) {
          py::array_t<double> a({static_cast<py::ssize_t>(t.rows()), static_cast<py::ssize_t>(t.cols())});
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a.mutable_data(), t.rows(), t.cols()) = t;
          out.append(a);
        }
        return out;
      }, "Per codebook, (iterations + 1, m_k) similarities of the last initialization (config.trace).")
      .def("to_dict", &result_dict, "A JSON-able record (without the trace).")
      .def("__repr__", [](const FactorizeResult& r) {
        return "FactorizeResult(indices=" + std::string(py::str(py::cast(r.indices))) + ", similarity=" +
               show(r.similarity) + ", inits=" + show(r.inits) + ", converged=" + (r.converged ? "True" : "False") + ")";
      });

  py::class_<ExhaustiveResult>(m, "ExhaustiveResult", "The exhaustive reference.")
      .def_readonly("indices", &ExhaustiveResult::indices)
      .def_readonly("similarity", &ExhaustiveResult::similarity)
      .def_readonly("configurations", &ExhaustiveResult::configurations)
      .def_readonly("above_threshold", &ExhaustiveResult::above_threshold);

  bind_codebooks<c64>(m, "Codebooks");
  bind_factorize_functions<c64>(m);
  bind_local_search(m);

  m.def("closest_configuration", &closest_configuration, py::arg("candidates"), py::arg("current"), py::arg("sizes"),
        py::arg("ring"), "Position of the candidate with the least total index change from current (-1 if none).");
}

}  // namespace cmlarm::py_bind
