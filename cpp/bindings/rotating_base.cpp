// Binding section for rotating_base.hpp: the RotatingBase settings, its frame, states, forward kinematics
// (lift) and split.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "settings.hpp"

#include "cmlarm/cml.hpp"  // kMaxNodes
#include "cmlarm/rotating_base.hpp"

namespace cmlarm::py_bind {

template <>
struct Settings<RotatingBase> {
  using C = RotatingBase;
  static constexpr const char* name = "RotatingBase";
  static constexpr const char* doc =
      "The 3D arm's base: a joint about a unit axis through an origin, its range in states, and the chain's plane "
      "parallel to the axis at a signed offset (the paper's base: axis z, offset 0, a full circle).";
  static void check(const C& c) { check_base(c); }
  static constexpr auto table = std::make_tuple(
      setting("axis", &C::axis, "The base joint's axis: a unit vector, or 'x', 'y', 'z' (or '-x', '-y', '-z')").named_axes(),
      setting("origin", &C::origin, "A point of the axis, in the targets' frame"),
      setting("reference", &C::reference, "Base angle 0's direction: a unit vector perpendicular to the axis; (0, 0, 0) picks one (z -> x, x -> y, y -> z)").named_axes(),
      setting("offset", &C::offset, "The signed distance of the chain's plane from the axis, along axis x reference"),
      setting("shoulder", &C::shoulder, "The chain's first joint in the plane: (u0 across the axis, v0 along it)"),
      setting("start", &C::start, "The base's first angle, in radians"),
      setting("span", &C::span, "The base's range in radians (2 pi or more: a full circle, states 2 pi / m apart)"),
      setting("states", &C::states, "The base CML's states m").range(2, kMaxNodes));
};

namespace {

py::array_t<double> lift_points(const RotatingBase& base, const py::object& points, double angle) {
  const auto a = CArray<double>::ensure(py::array::ensure(points));
  if (!a || !((a.ndim() == 1 && a.shape(0) == 2) || (a.ndim() == 2 && a.shape(1) == 2)))
    fail("points", "must be a point (2,) or points (N, 2) of the chain's plane");
  const Index n = a.ndim() == 1 ? 1 : static_cast<Index>(a.shape(0));
  const Eigen::Matrix3Xd p = base_lift(base, Eigen::Matrix2Xd(Eigen::Map<const Eigen::Matrix2Xd>(a.data(), 2, n)), angle);
  if (a.ndim() == 1) return to_numpy(Eigen::VectorXd(p.col(0)));
  py::array_t<double> out({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  Eigen::Map<Eigen::Matrix3Xd>(out.mutable_data(), 3, n) = p;
  return out;
}

}  // namespace

void init_rotating_base(py::module_& m) {
  bind_settings<RotatingBase>(m)
      .def_property_readonly("frame", [](const RotatingBase& b) {
        const BaseFrame f = base_frame(b);
        Eigen::Matrix3d rows;
        rows.row(0) = f.e, rows.row(1) = f.n, rows.row(2) = f.b;
        return rows;
      }, "(3, 3): the rows e (the reference), n = axis x e, b (the axis) at base angle 0.")
      .def_property_readonly("full_circle", &full_circle)
      .def_property_readonly("angles", [](const RotatingBase& b) { return to_numpy(base_angles(b)); },
                             "The states' angles (radians).")
      .def_property_readonly("spacing", &base_spacing, "Radians between neighbouring states.")
      .def("in_range", &base_in_range, py::arg("angle"), "Is the angle within the base's range (or half a spacing of it)?")
      .def("lift", &lift_points, py::arg("points"), py::arg("angle"),
           "Points (N, 2) or (2,) of the chain's 2D frame (Arm.joints) at base angle `angle` in 3D: (N, 3) or (3,).")
      .def("split", [](const RotatingBase& b, const py::object& t) { return base_split(b, point3_arg(t, "target")); },
           py::arg("target"), "The planes of the base through a 3D target (BaseSplit).")
      .def("out_of_plane", [](const RotatingBase& b, const py::object& t, double angle) {
        return base_out_of_plane(b, point3_arg(t, "target"), angle);
      }, py::arg("target"), py::arg("angle"), "The target's distance from the chain's plane at base angle `angle`.");

  py::class_<BaseAim>(m, "BaseAim", "A plane of the base through a target: its angle, the target's point in the chain's 2D frame, the side of the axis.")
      .def_readonly("angle", &BaseAim::angle)
      .def_property_readonly("point", [](const BaseAim& a) { return to_numpy(Eigen::VectorXd(a.point)); })
      .def_readonly("side", &BaseAim::side)
      .def("__repr__", [](const BaseAim& a) {
        return "BaseAim(angle=" + show(a.angle) + ", point=(" + show(a.point(0)) + ", " + show(a.point(1)) + "), side=" + show(a.side) + ")";
      });
  py::class_<BaseSplit>(m, "BaseSplit", "A 3D target split by a base: its distance from the axis, height along it, the planes through it, why none.")
      .def_readonly("rho", &BaseSplit::rho)
      .def_readonly("height", &BaseSplit::height)
      .def_readonly("aims", &BaseSplit::aims)
      .def_readonly("reason", &BaseSplit::reason)
      .def_readonly("nearest", &BaseSplit::nearest, "Without a plane through the target: the nearest plane within the range, the target projected on it.")
      .def_property_readonly("reachable", [](const BaseSplit& s) { return !s.aims.empty(); });
}

}  // namespace cmlarm::py_bind
