// Binding section for scene.hpp: shapes, scenes, and the capsule test of a pose.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "common.hpp"

#include "cmlarm/scene.hpp"

namespace cmlarm::py_bind {

namespace {

Eigen::Matrix2Xd joints_arg(const py::object& obj) {
  return points_arg<2>(obj, "joints", "(n + 1, 2) points: the base, each joint, the end effector (Arm.joints)");
}

bool radius_none(const py::object& r) { return r.is_none(); }


}  // namespace

void init_scene(py::module_& m) {
  py::class_<Shape>(m, "Shape", "An obstacle in the arm's plane: a circle (center, radius), a box (center, size = "
                                 "(width, height), angle: its rotation in radians about the centre) or a floor "
                                 "(height: everything below it, touched by a joint beyond the base within the link "
                                 "radius; the base stands on it); a 3D arm's planar scenes also "
                                 "hold cuboids, a 3D box seen from the plane (Scene3D.plane_scene).")
      .def(py::init([](const std::string& kind, const py::object& center, const py::object& radius, const py::object& size,
                       const py::object& angle_arg, const py::object& height) {
             const double angle = number_arg(angle_arg, "angle");
             Shape s;
             if (kind == "circle") s.kind = ShapeKind::Circle;
             else if (kind == "box") s.kind = ShapeKind::Box;
             else if (kind == "floor") s.kind = ShapeKind::Floor;
             else fail("type", "is '" + kind + "'; use circle, box or floor");
             if (s.kind == ShapeKind::Floor) {
               if (!center.is_none()) fail("center", "is a circle's or a box's; a floor has a height");
               if (!radius_none(radius) || !size.is_none() || angle != 0.0)
                 fail("floor", "takes a height only (no radius, size or angle)");
               if (height.is_none()) fail("height", "is needed for a floor");
               s.center = Eigen::Vector2d(0.0, number_arg(height, "height"));
               check_shape(s, "shape");
               return s;
             }
             if (!height.is_none()) fail("height", "is a floor's; a " + kind + " has a centre");
             if (center.is_none()) fail("center", "is needed for a " + kind);
             s.center = point_arg<2>(center, "center");
             if (s.kind == ShapeKind::Circle) {
               if (!size.is_none()) fail("size", "is a box's; a circle has a radius");
               if (angle != 0.0) fail("angle", "is a box's; a circle has none");
               if (radius_none(radius)) fail("radius", "is needed for a circle");
               s.radius = number_arg(radius, "radius");
             } else {
               if (!radius_none(radius)) fail("radius", "is a circle's; a box has a size (width, height)");
               if (size.is_none()) fail("size", "is needed for a box: (width, height)");
               s.size = point_arg<2>(size, "size");
               s.angle = angle;
             }
             check_shape(s, "shape");
             return s;
           }),
           py::arg("type"), py::arg("center") = py::none(), py::arg("radius") = py::none(), py::arg("size") = py::none(),
           py::arg("angle") = 0.0, py::arg("height") = py::none())
      .def_property_readonly("type", [](const Shape& s) {
        return std::string(s.kind == ShapeKind::Circle ? "circle" : s.kind == ShapeKind::Box ? "box"
                           : s.kind == ShapeKind::Floor ? "floor" : "cuboid");
      })
      .def_property_readonly("height", [](const Shape& s) {
        if (s.kind != ShapeKind::Floor) fail("height", "is a floor's; this shape is not one");
        return s.center.y();
      }, "A floor's height.")
      .def_property_readonly("center", [](const Shape& s) { return to_numpy(Eigen::VectorXd(s.center)); })
      .def_readonly("radius", &Shape::radius)
      .def_property_readonly("size", [](const Shape& s) { return to_numpy(Eigen::VectorXd(s.size)); })
      .def_readonly("angle", &Shape::angle)
      .def_readonly("offset", &Shape::offset, "A cuboid's centre's distance along the plane's normal.")
      .def_property_readonly("frame", [](const Shape& s) { return Eigen::MatrixXd(s.frame); },
                             "A cuboid's axes (columns) in the plane's coordinates (u, v, normal).")
      .def_property_readonly("half", [](const Shape& s) { return to_numpy(Eigen::VectorXd(s.half)); },
                             "A cuboid's half sizes along its axes.")
      .def("distance", [](const Shape& s, const py::object& p) { return point_distance(s, point_arg<2>(p, "point")); },
           py::arg("point"), "The distance from a point to the shape (0 inside).")
      .def("segment_distance", [](const Shape& s, const py::object& a, const py::object& b) {
        return segment_distance(s, point_arg<2>(a, "a"), point_arg<2>(b, "b"));
      }, py::arg("a"), py::arg("b"), "The distance from the segment ab to the shape (0 when they touch).");

  m.def("sample_step", [](const py::object& link_radius, const py::object& reach) {
        const double r = number_arg(link_radius, "link_radius"), l = number_arg(reach, "reach");
        if (!(std::isfinite(r) && r >= 0)) fail("link_radius", "is " + show(r) + "; must be finite and >= 0");
        if (!(std::isfinite(l) && l > 0)) fail("reach", "is " + show(l) + "; must be finite and > 0");
        return sample_step(r, l);
      }, py::arg("link_radius"), py::arg("reach"),
        "The farthest a point of the arm moves between two poses checked along a motion: the link radius, but at "
        "least 1/1000 of the arm's reach.");
  py::class_<Scene>(m, "Scene", "Obstacles in a planar arm's plane and the thickness of its links (a capsule of "
                                 "link_radius about each segment between joints).")
      .def(py::init([](const py::object& link_radius, const py::object& obstacles) {
             const double r = number_arg(link_radius, "link_radius");
             if (!py::isinstance<py::sequence>(obstacles) || py::isinstance<py::str>(obstacles))
               throw py::type_error("obstacles: must be a list of cmlarm.Shape, got " + std::string(py::repr(obstacles)));
             std::vector<Shape> shapes;
             const auto items = obstacles.cast<py::sequence>();
             for (std::size_t k = 0; k < items.size(); ++k) {
               const py::object item = items[k];
               if (!py::isinstance<Shape>(item))
                 throw py::type_error("obstacles[" + std::to_string(k) + "]: is " + std::string(py::repr(item)) +
                                      "; must be a cmlarm.Shape");
               shapes.push_back(item.cast<Shape>());
             }
             return Scene(r, std::move(shapes));
           }), py::arg("link_radius"), py::arg("obstacles"))
      .def_property_readonly("link_radius", &Scene::link_radius)
      .def_property_readonly("obstacles", &Scene::shapes)
      .def("clearance", [](const Scene& s, const py::object& j) { return s.clearance(joints_arg(j)); }, py::arg("joints"),
           "The least distance from a link of the pose (joints (n + 1, 2), Arm.joints) to an obstacle, less the link "
           "radius: <= 0 when the pose touches one; inf with none.")
      .def("first_contact", [](const Scene& s, const py::object& j) { return s.first_contact(joints_arg(j)); },
           py::arg("joints"), "The index of the first obstacle the pose touches, or -1.")
      .def("free", [](const Scene& s, const py::object& j) { return s.free(joints_arg(j)); }, py::arg("joints"),
           "Does the pose keep every link off every obstacle?");
}

}  // namespace cmlarm::py_bind
