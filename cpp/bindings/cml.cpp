// Binding section for cml.hpp. Python sees complex64 CMLs only (see README: the scalar story).
#include <pybind11/stl.h>

#include "cml_settings.hpp"
#include "common.hpp"

#include "cmlarm/cml.hpp"

namespace cmlarm::py_bind {

namespace {

std::vector<Edge> to_edges(const py::object& obj) {
  py::array raw = py::array::ensure(obj);
  if (!raw || (raw.size() > 0 && raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u'))
    fail("edges", "must be integer pairs (from, to), shape (e, 2)");
  const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(raw);
  if (a.ndim() != 2 || a.shape(1) != 2)
    fail("edges", "has shape " + std::string(py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()))))) + "; expected (e, 2)");
  std::vector<Edge> e(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) e[static_cast<std::size_t>(i)] = {a.at(i, 0), a.at(i, 1)};
  return e;
}

py::array_t<long long> from_edges(const std::vector<Edge>& edges) {
  py::array_t<long long> out({static_cast<py::ssize_t>(edges.size()), py::ssize_t{2}});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < edges.size(); ++i) w(i, 0) = edges[i].from, w(i, 1) = edges[i].to;
  return out;
}

Eigen::VectorXd to_angles(const py::object& obj, const char* name) {
  if (obj.is_none()) return {};
  const auto a = CArray<double>::ensure(py::array::ensure(obj));
  if (!a || a.ndim() != 1) fail(name, "must be a 1-D array of angles in radians");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

template <class T>
Matrix<T> states_arg(const py::array& a, const char* name) {
  if (dtype_of(a, name) != (std::is_same_v<T, c64> ? Dtype::c64 : Dtype::c128))
    fail(name, "has dtype " + std::string(py::str(a.dtype())) + "; this class takes " +
                   (std::is_same_v<T, c64> ? "complex64 (convert with .astype(numpy.complex64))" : "complex128"));
  const auto c = as_array<T>(a, name);
  return rows<T>(c, name);
}

template <class T>
void bind_plan(py::module_& m, const char* plan_name) {
  using P = Plan<T>;
  py::class_<P>(m, plan_name, "The outcome of CML planning: visited nodes, edges taken, status and reason.")
      .def_property_readonly("status", [](const P& p) { return std::string(to_string(p.status)); })
      .def_property_readonly("arrived", &P::arrived)
      .def_property_readonly("steps", &P::steps)
      .def_readonly("nodes", &P::nodes)
      .def_readonly("edges", &P::edges)
      .def_readonly("reason", &P::reason)
      .def_property_readonly("states", [](const P& p) -> py::object {
        if (p.states.size() == 0) return py::none();
        return to_numpy(p.states, false);
      }, "(steps + 1, d) predicted states, when keep_states was set; else None.")
      .def("__repr__", [](const P& p) {
        return std::string("Plan(status='") + to_string(p.status) + "', steps=" + show(p.steps()) + ")";
      });
}

template <class T>
void bind_cml_methods(py::class_<Cml<T>>& cls, const char* name) {
  using C = Cml<T>;
  cls.def("block_node", &C::block_node, py::arg("node"))
      .def("block_nodes", &C::block_nodes, py::arg("nodes"),
           "Blocks every node listed at once (one pseudo-inverse; block_node recomputes it per node). "
           "ValueError, blocking none, when any is out of range.")
      .def("set_blocked", &C::set_blocked, py::arg("nodes"), py::arg("edges"), py::arg("blocked") = true,
           "Blocks (or, blocked=False, unblocks) the nodes and edges listed at once (one pseudo-inverse). "
           "ValueError, changing none, when any is out of range.")
      .def("unblock_node", &C::unblock_node, py::arg("node"))
      .def("block_edge", &C::block_edge, py::arg("edge"))
      .def("unblock_edge", &C::unblock_edge, py::arg("edge"))
      .def("unblock_all", &C::unblock_all)
      .def("node_blocked", &C::node_blocked, py::arg("node"))
      .def("edge_blocked", &C::edge_blocked, py::arg("edge"))
      .def("edge_available", [](const C& c, Index e) {
        if (e < 0 || e >= c.num_edges()) fail("edge", "is " + show(e) + "; edges are 0.." + show(c.num_edges() - 1));
        return c.edge_available(e);
      }, py::arg("edge"))
      .def("locate", [](const C& c, const py::array& state, double threshold) {
        const auto a = as_array<T>(state, "state");
        return c.locate(vector<T>(a, "state"), threshold);
      }, py::arg("state"), py::arg("threshold") = 0.3, "Eq. 6 against the node states.")
      .def("nearest_node", &C::nearest_node, py::arg("angle"))
      .def("utility", [](const C& c, Index current, Index desired) {
        if (current < 0 || current >= c.num_nodes()) fail("current", "is " + show(current) + "; not a node");
        if (desired < 0 || desired >= c.num_nodes()) fail("desired", "is " + show(desired) + "; not a node");
        return to_numpy(c.utility(c.states().col(current), c.states().col(desired)));
      }, py::arg("current"), py::arg("desired"), "u = Re(A^+ (s_desired - s_current)) (Eq. 3), e entries.")
      .def("choose_edge", [](const C& c, Index current, Index desired) {
        if (desired < 0 || desired >= c.num_nodes()) fail("desired", "is " + show(desired) + "; not a node");
        return c.choose_edge(current, c.states().col(desired));
      }, py::arg("current"), py::arg("desired"), "One step (Eq. 3-4): the chosen edge, or -1.")
      .def("hops_from", &C::hops_from, py::arg("start"), "Breadth-first hop counts over available edges (-1 unreachable).")
      .def("plan", [](const C& c, const py::object& start, const py::object& goal, const PlanConfig& cfg) {
        const auto is_int = [](const py::object& o) { return !py::isinstance<py::array>(o) && PyIndex_Check(o.ptr()); };
        const bool by_index = is_int(start) && is_int(goal);
        if (by_index) {
          const Index s = to_index(IntArg{start}, "start", 0, c.num_nodes() - 1);
          const Index g = to_index(IntArg{goal}, "goal", 0, c.num_nodes() - 1);
          py::gil_scoped_release release;
          return c.plan(s, g, cfg);
        }
        if (is_int(start) || is_int(goal))
          fail("goal", "start and goal must both be node indices or both be state vectors");
        const auto sa = as_array<T>(py::array::ensure(start), "start");
        const auto ga = as_array<T>(py::array::ensure(goal), "goal");
        const auto sv = vector<T>(sa, "start");
        const auto gv = vector<T>(ga, "goal");
        py::gil_scoped_release release;
        return c.plan(sv, gv, cfg);
      }, py::arg("start"), py::arg("goal"), py::arg_v("config", PlanConfig{}, "PlanConfig()"),
      "Plan from start to goal: node indices, or (noisy) state vectors that are cleaned up first.")
      .def("__repr__", [name](const C& c) {
        return std::string(name) + "(d=" + show(c.dim()) + ", nodes=" + show(c.num_nodes()) + ", edges=" + show(c.num_edges()) + ")";
      });
}

template <class T>
void bind_cml(py::module_& m, const char* name, const char* plan_name) {
  using C = Cml<T>;
  bind_plan<T>(m, plan_name);
  py::class_<C> cls(m, name, "Cognitive map learner: node states S, actions A, gating G, pseudo-inverse A^+.");
  cls.def(py::init([](const py::array& states, const py::object& edges, const py::object& actions,
                       const py::object& node_angles) {
             Matrix<T> s = states_arg<T>(states, "states");
             auto e = to_edges(edges);
             auto ang = to_angles(node_angles, "node_angles");
             if (actions.is_none()) return C(std::move(s), std::move(e), std::move(ang));
             Matrix<T> a = states_arg<T>(py::array::ensure(actions), "actions");
             return C(std::move(s), std::move(a), std::move(e), std::move(ang));
           }),
           py::arg("states"), py::arg("edges"), py::arg("actions") = py::none(), py::arg("node_angles") = py::none(),
           "states (n, d); edges (e, 2) of (from, to); actions (e, d) or None for a_e = s_to - s_from (Eq. 2).")
      .def_property_readonly("d", &C::dim)
      .def_property_readonly("num_nodes", &C::num_nodes)
      .def_property_readonly("num_edges", &C::num_edges)
      .def_property_readonly("states", [](const C& c) { return to_numpy(c.states(), false); }, "(n, d)")
      .def_property_readonly("actions", [](const C& c) { return to_numpy(c.actions(), false); }, "(e, d)")
      .def_property_readonly("edges", [](const C& c) { return from_edges(c.edges()); }, "(e, 2)")
      .def_property_readonly("node_angles", [](const C& c) { return to_numpy(c.node_angles()); })
      .def_property_readonly("gating", [](const C& c) {
        const Eigen::MatrixXd g = c.gating();
        py::array_t<double> out({static_cast<py::ssize_t>(g.rows()), static_cast<py::ssize_t>(g.cols())});
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(), g.rows(), g.cols()) = g;
        return out;
      }, "(e, n): G[e, i] = 1 when edge e leaves node i and is available.")
      .def_property_readonly("pinv", [](const C& c) {
        // e x d in C++ (column-major) is (d, e) memory for numpy; return its transpose view as (e, d).
        return to_numpy(Matrix<T>(c.pinv().transpose()), false);
      }, "(e, d) pseudo-inverse A^+ of the full action matrix.");
  bind_cml_methods<T>(cls, name);
}

