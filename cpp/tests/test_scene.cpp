// Scene: distances of points and segments to circles and rotated boxes, the capsule test of a pose, errors.
#include <gtest/gtest.h>

#include <cmath>

#include "cmlarm/controller.hpp"
#include "cmlarm/scene.hpp"

using namespace cmlarm;

namespace {
Shape circle(double x, double y, double r) {
  Shape s;
  s.center = {x, y};
  s.radius = r;
  return s;
}
Shape box(double x, double y, double w, double h, double angle) {
  Shape s;
  s.kind = ShapeKind::Box;
  s.center = {x, y};
  s.size = {w, h};
  s.angle = angle;
  return s;
}
Shape floor_at(double height) {
  Shape s;
  s.kind = ShapeKind::Floor;
  s.center = {0.0, height};
  return s;
}
}  // namespace

TEST(Scene, SegmentToCircle) {
  const Shape c = circle(1.0, 1.0, 0.5);
  EXPECT_NEAR(segment_distance(c, {0, 0}, {2, 0}), 0.5, 1e-15);            // the nearest point mid-segment
  EXPECT_NEAR(segment_distance(c, {3, 1}, {4, 1}), 1.5, 1e-15);            // an end point nearest
  EXPECT_EQ(segment_distance(c, {0, 1}, {2, 1}), 0.0);                     // through it
  EXPECT_NEAR(point_distance(c, {1, 3}), 1.5, 1e-15);
  EXPECT_EQ(point_distance(c, {1.1, 1.1}), 0.0);
}

TEST(Scene, SegmentToRotatedBox) {
  const Shape b = box(0.0, 0.0, 2.0, 2.0, M_PI / 4);  // a diamond: corners at (+-sqrt 2, 0), (0, +-sqrt 2)
  EXPECT_NEAR(point_distance(b, {2.0, 0.0}), 2.0 - std::sqrt(2.0), 1e-12);   // to the corner
  EXPECT_NEAR(segment_distance(b, {2.0, -1.0}, {2.0, 1.0}), 2.0 - std::sqrt(2.0), 1e-12);  // a corner nearest the segment
  EXPECT_NEAR(segment_distance(b, {1.0, 1.0}, {2.0, 2.0}), std::sqrt(2.0) - 1.0, 1e-12);  // to a face, end point nearest
  EXPECT_EQ(segment_distance(b, {-3.0, 0.1}, {3.0, 0.1}), 0.0);            // crossing, no end point inside
  EXPECT_EQ(segment_distance(b, {0.1, 0.1}, {0.2, 0.1}), 0.0);             // inside
  const Shape a = box(5.0, 0.0, 1.0, 4.0, 0.0);                            // axis-aligned: x 4.5..5.5, y -2..2
  EXPECT_NEAR(segment_distance(a, {0.0, 3.0}, {10.0, 3.0}), 1.0, 1e-15);
  EXPECT_NEAR(segment_distance(a, {3.0, -1.0}, {3.0, 1.0}), 1.5, 1e-15);
}

TEST(Scene, APoseTouchesWithinTheLinkRadius) {
  const Scene s(0.1, {circle(1.0, 0.35, 0.2), box(0.0, 2.0, 0.5, 0.5, 0.3)});
  Eigen::Matrix2Xd straight(2, 3);
  straight << 0.0, 1.0, 2.0, 0.0, 0.0, 0.0;  // two links along x: 0.15 from the circle's rim
  EXPECT_NEAR(s.clearance(straight), 0.05, 1e-12);
  EXPECT_TRUE(s.free(straight));
  EXPECT_EQ(s.first_contact(straight), -1);
  Eigen::Matrix2Xd bent(2, 3);
  bent << 0.0, 1.0, 1.0, 0.0, 0.0, 1.0;      // the second link up through the circle
  EXPECT_LT(s.clearance(bent), 0.0);
  EXPECT_EQ(s.first_contact(bent), 0);
  EXPECT_FALSE(s.free(bent));
  EXPECT_EQ(Scene(0.1, {}).clearance(straight), std::numeric_limits<double>::infinity());
}

