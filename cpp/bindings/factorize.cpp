// Binding section for factorize.hpp. Python sees complex64 codebooks only (see README: the scalar story).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "common.hpp"

#include "cmlarm/factorize.hpp"

#include <cmath>
#include <optional>

namespace cmlarm::py_bind {

namespace {

Method parse_method(const std::string& s) {
  if (s == "resonator") return Method::Resonator;
  if (s == "hopfield") return Method::Hopfield;
  if (s == "exhaustive") return Method::Exhaustive;
  fail("method", "is '" + s + "'; use 'resonator', 'hopfield' or 'exhaustive'");
}
Order parse_order(const std::string& s) {
  if (s == "sequential") return Order::Sequential;
  if (s == "synchronous") return Order::Synchronous;
  fail("order", "is '" + s + "'; use 'sequential' or 'synchronous'");
}
Projection parse_projection(const std::string& s) {
  if (s == "adjoint") return Projection::Adjoint;
  if (s == "pinv") return Projection::Pinv;
  fail("projection", "is '" + s + "'; use 'adjoint' or 'pinv'");
}
std::string name_of(Method m) {
  return m == Method::Resonator ? "resonator" : m == Method::Hopfield ? "hopfield" : "exhaustive";
}
std::string name_of(Order o) { return o == Order::Sequential ? "sequential" : "synchronous"; }
std::string name_of(Projection p) { return p == Projection::Adjoint ? "adjoint" : "pinv"; }
std::string name_of(Acceptance a) { return a == Acceptance::Real ? "real" : "magnitude"; }

}  // namespace

Acceptance parse_acceptance(const std::string& s) {
  if (s == "real") return Acceptance::Real;
  if (s == "magnitude") return Acceptance::Magnitude;
  fail("acceptance", "is '" + s + "'; use 'real' or 'magnitude'");
}
py::dict config_dict(const FactorizeConfig& c) {
  py::dict d;
  d["method"] = name_of(c.method);
  d["order"] = name_of(c.order);
  d["projection"] = name_of(c.projection);
  d["max_iterations"] = c.max_iterations;
  d["check_every"] = c.check_every;
  d["beta"] = c.beta;
  d["beta_start"] = c.beta_start;
  d["anneal_iterations"] = c.anneal_iterations;
  d["hopfield_converged"] = c.hopfield_converged;
  d["max_inits"] = c.max_inits;
  d["threshold"] = c.threshold;
  d["threshold_step"] = c.threshold_step;
  d["threshold_floor"] = c.threshold_floor;
  d["acceptance"] = name_of(c.acceptance);
  d["randomize_probability"] = c.randomize_probability;
  d["seed"] = c.seed;
  d["trace"] = c.trace;
  d["parallel"] = c.parallel;
  d["budget"] = c.budget;
  d["deadline"] = std::isfinite(c.deadline) ? py::object(py::float_(c.deadline)) : py::object(py::none());
  d["exhaustive_limit"] = c.exhaustive_limit;
  d["readout_every_iteration"] = c.readout_every_iteration;
  d["polish"] = c.polish;
  d["polish_candidates"] = c.polish_candidates;
  d["decode_unbound"] = c.decode_unbound;
  d["ridge"] = c.ridge;
  return d;
}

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

  m.def("factorize", [](const B& books, const py::array& p, const FactorizeConfig& config,
                        const std::vector<Index>& current, const py::object& admissible) {
          const Vector<T> pv = target_arg<T>(p, "p");
          const Admissible check = python_admissible(admissible);
          py::gil_scoped_release release;  // a Python `admissible` takes the GIL back for each call
          return factorize<T>(books, pv, config, current, check);
        }, py::arg("codebooks"), py::arg("p"), py::arg("config") = FactorizeConfig{},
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
        }, py::arg("codebooks"), py::arg("targets"), py::arg("config") = FactorizeConfig{}, py::arg("threads") = 0,
        py::arg("current") = std::vector<std::vector<Index>>{},
        "Factorize every row of targets (N, d); target i uses seed config.seed + i.");
  m.def("factorize_solutions", [](const B& books, const py::array& p, const IntArg& inits_arg, const FactorizeConfig& config,
                                  const std::vector<Index>& current) {
          const Index inits = to_index(inits_arg, "inits", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
          const Vector<T> pv = target_arg<T>(p, "p");
          py::gil_scoped_release release;
          return factorize_solutions<T>(books, pv, inits, config, current);
        }, py::arg("codebooks"), py::arg("p"), py::arg("inits") = 20, py::arg("config") = FactorizeConfig{},
        py::arg("current") = std::vector<Index>{},
        "Run `inits` initializations at the config's threshold; the distinct accepted configurations.");
  m.def("exhaustive_search", [](const B& books, const py::array& p, double threshold, const std::string& acceptance) {
          const Vector<T> pv = target_arg<T>(p, "p");
          const Acceptance a = parse_acceptance(acceptance);
          py::gil_scoped_release release;
          return exhaustive_search<T>(books, pv, threshold, a);
        }, py::arg("codebooks"), py::arg("p"), py::arg("threshold") = 0.99, py::arg("acceptance") = "real",
        "The best configuration over the full product of the codebooks, and how many reach threshold.");
}

}  // namespace