template <class T>
void bind_builders(py::module_& m, const char* suffix) {
  const std::string s(suffix);
  m.def(("ring_cml" + s).c_str(), [](const Encoder& e, const IntArg& m_arg, double radius, double offset) {
          return ring_cml<T>(e, to_index(m_arg, "m", 1, kMaxNodes), radius, offset);
        }, py::arg("encoder"), py::arg("m"), py::arg("radius") = 1.0,
        py::arg("offset") = 0.0, "Arm segment CML over a ring (Eq. 10-14): angles offset + 2 pi k / m.");
  m.def(("linear_cml" + s).c_str(), [](const Encoder& e, const IntArg& m_arg, double radius, double start, double stop) {
          return linear_cml<T>(e, to_index(m_arg, "m", 1, kMaxNodes), radius, start, stop);
        }, py::arg("encoder"), py::arg("m"), py::arg("radius"),
        py::arg("start"), py::arg("stop"), "Arm segment CML over a linear graph, m angles from start to stop.");
  m.def(("segment_cml" + s).c_str(), [](const Encoder& e, const py::object& angles, double radius, bool ring) {
          return segment_cml<T>(e, to_angles(angles, "angles"), radius, ring);
        }, py::arg("encoder"), py::arg("angles"), py::arg("radius"), py::arg("ring"),
        "Arm segment CML with the given node angles (FPE of r (cos, sin), Eq. 11-12).");
  m.def(("circular_cml" + s).c_str(), [](const IntArg& d, const IntArg& m_arg, const IntArg& seed, double offset,
                                         bool literal) {
          return circular_cml<T>(to_index(d, "d", 1, kMaxDim), to_index(m_arg, "m", 2, kMaxNodes), to_seed(seed, "seed"),
                                 offset, literal);
        }, py::arg("d"), py::arg("m"), py::arg("seed") = 0,
        py::arg("offset") = 0.0, py::arg("literal") = false,
        "Rotating-base CML with circular coding (Eq. 21-24) and its index-to-angle dictionary.");
  m.def(("learn_cml" + s).c_str(), [](Index n, const py::object& edges, Index d, Index walks, Index walk_length,
                                      Index epochs, double eta_q, double eta_v, double init_q, double init_v,
                                      std::uint64_t seed) {
          LearnConfig c;
          c.d = d, c.walks = walks, c.walk_length = walk_length, c.epochs = epochs;
          c.eta_q = eta_q, c.eta_v = eta_v, c.init_q = init_q, c.init_v = init_v, c.seed = seed;
          const auto e = to_edges(edges);
          py::gil_scoped_release release;
          return learn_cml<T>(n, e, c);
        }, py::arg("n"), py::arg("edges"), py::arg("d") = 1024, py::arg("walks") = 200, py::arg("walk_length") = 32,
        py::arg("epochs") = 40, py::arg("eta_q") = 0.1, py::arg("eta_v") = 0.01, py::arg("init_q") = 1.0,
        py::arg("init_v") = 0.1, py::arg("seed") = 0,
        "Train S and A from random walks by local prediction learning (Stöckl, Yang, Maass 2024).");
}

}  // namespace