// A floor: everything below its height; a pose touches it when a joint beyond the base comes within the link
// radius of it (the base stands on it: the first link is tested by its end alone).
TEST(Scene, AFloorIsTouchedByAJointNearItButNotByTheBaseOnIt) {
  const Shape f = floor_at(0.0);
  EXPECT_DOUBLE_EQ(point_distance(f, Eigen::Vector2d(3.0, 0.7)), 0.7);
  EXPECT_DOUBLE_EQ(point_distance(f, Eigen::Vector2d(3.0, -0.7)), 0.0);
  EXPECT_DOUBLE_EQ(segment_distance(f, Eigen::Vector2d(0.0, 0.4), Eigen::Vector2d(1.0, 0.9)), 0.4);
  EXPECT_DOUBLE_EQ(link_distance(f, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.9), 0), 0.9);  // from the base
  EXPECT_DOUBLE_EQ(link_distance(f, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.9), 1), 0.0);
  const Scene s(0.1, {f});
  Eigen::Matrix2Xd up(2, 3), low(2, 3), under(2, 3);
  up << 0.0, 0.0, 1.0, 0.0, 1.0, 1.5;     // standing up from the base on the floor: clear
  low << 0.0, 1.0, 2.0, 0.0, 0.05, 0.5;   // joint 1 within the link radius of the floor
  under << 0.0, 1.0, 2.0, 0.0, 0.5, -0.3;  // the tip below it
  EXPECT_TRUE(s.free(up));
  EXPECT_NEAR(s.clearance(up), 1.0 - 0.1, 1e-12);
  EXPECT_EQ(s.first_contact(low), 0);
  EXPECT_NEAR(s.clearance(low), 0.05 - 0.1, 1e-12);
  EXPECT_FALSE(s.free(under));
  // a floor below the base is kept; one above it contains the base (refused by the controller); bad heights named
  Controller c(Arm(preset("paper")));
  c.set_scene(Scene(0.05, {floor_at(-0.5)}));
  const ReachResult r = c.reach(Eigen::Vector2d(2.0, -1.5));
  for (const auto& pose : r.trajectory) EXPECT_GT(c.arm().joints(pose).row(1).tail(3).minCoeff(), -0.5 + 0.05);
  EXPECT_THROW(c.set_scene(Scene(0.05, {floor_at(0.01)})), std::invalid_argument);
  c.set_scene(Scene(0.05, {floor_at(0.0)}));  // the base stands on it, but the arm lies on it: joints at 0, within r
  EXPECT_EQ(c.reach(Eigen::Vector2d(0.0, 2.0)).status, ReachStatus::Blocked);
  EXPECT_THROW(Scene(0.1, {floor_at(NAN)}), std::invalid_argument);
  Shape skew = floor_at(0.0);
  skew.center.x() = 1.0;
  EXPECT_THROW(Scene(0.1, {skew}), std::invalid_argument);
}

TEST(Scene, BadShapesAreNamed) {
  try {
    Scene(0.1, {circle(0, 0, 1), circle(0, 0, -1)});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[1].radius"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Scene(0.1, {box(0, 0, 1, 0, 0)}), std::invalid_argument);
  EXPECT_THROW(Scene(0.1, {box(0, 0, 1, 1, NAN)}), std::invalid_argument);
  EXPECT_THROW(Scene(0.1, {circle(NAN, 0, 1)}), std::invalid_argument);
  EXPECT_THROW(Scene(-0.1, {}), std::invalid_argument);
}

TEST(Scene, TheControllerReachesAroundAnObstacleAndPlaysOnlyFreeMotions) {
  Controller c(Arm(preset("paper")));
  c.set_scene(Scene(0.05, {circle(0.0, 1.5, 0.3)}));  // above the base, in the way of a swing from +x to -x
  for (const Eigen::Vector2d& t : {Eigen::Vector2d(-1.5, 1.0), Eigen::Vector2d(1.0, -2.0), Eigen::Vector2d(-2.2, -0.5)}) {
    const ReachResult r = c.reach(t);
    for (const auto& pose : r.trajectory) EXPECT_TRUE(c.scene().free(c.arm().joints(pose)));
    if (r.status == ReachStatus::Reached) EXPECT_LE(r.displacement, c.config().tolerance);
    else EXPECT_EQ(r.status, ReachStatus::Blocked) << r.reason;
  }
}

// A circle over the base, in the way of the arm rising from +x: the CMLs, blocked where the arm would touch it,
// take it round (one segment after another, each a state at a time), every pose and move clear; the arm's own
// CMLs are left unblocked.
TEST(Scene, TheCmlsBlockedWhereTheArmWouldCollideGoRoundAnObstacle) {
  Controller c(Arm(preset("paper")));
  c.set_scene(Scene(0.05, {circle(0.0, 1.5, 0.3)}));
  const ReachResult r = c.reach(Eigen::Vector2d(0.0, 2.5));
  ASSERT_EQ(r.status, ReachStatus::Reached) << r.reason;
  ASSERT_EQ(r.schedule.rfind("round the obstacles", 0), 0u) << r.schedule;
  EXPECT_FALSE(c.arm().any_blocked());
  for (std::size_t t = 1; t < r.trajectory.size(); ++t) {
    EXPECT_TRUE(c.free_motion(r.trajectory[t - 1], r.trajectory[t])) << t;
    Index moved = 0;
    for (Index k = 0; k < 3; ++k) moved += r.trajectory[t][static_cast<std::size_t>(k)] != r.trajectory[t - 1][static_cast<std::size_t>(k)];
    EXPECT_EQ(moved, 1) << t;
  }
}

TEST(Scene, AnArmTouchingAnObstacleWhereItStandsIsBlockedAndSaysWhy) {
  Controller c(Arm(preset("paper")));  // stretched along +x from the start
  c.set_scene(Scene(0.05, {circle(2.0, 0.0, 0.2)}));
  const ReachResult r = c.reach(Eigen::Vector2d(0.0, 2.0));
  EXPECT_EQ(r.status, ReachStatus::Blocked);
  EXPECT_NE(r.reason.find("obstacles"), std::string::npos) << r.reason;
  EXPECT_EQ(r.trajectory.size(), 1u);  // it stays
  EXPECT_THROW(c.set_scene(Scene(0.0, {circle(5.0, 5.0, 1.0)})), std::invalid_argument);  // lines cannot be checked
  c.set_scene(Scene(0.0, {}));  // no obstacles: the arm moves again
  EXPECT_EQ(c.reach(Eigen::Vector2d(0.0, 2.0)).status, ReachStatus::Reached);
}
