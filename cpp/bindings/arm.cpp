// Binding section for arm.hpp and controller.hpp (the controller, its settings and results).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>

#include "arm_settings.hpp"
#include "common.hpp"

#include "cmlarm/arm.hpp"
#include "cmlarm/controller.hpp"

namespace cmlarm::py_bind {

namespace {
py::array_t<double> points_rows(const Eigen::Matrix2Xd& m) {
  // 2 x N column-major is (N, 2) row-major memory.
  py::array_t<double> out({static_cast<py::ssize_t>(m.cols()), py::ssize_t{2}});
  Eigen::Map<Eigen::Matrix2Xd>(out.mutable_data(), 2, m.cols()) = m;
  return out;
}


void bind_arm_class(py::module_& m) {
  // shared_ptr holder: a Controller holds the very Arm the user holds (blocks made through either reach both).
  py::class_<Arm, std::shared_ptr<Arm>>(m, "Arm", "Segments with their CMLs over one shared encoder, forward kinematics and limits.")
      .def(py::init<ArmSpec>(), py::arg("spec"))
      // Copies: the settings' properties can be set, and an Arm or a Controller is built from its settings once.
      .def_property_readonly("spec", [](const Arm& a) { return a.spec(); }, "A copy of the arm's spec.")
      .def_property_readonly("num_segments", &Arm::num_segments)
      .def_property_readonly("encoder", &Arm::encoder, py::return_value_policy::reference_internal)
      .def_property_readonly("codebooks", &Arm::codebooks, py::return_value_policy::reference_internal)
      .def_property_readonly("bounds", &Arm::bounds, py::return_value_policy::reference_internal)
      .def_property_readonly("reach", &Arm::reach)
      .def_property_readonly("lengths", &Arm::lengths)
      .def_property_readonly("sizes", &Arm::sizes)
      .def_property_readonly("any_blocked", &Arm::any_blocked)
      .def("cml", py::overload_cast<Index>(&Arm::cml), py::arg("k"), py::return_value_policy::reference_internal)
      .def("angles", [](const Arm& a, const std::vector<Index>& i) { return to_numpy(a.angles(i)); }, py::arg("indices"))
      .def("joints", [](const Arm& a, const std::vector<Index>& i) { return points_rows(a.joints(i)); }, py::arg("indices"),
           "(n + 1, 2): base, joints, end effector.")
      .def("end_effector", [](const Arm& a, const std::vector<Index>& i) { return to_numpy(Eigen::VectorXd(a.end_effector(i))); },
           py::arg("indices"))
      .def("valid", &Arm::valid, py::arg("indices"))
      .def("violation", &Arm::violation, py::arg("indices"))
      .def("similarity_at", [](const Arm& a, double distance, const std::string& acceptance) {
        return a.similarity_at(distance, parse_name<Acceptance>(acceptance, "acceptance"));
      }, py::arg("distance"), py::arg("acceptance") = "magnitude",
      "The similarity above which a configuration's end effector is within distance of the target.")
      .def("attainable", [](const Arm& a) {
        const Eigen::Matrix2Xd* pts;
        {
          py::gil_scoped_release release;
          pts = &a.attainable();
        }
        return points_rows(*pts);
      }, "(prod m_k, 2), first segment's index slowest. Opt-in: builds the workspace table (capped).")
      .def("valid_mask", [](const Arm& a) {
        const std::vector<char>* v;
        {
          py::gil_scoped_release release;
          v = &a.valid_mask();
        }
        py::array_t<bool> out(static_cast<py::ssize_t>(v->size()));
        std::copy(v->begin(), v->end(), out.mutable_data());
        return out;
      }, "Per configuration of attainable(): does it respect the limits?")
      .def("unflatten", &Arm::unflatten, py::arg("i"))
      .def("nearest_configuration", [](const Arm& a, const py::object& t) {
        const Eigen::Vector2d p = point_arg<2>(t, "target");
        py::gil_scoped_release release;
        return a.nearest_configuration(p);
      }, py::arg("target"), "Brute force over the workspace table (opt-in, capped).");
}

/// None, or a float (a NaN is kept, for the core to refuse with its message).
std::optional<double> optional_float(const py::object& value, const char* name) {
  if (value.is_none()) return std::nullopt;
  if (PyBool_Check(value.ptr()) || !PyNumber_Check(value.ptr()))
    throw py::type_error(std::string(name) + ": must be a number or None, got " + std::string(py::repr(value)));
  return value.cast<double>();
}

/// MotionResult's fields, which ReachResult and TrackResult share: defined once, on each of the two classes (the
/// module has no class for the base; the stubs' _MotionResult stands for it).
template <class Result>
void def_motion_fields(py::class_<Result>& c, const char* aim) {
  c.def_readonly("success", &Result::success)
      .def_readonly("status", &Result::status)
      .def_readonly("reason", &Result::reason)
      .def_property_readonly("target", [](const Result& r) { return to_numpy(Eigen::VectorXd(r.target)); })
      .def_property_readonly("aim", [](const Result& r) { return to_numpy(Eigen::VectorXd(r.aim)); }, aim)
      .def_readonly("used_nearest", &Result::used_nearest)
      .def_readonly("start", &Result::start)
      .def_readonly("indices", &Result::indices)
      .def_readonly("trajectory", &Result::trajectory)
      .def_readonly("schedule", &Result::schedule)
      .def_property_readonly("end_effector", [](const Result& r) { return to_numpy(Eigen::VectorXd(r.end_effector)); })
      .def_readonly("displacement", &Result::displacement);
}

void bind_track_result(py::module_& m) {
  py::class_<TrackResult> c(m, "TrackResult", "What one tracking tick did.");
  def_motion_fields(c, "The point tracked: the target, or the nearest point within the bounds.");
  c.def_readonly("tolerance", &TrackResult::tolerance)
      .def_readonly("similarity", &TrackResult::similarity)
      .def_readonly("threshold", &TrackResult::threshold)
      .def_readonly("search", &TrackResult::search, "'local', 'global', 'nearest' (nothing within the tolerance) or 'none' (blocked).")
      .def_readonly("radius", &TrackResult::radius)
      .def_readonly("candidates", &TrackResult::candidates)
      .def_readonly("inits", &TrackResult::inits)
      .def_readonly("budget_exhausted", &TrackResult::budget_exhausted)
      .def_readonly("state_steps", &TrackResult::state_steps)
      .def_readonly("max_jump", &TrackResult::max_jump)
      .def_readonly("latency_s", &TrackResult::latency_s)
      .def_readonly("cpu_s", &TrackResult::cpu_s, "CPU time of the calling thread in the tick (0 where unknown).")
      .def_readonly("tick", &TrackResult::tick)
      .def_property_readonly("steps", [](const TrackResult& r) { return static_cast<Index>(r.trajectory.size()) - 1; },
                             "Poses executed: the trajectory's steps.");
}

/// Controller.follow's iterator: one tick per target of a Python iterable (a generator included), each target
/// asked for only when its tick runs.
struct Follow {
  py::object owner;  // keeps the controller alive
  Controller* controller;
  py::object targets;  // an iterator
  std::optional<double> deadline;
  Index position = 0;