void init_factorize(py::module_& m) {
  const FactorizeConfig def{};  // the one source of every default
  py::class_<FactorizeConfig>(m, "FactorizeConfig", "Factorizer settings; defaults are the paper's values.")
      .def(py::init([](const std::string& method, const std::string& order, const std::string& projection,
                       const IntArg& max_iterations, const IntArg& check_every,
                       double beta, double hopfield_converged, const IntArg& max_inits, double threshold, double threshold_step,
                       double threshold_floor, const std::string& acceptance, double randomize_probability,
                       const IntArg& seed, bool trace, const IntArg& parallel, const IntArg& budget, double deadline,
                       double exhaustive_limit, bool readout_every_iteration, bool polish, const IntArg& polish_candidates, bool decode_unbound, double beta_start,
                       const IntArg& anneal_iterations, double ridge) {
             FactorizeConfig c;
             c.method = parse_method(method);
             c.order = parse_order(order);
             c.projection = parse_projection(projection);
             c.max_iterations = to_index(max_iterations, "max_iterations", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             c.check_every = to_index(check_every, "check_every", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             c.beta = beta;
             c.hopfield_converged = hopfield_converged;
             c.max_inits = to_index(max_inits, "max_inits", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             c.threshold = threshold;
             c.threshold_step = threshold_step;
             c.threshold_floor = threshold_floor;
             c.acceptance = parse_acceptance(acceptance);
             c.randomize_probability = randomize_probability;
             c.seed = to_seed(seed, "seed");
             c.trace = trace;
             c.parallel = to_index(parallel, "parallel", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             c.budget = to_index(budget, "budget", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             c.deadline = deadline;
             c.exhaustive_limit = exhaustive_limit;
             c.readout_every_iteration = readout_every_iteration;
             c.polish = polish;
             c.decode_unbound = decode_unbound;
             c.beta_start = beta_start;
             c.ridge = ridge;
             c.anneal_iterations = to_index(anneal_iterations, "anneal_iterations", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             c.polish_candidates = to_index(polish_candidates, "polish_candidates", std::numeric_limits<Index>::min(), std::numeric_limits<Index>::max());
             check_config(c);
             return c;
           }),
           py::arg("method") = name_of(def.method), py::arg("order") = name_of(def.order),
           py::arg("projection") = name_of(def.projection), py::arg("max_iterations") = def.max_iterations,
           py::arg("check_every") = def.check_every, py::arg("beta") = def.beta,
           py::arg("hopfield_converged") = def.hopfield_converged, py::arg("max_inits") = def.max_inits,
           py::arg("threshold") = def.threshold, py::arg("threshold_step") = def.threshold_step,
           py::arg("threshold_floor") = def.threshold_floor, py::arg("acceptance") = name_of(def.acceptance),
           py::arg("randomize_probability") = def.randomize_probability, py::arg("seed") = def.seed,
           py::arg("trace") = def.trace, py::arg("parallel") = def.parallel, py::arg("budget") = def.budget,
           py::arg("deadline") = def.deadline, py::arg("exhaustive_limit") = def.exhaustive_limit,
           py::arg("readout_every_iteration") = def.readout_every_iteration, py::arg("polish") = def.polish,
           py::arg("polish_candidates") = def.polish_candidates, py::arg("decode_unbound") = def.decode_unbound,
           py::arg("beta_start") = def.beta_start, py::arg("anneal_iterations") = def.anneal_iterations,
           py::arg("ridge") = def.ridge)
      .def_property_readonly("method", [](const FactorizeConfig& c) { return name_of(c.method); })
      .def_property_readonly("order", [](const FactorizeConfig& c) { return name_of(c.order); })
      .def_property_readonly("acceptance", [](const FactorizeConfig& c) { return name_of(c.acceptance); })
      .def_property_readonly("projection", [](const FactorizeConfig& c) { return name_of(c.projection); })
      .def_readonly("max_iterations", &FactorizeConfig::max_iterations)
      .def_readonly("check_every", &FactorizeConfig::check_every)
      .def_readonly("beta", &FactorizeConfig::beta)
      .def_readonly("hopfield_converged", &FactorizeConfig::hopfield_converged)
      .def_readonly("max_inits", &FactorizeConfig::max_inits)
      .def_readonly("threshold", &FactorizeConfig::threshold)
      .def_readonly("threshold_step", &FactorizeConfig::threshold_step)
      .def_readonly("threshold_floor", &FactorizeConfig::threshold_floor)
      .def_readonly("randomize_probability", &FactorizeConfig::randomize_probability)
      .def_readonly("seed", &FactorizeConfig::seed)
      .def_readonly("trace", &FactorizeConfig::trace)
      .def_readonly("parallel", &FactorizeConfig::parallel)
      .def_readonly("budget", &FactorizeConfig::budget)
      .def_readonly("deadline", &FactorizeConfig::deadline)
      .def_readonly("exhaustive_limit", &FactorizeConfig::exhaustive_limit)
      .def_readonly("readout_every_iteration", &FactorizeConfig::readout_every_iteration)
      .def_readonly("polish", &FactorizeConfig::polish)
      .def_readonly("polish_candidates", &FactorizeConfig::polish_candidates)
      .def_readonly("decode_unbound", &FactorizeConfig::decode_unbound)
      .def_readonly("beta_start", &FactorizeConfig::beta_start)
      .def_readonly("anneal_iterations", &FactorizeConfig::anneal_iterations)
      .def_readonly("ridge", &FactorizeConfig::ridge)
      .def("to_dict", py::overload_cast<const FactorizeConfig&>(&config_dict), "A JSON-able record of the settings.");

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

  m.def("closest_configuration", &closest_configuration, py::arg("candidates"), py::arg("current"), py::arg("sizes"),
        py::arg("ring"), "Position of the candidate with the least total index change from current (-1 if none).");
}

}  // namespace cmlarm::py_bind
