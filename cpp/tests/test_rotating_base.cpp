// The rotating base (rotating_base.hpp): its frame, forward kinematics against a rotation matrix written
// here (Rodrigues), the split with an offset plane against the closed form atan2(y, x) - asin(d / rho),
// the paper's base to the bit, ranges and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "cmlarm/rotating_base.hpp"

using namespace cmlarm;

namespace {

/// Rotation by `angle` about the unit axis k (Rodrigues): I + sin K + (1 - cos) K^2.
Eigen::Matrix3d rotation(const Eigen::Vector3d& k, double angle) {
  Eigen::Matrix3d K;
  K << 0, -k(2), k(1), k(2), 0, -k(0), -k(1), k(0), 0;
  return Eigen::Matrix3d::Identity() + std::sin(angle) * K + (1 - std::cos(angle)) * K * K;
}

std::string message_of(const RotatingBase& b) {
  try {
    check_base(b);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RotatingBase, DefaultFramesOfNamedAxes) {
  RotatingBase b;
  BaseFrame f = base_frame(b);
  EXPECT_EQ(f.e, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(f.n, Eigen::Vector3d(0, 1, 0));
  b.axis = {1, 0, 0};
  f = base_frame(b);
  EXPECT_EQ(f.e, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(f.n, Eigen::Vector3d(0, 0, 1));
  b.axis = {0, 1, 0};
  f = base_frame(b);
  EXPECT_EQ(f.e, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(f.n, Eigen::Vector3d(1, 0, 0));
  b.axis = Eigen::Vector3d(1, 2, 3).normalized();
  f = base_frame(b);
  EXPECT_NEAR(f.e.norm(), 1, 1e-15);
  EXPECT_NEAR(f.e.dot(b.axis), 0, 1e-15);
  EXPECT_NEAR((f.n - b.axis.cross(f.e)).norm(), 0, 1e-15);
}

TEST(RotatingBase, PaperBaseToTheBit) {
  const RotatingBase b;  // axis z, offset 0, a full circle
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d t(u(g), u(g), u(g));
    const BaseSplit s = base_split(b, t);
    ASSERT_EQ(s.aims.size(), 2u);  // u = +rho and the plane turned half a circle, u = -rho
    EXPECT_EQ(s.aims[0].angle, std::atan2(t(1), t(0)));
    EXPECT_EQ(s.aims[0].point, Eigen::Vector2d(std::hypot(t(0), t(1)), t(2)));
    const double phi = u(g);
    const Eigen::Vector2d p(u(g), u(g));
    EXPECT_EQ(base_lift(b, p, phi), Eigen::Vector3d(p(0) * std::cos(phi), p(0) * std::sin(phi), p(1)));
  }
}

TEST(RotatingBase, LiftAgreesWithARotationMatrix) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 100; ++i) {
    RotatingBase b;
    b.axis = Eigen::Vector3d(u(g), u(g), u(g)).normalized();
    b.origin = {u(g), u(g), u(g)};
    b.offset = u(g);
    b.shoulder = {u(g), u(g)};
    const BaseFrame f = base_frame(b);
    const double phi = 3 * u(g);
    Eigen::Matrix2Xd chain(2, 3);
    chain << 0, u(g), u(g), 0, u(g), u(g);
    const Eigen::Matrix3Xd got = base_lift(b, chain, phi);
    const Eigen::Matrix3d R = rotation(b.axis, phi);
    for (Index j = 0; j < chain.cols(); ++j) {
      // At angle 0 the chain's point is o + (u0 + x) e + d n + (v0 + y) b; the base turns it about the axis.
      const Eigen::Vector3d at0 = (b.shoulder(0) + chain(0, j)) * f.e + b.offset * f.n + (b.shoulder(1) + chain(1, j)) * f.b;
      EXPECT_LT((got.col(j) - (b.origin + R * at0)).norm(), 1e-12) << "pose " << i << " point " << j;
    }
  }
}

TEST(RotatingBase, OffsetSplitIsTheClosedFormAndLiftsBack) {
  RotatingBase b;
  b.offset = 0.10915;
  b.shoulder = {0, 0.089159};
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int reachable = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d t(u(g), u(g), u(g));
    const BaseSplit s = base_split(b, t);
    const double rho = std::hypot(t(0), t(1));
    EXPECT_NEAR(s.rho, rho, 1e-15);
    if (rho < b.offset) {
      EXPECT_TRUE(s.aims.empty());
      EXPECT_NE(s.reason.find("nearer than the plane's offset"), std::string::npos) << s.reason;
      // The nearest plane: the one at u = 0 on the target's side, |d| - rho from it.
      EXPECT_NEAR(s.nearest.point(0), 0, 1e-12);
      EXPECT_NEAR(s.nearest.point(1), t(2) - b.shoulder(1), 1e-12);
      EXPECT_NEAR(base_out_of_plane(b, t, s.nearest.angle), b.offset - rho, 1e-12);
      continue;
    }
    ++reachable;
    ASSERT_EQ(s.aims.size(), 2u);
    const double first = std::atan2(t(1), t(0)) - std::asin(b.offset / rho);
    EXPECT_NEAR(std::remainder(s.aims[0].angle - first, 2 * M_PI), 0, 1e-12);
    EXPECT_NEAR(s.aims[0].point(0), std::sqrt(rho * rho - b.offset * b.offset), 1e-12);
    EXPECT_NEAR(s.aims[1].point(0), -std::sqrt(rho * rho - b.offset * b.offset), 1e-12);
    for (const BaseAim& a : s.aims) {
      EXPECT_LT((base_lift(b, a.point, a.angle) - t).norm(), 1e-12);
      EXPECT_LT(base_out_of_plane(b, t, a.angle), 1e-12);
    }
  }
  EXPECT_GT(reachable, 400);
  // Off the aim, the distance from the plane grows: a quarter turn makes n the old -e, so the target, u along e
  // and d along n, is u + d from the plane (which is d along the new n).
  const Eigen::Vector3d t(0.5, 0.2, 0.1);
  const BaseAim a = base_split(b, t).aims[0];
  EXPECT_NEAR(base_out_of_plane(b, t, a.angle + M_PI / 2), a.point(0) + b.offset, 1e-12);
}

TEST(RotatingBase, ARangeKeepsThePlanesWithinIt) {
  RotatingBase b;  // the A1's abduction: about x, +-0.803 rad, the leg's plane 0.08505 to the side
  b.axis = {1, 0, 0};
  b.start = -0.803, b.span = 1.606, b.states = 33;
  b.offset = 0.08505;
  EXPECT_FALSE(full_circle(b));
  const Eigen::VectorXd a = base_angles(b);
  EXPECT_DOUBLE_EQ(a(0), -0.803);
  EXPECT_DOUBLE_EQ(a(32), 0.803);
  EXPECT_TRUE(base_in_range(b, 0.803 + base_spacing(b) / 2 - 1e-9));
  EXPECT_FALSE(base_in_range(b, 0.803 + base_spacing(b)));
  EXPECT_TRUE(base_in_range(b, 2 * M_PI));  // angle 0, modulo 2 pi
  // A foot 0.3 below the hip (frame: e = y, n = z) is at psi = atan2(-0.3, 0): the planes at -pi/2 - asin(d/rho)
  // and its partner over the axis; the leg's range holds neither.
  BaseSplit s = base_split(b, Eigen::Vector3d(0, 0, -0.3));
  EXPECT_TRUE(s.aims.empty());
  EXPECT_NE(s.reason.find("range"), std::string::npos) << s.reason;
  EXPECT_DOUBLE_EQ(s.nearest.angle, -0.803);  // the range's end nearer -pi/2 - asin(d / rho)
  EXPECT_NEAR((base_lift(b, s.nearest.point, s.nearest.angle) - Eigen::Vector3d(0, 0, -0.3)).norm(),
              base_out_of_plane(b, Eigen::Vector3d(0, 0, -0.3), -0.803), 1e-12);  // a projection
  // A foot at y = 0.3: psi = 0, its first plane at -asin(d / 0.3) within the range.
  s = base_split(b, Eigen::Vector3d(0.1, 0.3, 0));
  ASSERT_EQ(s.aims.size(), 1u);
  EXPECT_NEAR(s.aims[0].angle, -std::asin(0.08505 / 0.3), 1e-12);
}

TEST(RotatingBase, BadInputIsNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RotatingBase b;
  b.axis = {0, 0, 2};
  EXPECT_NE(message_of(b).find("base.axis"), std::string::npos);
  EXPECT_NE(message_of(b).find("unit vector"), std::string::npos);
  b.axis = {0, nan, 1};
  EXPECT_NE(message_of(b).find("base.axis"), std::string::npos);
  b = {};
  b.reference = {0, 0, 1};
  EXPECT_NE(message_of(b).find("perpendicular"), std::string::npos);
  b = {};
  b.origin(1) = std::numeric_limits<double>::infinity();
  EXPECT_NE(message_of(b).find("base.origin"), std::string::npos);
  b = {};
  b.offset = nan;
  EXPECT_NE(message_of(b).find("base.offset"), std::string::npos);
  b = {};
  b.span = 0;
  EXPECT_NE(message_of(b).find("base.span"), std::string::npos);
  b = {};
  b.states = 1;
  EXPECT_NE(message_of(b).find("base.states"), std::string::npos);
  b = {};
  EXPECT_EQ(message_of(b), "");
  EXPECT_THROW(base_split(b, Eigen::Vector3d(nan, 0, 0)), std::invalid_argument);
  EXPECT_THROW(base_lift(b, Eigen::Vector2d(0, 0), nan), std::invalid_argument);
}