  TrackResult next() {
    const py::object target = py::reinterpret_steal<py::object>(PyIter_Next(targets.ptr()));
    if (!target) {
      if (PyErr_Occurred()) throw py::error_already_set();
      throw py::stop_iteration();
    }
    const Index at = position++;
    try {
      const Eigen::Vector2d t = point_arg<2>(target, "target");
      py::gil_scoped_release release;
      return controller->track(t, deadline);
    } catch (const std::invalid_argument& e) {  // the tick is named; the controller stays where it was
      throw py::value_error("tick " + show(at) + ": " + e.what());  // the path's tick, counted from 0
    }
  }
};

void bind_reach(py::module_& m) {
  py::enum_<ReachStatus>(m, "ReachStatus", "How a reach ended; str() and .name give the record's string.")
      .value("reached", ReachStatus::Reached)
      .value("beyond_tolerance", ReachStatus::BeyondTolerance)
      .value("out_of_reach", ReachStatus::OutOfReach)
      .value("below_floor", ReachStatus::BelowFloor)
      .value("blocked", ReachStatus::Blocked)
      .def("__str__", [](ReachStatus s) { return std::string(to_string(s)); });

  bind_settings<TrackConfig>(m);
  bind_settings<ReachConfig>(m);

  py::class_<ReachResult> reach(m, "ReachResult", "What one reach did.");
  def_motion_fields(reach, "The point factorized: the target, or the nearest point within the bounds.");
  reach.def_readonly("lengths", &ReachResult::lengths)
      .def_property_readonly("config", [](const ReachResult& r) { return r.config; }, "A copy of the settings used.")
      .def_readonly("threshold_start", &ReachResult::threshold_start)
      .def_readonly("threshold_floor", &ReachResult::threshold_floor)
      .def_readonly("factorization", &ReachResult::factorization)
      .def_readonly("attempts", &ReachResult::attempts)
      .def_readonly("segment_paths", &ReachResult::segment_paths)
      .def_property_readonly("end_effector_path", [](const ReachResult& r) { return points_rows(r.end_effector_path); });

  bind_track_result(m);
  py::class_<Follow>(m, "Follow", "The ticks of Controller.follow, one TrackResult per target.")
      .def("__iter__", [](Follow& f) -> Follow& { return f; }, py::return_value_policy::reference_internal)
      .def("__next__", &Follow::next);

  py::class_<Controller>(m, "Controller", "Reaches targets with one arm (shared, not copied), remembering its configuration.")
      .def(py::init([](std::shared_ptr<Arm> arm, const ReachConfig& config, const std::vector<Index>& start) {
             if (!arm) fail("arm", "is None; pass an Arm");
             return Controller(std::move(arm), config, start);
           }),
           py::arg("arm"), py::arg_v("config", ReachConfig{}, "ReachConfig()"), py::arg("start") = std::vector<Index>{})
      .def_property_readonly("arm", &Controller::shared_arm, "The controller's arm: the object it was given.")
      .def_property_readonly("config", [](const Controller& c) { return c.config(); }, "A copy of the controller's settings.")
      .def_property_readonly("factorize_config", [](const Controller& c) { return c.factorize_config(); },
                             "A copy of the factorizer settings every reach starts from (thresholds from the tolerance).")
      .def_property_readonly("current", &Controller::current)
      .def("free_motion", &Controller::free_motion, py::arg("a"), py::arg("b"), py::call_guard<py::gil_scoped_release>(),
           "Is the motion from configuration a to b clear of the scene's obstacles, sampled so that no point moves "
           "more than sample_step(link radius, reach) between checks (b's pose included)? True with no obstacles.")
      .def_property("scene", py::cpp_function(&Controller::scene, py::call_guard<py::gil_scoped_release>()),
                    py::cpp_function([](Controller& c, const py::object& scene) {
                      if (!scene.is_none() && !py::isinstance<Scene>(scene))
                        throw py::type_error("scene: must be a cmlarm.Scene or None, got " + std::string(py::repr(scene)));
                      Scene sc = scene.is_none() ? Scene() : scene.cast<Scene>();
                      py::gil_scoped_release release;
                      c.set_scene(std::move(sc));
                    }),
                    "The obstacles (a Scene; None or none by default: an empty scene): poses that touch one are inadmissible, and every "
                    "pose of a motion, sampled so that no point moves more than sample_step(link radius, reach) between checks, "
                    "must be clear of them (docs/guide/obstacles.md)")
      .def("set_current", &Controller::set_current, py::arg("indices"))
      .def("reach", [](Controller& c, const py::object& target, const py::object& tolerance) {
        const Eigen::Vector2d t = point_arg<2>(target, "target");
        const auto tol = optional_float(tolerance, "tolerance");
        py::gil_scoped_release release;
        return c.reach(t, tol);
      }, py::arg("target"), py::arg("tolerance") = py::none(),
      "Classify against the bounds, factorize, plan every segment, schedule, move; tolerance overrides config.tolerance.")
      .def("track", [](Controller& c, const py::object& target, const py::object& deadline, const py::object& tolerance) {
        const Eigen::Vector2d t = point_arg<2>(target, "target");
        const auto d = optional_float(deadline, "deadline"), tol = optional_float(tolerance, "tolerance");
        py::gil_scoped_release release;
        return c.track(t, d, tol);
      }, py::arg("target"), py::arg("deadline") = py::none(), py::arg("tolerance") = py::none(),
      "One control tick: the admissible configuration within the tolerance that changes the arm least, found near "
      "the current one first; deadline (s) overrides config.track.deadline, tolerance config.tolerance.")
      .def("follow", [](py::object self, const py::iterable& targets, const py::object& deadline) {
        Follow f{self, &self.cast<Controller&>(), py::iter(targets), optional_float(deadline, "deadline")};  // checked now
        if (f.deadline && !(*f.deadline > 0)) fail("deadline", "is " + show(*f.deadline) + "; a tick's budget must be > 0 seconds");
        return f;
      }, py::arg("targets"), py::arg("deadline") = py::none(),
      "Track every target of an iterable (a generator included), one tick each: an iterator of TrackResult. "
      "A bad target raises ValueError naming its tick and ends the path; the controller stays where it was.");
  m.attr("MAX_TARGET_DISTANCE") = kMaxTargetDistance;
  m.def("reach_factorize_config", &reach_factorize_config, py::arg("arm"), py::arg("config"),
        "The factorizer settings a Controller uses for config on arm: thresholds from the tolerance.");
}

}  // namespace

void init_arm(py::module_& m) {
  const ArmSpec spec{};  // the one source of preset's defaults too
  bind_settings<Segment>(m);
  bind_settings<ArmSpec>(m);

  m.def("preset", [](const std::string& name, const IntArg& d, const IntArg& seed) {
        ArmSpec s = preset(name);
        s.d = to_index(d, "d", 1, kMaxDim), s.seed = to_seed(seed, "seed");
        return s;
      }, py::arg("name") = "paper", py::arg("d") = spec.d, py::arg("seed") = spec.seed,
      "A named arm: paper, uniform29, constrained, ring<N>.");
  m.def("preset_names", &preset_names);

  py::class_<Bounds>(m, "Bounds", "Where the continuous arm's end effector can be, from geometry alone (no enumeration).")
      .def("contains", [](const Bounds& b, const py::object& p) { return b.contains(point_arg<2>(p, "point")); }, py::arg("point"))
      .def("nearest", [](const Bounds& b, const py::object& p) { return to_numpy(Eigen::VectorXd(b.nearest(point_arg<2>(p, "point")))); },
           py::arg("point"), "The nearest point within the bounds (the point itself when inside).")
      .def_property_readonly("outer_radius", &Bounds::outer_radius)
      .def_property_readonly("inner_radius", &Bounds::inner_radius)
      .def_property_readonly("hull", [](const Bounds& b) { return points_rows(b.hull()); },
                             "(k, 2) hull vertices, counter-clockwise (empty for a disk: a chain of full rings).");

  bind_arm_class(m);
  bind_reach(m);
}

}  // namespace cmlarm::py_bind
