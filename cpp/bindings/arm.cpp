// Binding section for arm.hpp.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"

#include "cmlarm/arm.hpp"

namespace cmlarm::py_bind {

namespace {
py::array_t<double> points_rows(const Eigen::Matrix2Xd& m) {
  // 2 x N column-major is (N, 2) row-major memory.
  py::array_t<double> out({static_cast<py::ssize_t>(m.cols()), py::ssize_t{2}});
  Eigen::Map<Eigen::Matrix2Xd>(out.mutable_data(), 2, m.cols()) = m;
  return out;
}

Eigen::Vector2d point_arg(const py::object& obj, const char* name) {
  const auto a = CArray<double>::ensure(py::array::ensure(obj));
  if (!a || a.ndim() != 1 || a.shape(0) != 2) fail(name, "must be a point (x, y)");
  return {a.at(0), a.at(1)};
}
}  // namespace

void init_arm(py::module_& m) {
  py::class_<Segment>(m, "Segment", "One arm segment: length, m states, ring or linear range [start, start + span].")
      .def(py::init([](double length, Index states, bool ring, double start, double span) {
             Segment s;
             s.length = length, s.states = states, s.ring = ring, s.start = start, s.span = span;
             return s;
           }),
           py::arg("length") = 1.0, py::arg("states") = 19, py::arg("ring") = true, py::arg("start") = 0.0,
           py::arg("span") = 6.283185307179586)
      .def_readonly("length", &Segment::length)
      .def_readonly("states", &Segment::states)
      .def_readonly("ring", &Segment::ring)
      .def_readonly("start", &Segment::start)
      .def_readonly("span", &Segment::span);

  py::class_<ArmSpec>(m, "ArmSpec", "An arm: its segments, the shared FPE basis (d, seed, bandwidth), and its limits.")
      .def(py::init([](const std::vector<Segment>& segments, Index d, std::uint64_t seed, double bandwidth,
                       bool constrained, const std::string& name) {
             ArmSpec s;
             s.segments = segments, s.d = d, s.seed = seed, s.bandwidth = bandwidth, s.constrained = constrained, s.name = name;
             return s;
           }),
           py::arg("segments"), py::arg("d") = 1024, py::arg("seed") = 0, py::arg("bandwidth") = 1.0,
           py::arg("constrained") = false, py::arg("name") = "custom")
      .def_readonly("segments", &ArmSpec::segments)
      .def_readonly("d", &ArmSpec::d)
      .def_readonly("seed", &ArmSpec::seed)
      .def_readonly("bandwidth", &ArmSpec::bandwidth)
      .def_readonly("constrained", &ArmSpec::constrained)
      .def_readonly("name", &ArmSpec::name);

  m.def("preset", [](const std::string& name, Index d, std::uint64_t seed) {
        ArmSpec s = preset(name);
        s.d = d, s.seed = seed;
        return s;
      }, py::arg("name") = "paper", py::arg("d") = 1024, py::arg("seed") = 0,
      "A named arm: paper, uniform29, constrained, ring<N>.");
  m.def("preset_names", &preset_names);

  py::class_<Arm>(m, "Arm", "Segments with their CMLs over one shared encoder, forward kinematics and limits.")
      .def(py::init<ArmSpec>(), py::arg("spec"))
      .def_property_readonly("spec", &Arm::spec)
      .def_property_readonly("num_segments", &Arm::num_segments)
      .def_property_readonly("encoder", &Arm::encoder, py::return_value_policy::reference_internal)
      .def_property_readonly("codebooks", &Arm::codebooks, py::return_value_policy::reference_internal)
      .def_property_readonly("reach", &Arm::reach)
      .def_property_readonly("sizes", &Arm::sizes)
      .def("cml", py::overload_cast<Index>(&Arm::cml), py::arg("k"), py::return_value_policy::reference_internal)
      .def("angles", [](const Arm& a, const std::vector<Index>& i) { return to_numpy(a.angles(i)); }, py::arg("indices"))
      .def("joints", [](const Arm& a, const std::vector<Index>& i) { return points_rows(a.joints(i)); }, py::arg("indices"),
           "(n + 1, 2): base, joints, end effector.")
      .def("end_effector", [](const Arm& a, const std::vector<Index>& i) { return to_numpy(Eigen::VectorXd(a.end_effector(i))); },
           py::arg("indices"))
      .def("valid", &Arm::valid, py::arg("indices"))
      .def("violation", &Arm::violation, py::arg("indices"))
      .def("attainable", [](const Arm& a) { return points_rows(a.attainable()); }, "(prod m_k, 2), first segment's index slowest.")
      .def("valid_mask", [](const Arm& a) {
        const auto& v = a.valid_mask();
        py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
        std::copy(v.begin(), v.end(), out.mutable_data());
        return out;
      }, "Per configuration of attainable(): does it respect the limits?")
      .def("unflatten", &Arm::unflatten, py::arg("i"))
      .def("nearest_configuration", [](const Arm& a, const py::object& t) { return a.nearest_configuration(point_arg(t, "target")); },
           py::arg("target"));

  py::class_<ReachResult>(m, "ReachResult", "What one reach did.")
      .def_readonly("success", &ReachResult::success)
      .def_readonly("status", &ReachResult::status)
      .def_readonly("reason", &ReachResult::reason)
      .def_property_readonly("target", [](const ReachResult& r) { return to_numpy(Eigen::VectorXd(r.target)); })
      .def_readonly("start", &ReachResult::start)
      .def_readonly("indices", &ReachResult::indices)
      .def_readonly("factorization", &ReachResult::factorization)
      .def_readonly("attempts", &ReachResult::attempts)
      .def_readonly("used_nearest", &ReachResult::used_nearest)
      .def_readonly("segment_paths", &ReachResult::segment_paths)
      .def_readonly("trajectory", &ReachResult::trajectory)
      .def_readonly("schedule", &ReachResult::schedule)
      .def_property_readonly("end_effector_path", [](const ReachResult& r) { return points_rows(r.end_effector_path); })
      .def_property_readonly("end_effector", [](const ReachResult& r) { return to_numpy(Eigen::VectorXd(r.end_effector)); })
      .def_readonly("displacement", &ReachResult::displacement);

  py::class_<Controller>(m, "Controller", "Reaches targets with one arm, remembering its configuration between reaches.")
      .def(py::init([](const Arm& arm, const FactorizeConfig& factorize, double tolerance, Index retries,
                       Index max_steps, const std::vector<Index>& start) {
             ReachConfig c;
             c.factorize = factorize, c.tolerance = tolerance, c.retries = retries;
             c.plan.max_steps = max_steps;
             return Controller(arm, c, start);
           }),
           py::arg("arm"), py::arg("factorize") = FactorizeConfig{}, py::arg("tolerance") = 0.1,
           py::arg("retries") = 2, py::arg("max_steps") = 1000, py::arg("start") = std::vector<Index>{})
      .def_property_readonly("arm", py::overload_cast<>(&Controller::arm), py::return_value_policy::reference_internal)
      .def_property_readonly("current", &Controller::current)
      .def("set_current", &Controller::set_current, py::arg("indices"))
      .def("reach", [](Controller& c, const py::object& target) {
        const Eigen::Vector2d t = point_arg(target, "target");
        py::gil_scoped_release release;
        return c.reach(t);
      }, py::arg("target"), "Encode, factorize, plan every segment in parallel, move.");
}

}  // namespace cmlarm::py_bind
