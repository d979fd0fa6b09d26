// Binding section for scene3d.hpp: spheres and boxes about a 3D arm, the 3D capsule test, a plane's scene.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"

#include "cmlarm/scene3d.hpp"

namespace cmlarm::py_bind {

namespace {

Eigen::Matrix3Xd chain_arg(const py::object& obj) {
  return points_arg<3>(obj, "points", "(k, 3) points: the base, each joint, the end effector");
}

}  // namespace

void init_scene3d(py::module_& m) {
  py::class_<Solid>(m, "_Solid", "An obstacle about a 3D arm: a sphere (center, radius) or a box (center, size: its "
                                 "three sizes along its axes, rotation: its axes as the columns of a 3 x 3 rotation). "
                                 "cmlarm.Sphere and cmlarm.Box3D build these.")
      .def(py::init([](const std::string& kind, const py::object& center, const py::object& radius, const py::object& size,
                       const py::object& rotation) {
             Solid s;
             if (kind == "sphere") s.kind = SolidKind::Sphere;
             else if (kind == "box") s.kind = SolidKind::Box;
             else fail("type", "is '" + kind + "'; use sphere or box");
             s.center = point3_arg(center, "center");
             if (s.kind == SolidKind::Sphere) {
               if (!size.is_none() || !rotation.is_none()) fail("size", "and rotation are a box's; a sphere has a radius");
               if (radius.is_none()) fail("radius", "is needed for a sphere");
               s.radius = number_arg(radius, "radius");
             } else {
               if (!radius.is_none()) fail("radius", "is a sphere's; a box has a size (three numbers)");
               if (size.is_none()) fail("size", "is needed for a box: three numbers");
               s.size = point3_arg(size, "size");
               if (!rotation.is_none()) {
                 const auto r = CArray<double>::ensure(py::array::ensure(rotation));
                 if (!r || r.ndim() != 2 || r.shape(0) != 3 || r.shape(1) != 3) fail("rotation", "must be a 3 x 3 matrix");
                 for (int i = 0; i < 3; ++i)
                   for (int j = 0; j < 3; ++j) s.rotation(i, j) = r.at(i, j);
               }
             }
             check_solid(s, "");
             return s;
           }),
           py::arg("type"), py::arg("center"), py::arg("radius") = py::none(), py::arg("size") = py::none(),
           py::arg("rotation") = py::none())
      .def_property_readonly("type", [](const Solid& s) { return std::string(s.kind == SolidKind::Sphere ? "sphere" : "box"); })
      .def_property_readonly("center", [](const Solid& s) { return to_numpy(Eigen::VectorXd(s.center)); })
      .def_readonly("radius", &Solid::radius)
      .def_property_readonly("size", [](const Solid& s) { return to_numpy(Eigen::VectorXd(s.size)); })
      .def_property_readonly("rotation", [](const Solid& s) { return Eigen::MatrixXd(s.rotation); })
      .def("segment_distance", [](const Solid& s, const py::object& a, const py::object& b) {
        return segment_distance(s, point3_arg(a, "a"), point3_arg(b, "b"));
      }, py::arg("a"), py::arg("b"), "The distance from the segment ab to the solid (0 when they touch).");

  py::class_<Scene3D>(m, "_Scene3D", "Solids about a 3D arm and its links' radius (cmlarm.Scene3D holds one).")
      .def(py::init<double, std::vector<Solid>>(), py::arg("link_radius"), py::arg("obstacles"))
      .def_property_readonly("link_radius", &Scene3D::link_radius)
      .def_property_readonly("obstacles", &Scene3D::solids)
      .def("distances", [](const Scene3D& s, const py::object& p) { return to_numpy(s.distances(chain_arg(p))); },
           py::arg("points"), "(obstacles,): each solid's least distance to the chain through the points (k, 3), less "
                              "the link radius (<= 0: touching).")
      .def("first_contact", [](const Scene3D& s, const py::object& p) { return s.first_contact(chain_arg(p)); },
           py::arg("points"), "The index of the first solid the capsules through the points touch, or -1.")
      .def("plane_scene", [](const Scene3D& s, const py::object& o, const py::object& u, const py::object& v) {
        Scene3D::Plane plane = s.plane_scene(point3_arg(o, "origin"), point3_arg(u, "u"), point3_arg(v, "v"));
        return py::make_tuple(plane.scene, plane.solids);
      }, py::arg("origin"), py::arg("u"), py::arg("v"),
           "(the planar Scene, the solid of each of its shapes) of the plane origin + x u + y v.");
  m.attr("_GRAZE") = kGraze;
}

}  // namespace cmlarm::py_bind
