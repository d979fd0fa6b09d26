// Obstacles about a 3D arm: spheres and boxes (solids), its links capsules of a radius r, and the planar
// scene each solid makes in the plane the arm's base turns it to.
//
// A 3D arm's plane arm moves in one plane at a time, so the controller checks its configurations and motions
// in that plane (scene.hpp) against each solid's trace there: a sphere of radius R whose centre is dp from the
// plane touches a link of the plane (a capsule of radius r about a segment in it) exactly when the segment
// comes within sqrt((R + r)^2 - dp^2) of the centre's foot, so it is the circle of that radius less r (a
// sphere further than R + r is none; one whose circle would have no radius left is a circle of radius kGraze,
// which refuses a little more than the sphere does); a box within r of the plane is a cuboid of the planar
// scene, whose segment test is the exact 3D distance. The 3D test of a pose (a chain of points) is here too,
// for what only the 3D arm does: its base's turn with the arm standing in its plane.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmlarm/scene.hpp"

namespace cmlarm {

/// The radius of a sphere's circle in a plane it only grazes.
constexpr double kGraze = 1e-9;

enum class SolidKind { Sphere, Box };

struct Solid {
  SolidKind kind = SolidKind::Sphere;
  Eigen::Vector3d center{0.0, 0.0, 0.0};
  double radius = 1.0;                                     ///< a sphere's
  Eigen::Vector3d size{1.0, 1.0, 1.0};                     ///< a box's sizes along its axes
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< a box's axes (columns) in the scene's frame
};

/// Throws std::invalid_argument naming `name` and the field (`name.center`; the field alone for an empty name)
/// unless the centre is finite, the radius or sizes finite and > 0, and a box's rotation a rotation (is_rotation):
/// the one check of a solid, the Python Sphere's and Box3D's too.
void check_solid(const Solid& s, const std::string& name);
/// The distance from the segment ab to the solid (0 when they touch or overlap).
double segment_distance(const Solid& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

class Scene3D {
 public:
  /// A solid's trace in a plane (plane_scene): the planar scene and the solid of each of its shapes.
  struct Plane {
    Scene scene;
    std::vector<Index> solids;
  };

  Scene3D() = default;
  /// Throws unless link_radius is finite and >= 0 (> 0 when there are solids: a turn is sampled by it) and
  /// every solid passes check_solid ("obstacles[i]").
  Scene3D(double link_radius, std::vector<Solid> solids);
  double link_radius() const { return link_radius_; }
  const std::vector<Solid>& solids() const { return solids_; }
  /// Each solid's least distance to the chain of segments through `points` (3 x k), less the link radius
  /// (<= 0: touching; a sphere's is its centre's distance less both radii, so it goes below 0 inside).
  Eigen::VectorXd distances(const Eigen::Matrix3Xd& points) const;
  /// The first solid (index) the capsules through `points` touch, or -1.
  Index first_contact(const Eigen::Matrix3Xd& points) const;
  /// The planar scene of the plane through `origin` spanned by the unit vectors u and v (its points origin +
  /// x u + y v), in that plane's coordinates (x, y): each solid within the link radius of it (header text).
  Plane plane_scene(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v) const;

 private:
  double link_radius_ = 0.0;
  std::vector<Solid> solids_;
  std::vector<double> bound_;  ///< each solid's bounding sphere's radius about its centre
};

}  // namespace cmlarm
