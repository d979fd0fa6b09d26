// Scene3D: segment distances to boxes (against dense sampling), a solid's trace in a plane, the 3D capsule test,
// errors.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "cmlarm/scene3d.hpp"

using namespace cmlarm;

namespace {
Solid box(const Eigen::Vector3d& c, const Eigen::Vector3d& size, const Eigen::Matrix3d& rotation) {
  Solid s;
  s.kind = SolidKind::Box;
  s.center = c, s.size = size, s.rotation = rotation;
  return s;
}
Solid sphere(const Eigen::Vector3d& c, double r) {
  Solid s;
  s.center = c, s.radius = r;
  return s;
}
/// The least point-to-box distance over 20,001 points of the segment: an upper bound within a step of the truth.
double sampled(const Solid& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double best = INFINITY;
  for (int i = 0; i <= 20000; ++i) {
    const Eigen::Vector3d p = s.rotation.transpose() * (a + (b - a) * (i / 20000.0) - s.center);
    best = std::min(best, (p.cwiseAbs() - 0.5 * s.size).cwiseMax(0.0).norm());
  }
  return best;
}
}  // namespace

TEST(Scene3D, SegmentToBoxMatchesDenseSampling) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-2, 2), size(0.05, 1.0), angle(-M_PI, M_PI);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(angle(gen), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(angle(gen), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(angle(gen), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Solid b = box({u(gen), u(gen), u(gen)}, {size(gen), size(gen), size(gen)}, r);
    const Eigen::Vector3d a(u(gen), u(gen), u(gen)), c(u(gen), u(gen), u(gen));
    const double exact = segment_distance(b, a, c), dense = sampled(b, a, c);
    // never above the sampled least, and below it by at most what a step of the sampling (|ac| / 20000) can hide
    EXPECT_LE(exact, dense + 1e-12);
    EXPECT_GE(exact, dense - (c - a).norm() / 20000 - 1e-12);
  }
  const Solid unit = box({0, 0, 0}, {2, 2, 2}, Eigen::Matrix3d::Identity());
  EXPECT_EQ(segment_distance(unit, {-3, 0, 0}, {3, 0, 0}), 0.0);                       // through it
  EXPECT_NEAR(segment_distance(unit, {2, 2, -5}, {2, 2, 5}), std::sqrt(2.0), 1e-15);   // past an edge
  EXPECT_NEAR(segment_distance(unit, {3, 3, 3}, {3, 3, 3}), std::sqrt(12.0), 1e-15);   // a point, past a corner
}

TEST(Scene3D, ABoxsTraceInAPlaneIsTheBoxSeenFromIt) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Scene3D scene(0.05, {box({1.0, 0.2, 1.0}, {0.3, 0.5, 0.2}, r), box({1.0, 3.0, 1.0}, {0.3, 0.3, 0.3}, r),
                             sphere({0.5, -0.1, 0.5}, 0.2), sphere({0.5, 2.0, 0.5}, 0.2)});
  // the x-z plane: u = x, v = z, its normal -y; the far box and sphere leave no trace
  const Scene3D::Plane plane = scene.plane_scene({0, 0, 0}, {1, 0, 0}, {0, 0, 1});
  ASSERT_EQ(plane.solids, (std::vector<Index>{0, 2}));
  EXPECT_EQ(plane.scene.shapes()[0].kind, ShapeKind::Cuboid);
  EXPECT_NEAR(plane.scene.shapes()[1].radius, std::sqrt(0.25 * 0.25 - 0.1 * 0.1) - 0.05, 1e-15);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-0.5, 2.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector2d a(u(gen), u(gen)), b(u(gen), u(gen));
    const Eigen::Vector3d a3(a.x(), 0, a.y()), b3(b.x(), 0, b.y());
    EXPECT_NEAR(segment_distance(plane.scene.shapes()[0], a, b), segment_distance(scene.solids()[0], a3, b3), 1e-12);
    Eigen::Matrix3Xd chain(3, 2);
    chain << a3, b3;
    Eigen::Matrix2Xd flat(2, 2);
    flat << a, b;
    EXPECT_EQ(scene.first_contact(chain) < 0, plane.scene.free(flat));
  }
}

TEST(Scene3D, DistancesAndFirstContact) {
  const Scene3D scene(0.1, {sphere({0, 0, 2}, 0.5), box({2, 0, 0}, {1, 1, 1}, Eigen::Matrix3d::Identity())});
  Eigen::Matrix3Xd chain(3, 3);
  chain << 0, 0, 1.2, 0, 0, 0, 0, 1, 1;  // up the z axis to (0, 0, 1), then along x to (1.2, 0, 1)
  const Eigen::VectorXd d = scene.distances(chain);
  EXPECT_NEAR(d(0), 1.0 - 0.5 - 0.1, 1e-15);
  EXPECT_NEAR(d(1), std::hypot(0.3, 0.5) - 0.1, 1e-12);
  EXPECT_EQ(scene.first_contact(chain), -1);
  chain(0, 2) = 1.45, chain(2, 2) = 0.5;  // the hand 0.05 from the box's face, within the link radius
  EXPECT_EQ(scene.first_contact(chain), 1);
}

TEST(Scene3D, BadSolidsAndPlanesAreNamed) {
  EXPECT_THROW(Scene3D(0.0, {sphere({0, 0, 1}, 0.2)}), std::invalid_argument);  // a turn is sampled by the radius
  try {
    Scene3D(0.05, {sphere({0, 0, 1}, 0.2), box({0, 0, 1}, {1, 0, 1}, Eigen::Matrix3d::Identity())});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[1].size"), std::string::npos) << e.what();
  }
  Eigen::Matrix3d skew = Eigen::Matrix3d::Identity();
  skew(0, 1) = 0.1;
  EXPECT_THROW(Scene3D(0.05, {box({0, 0, 1}, {1, 1, 1}, skew)}), std::invalid_argument);
  EXPECT_THROW(Scene3D(0.05, {box({0, 0, 1}, {1, 1, 1}, -Eigen::Matrix3d::Identity())}), std::invalid_argument);
  const Scene3D scene(0.05, {sphere({0, 0, 1}, 0.2)});
  EXPECT_THROW(scene.plane_scene({0, 0, 0}, {1, 0, 0}, {1, 0, 0}), std::invalid_argument);
  EXPECT_THROW(scene.plane_scene({0, 0, NAN}, {1, 0, 0}, {0, 0, 1}), std::invalid_argument);
}