void init_cml(py::module_& m) {
  bind_settings<PlanConfig>(m);
  bind_cml<c64>(m, "Cml", "Plan");
  bind_builders<c64>(m, "");
  m.def("ring_edges", [](Index mm) { return from_edges(ring_edges(mm)); }, py::arg("m"),
        "(2m, 2): k -> k+1 for every k, then k+1 -> k.");
  m.def("linear_edges", [](Index mm) { return from_edges(linear_edges(mm)); }, py::arg("m"),
        "The ring without the edges between the first and last node.");
  m.def("random_connected_graph", [](const IntArg& n, const IntArg& lo, const IntArg& hi, const IntArg& seed) {
        return from_edges(random_connected_graph(to_index(n, "n", 1, kMaxNodes), to_index(lo, "min_degree", 0, kMaxNodes),
                                                 to_index(hi, "max_degree", 0, kMaxNodes), to_seed(seed, "seed")));
      }, py::arg("n"), py::arg("min_degree") = 2, py::arg("max_degree") = 5, py::arg("seed") = 0,
      "A random connected undirected graph, each link as two directed edges.");
  m.def("bfs_hops", [](Index n, const py::object& edges, Index start) { return bfs_hops(n, to_edges(edges), start); },
        py::arg("n"), py::arg("edges"), py::arg("start"), "Breadth-first hop counts from start (-1 unreachable).");
  m.def("ring_angles", &ring_angles, py::arg("m"), py::arg("offset") = 0.0);
  m.def("range_angles", &range_angles, py::arg("m"), py::arg("start"), py::arg("stop"));
}

}  // namespace cmlarm::py_bind
