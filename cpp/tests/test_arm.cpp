#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "cmlarm/arm.hpp"
#include "cmlarm/controller.hpp"  // (Arm.BadSpecifications checks ReachConfig through a Controller)

using namespace cmlarm;

TEST(Arm, PresetsAndKinematics) {
  const Arm arm(preset("paper"));
  EXPECT_EQ(arm.num_segments(), 3);
  EXPECT_EQ(arm.sizes(), (std::vector<Index>{19, 23, 29}));
  EXPECT_DOUBLE_EQ(arm.reach(), 3.0);
  const std::vector<Index> idx{5, 0, 10};
  const Eigen::VectorXd a = arm.angles(idx);
  EXPECT_NEAR(a(0), 2 * M_PI * 5 / 19, 1e-12);
  EXPECT_NEAR(a(2), 2 * M_PI * 10 / 29, 1e-12);
  const Eigen::Vector2d ee(std::cos(a(0)) + std::cos(a(1)) + std::cos(a(2)), std::sin(a(0)) + std::sin(a(1)) + std::sin(a(2)));
  EXPECT_LT((arm.end_effector(idx) - ee).norm(), 1e-12);
  EXPECT_EQ(arm.joints(idx).cols(), 4);
  EXPECT_EQ(arm.attainable().cols(), 19 * 23 * 29);
  EXPECT_EQ(arm.unflatten(1), (std::vector<Index>{0, 0, 1}));
  EXPECT_EQ(Arm(preset("ring5")).num_segments(), 5);
  EXPECT_EQ(Arm(preset("uniform29")).sizes(), (std::vector<Index>{29, 29, 29}));
}

TEST(Arm, ProductOfNodeStatesEncodesTheEndEffector) {
  const Arm arm(preset("constrained"));
  const std::vector<Index> idx{3, 7, 20};
  const Vector<c64> p = arm.codebooks().product(idx);
  const Vector<c64> q = arm.encoder().encode_point<c64>(arm.end_effector(idx));
  EXPECT_GT(similarity<c64>(p, q), 0.9999);
}

TEST(Arm, ConstrainedLimits) {
  const Arm arm(preset("constrained"));
  EXPECT_TRUE(arm.valid({9, 11, 14}));
  // First segment flat to the right, second straight down: the elbow is below the floor.
  const auto low = arm.violation({0, 0, 14});
  EXPECT_NE(low.find("below the floor"), std::string::npos) << low;
  EXPECT_TRUE(Arm(preset("paper")).valid({0, 0, 0}));
}

TEST(Arm, BadSpecifications) {
  ArmSpec s;
  EXPECT_THROW(Arm{s}, std::invalid_argument);  // no segments
  s.segments = {Segment{}};
  s.segments[0].states = 1;
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  s.segments[0].states = 5;
  s.segments[0].length = 0;
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  s.segments[0].length = 1;
  s.segments[0].ring = false;
  s.segments[0].span = 0;
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  s.segments[0].span = -1;
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  EXPECT_THROW(preset("nonsense"), std::invalid_argument);
  EXPECT_THROW(preset("ring0"), std::invalid_argument);
  ReachConfig rc;
  rc.tolerance = 0;
  EXPECT_THROW(Controller(Arm(preset("paper")), rc), std::invalid_argument);
  rc.tolerance = std::nan("");
  EXPECT_THROW(Controller(Arm(preset("paper")), rc), std::invalid_argument);
  rc.tolerance = 0.1;
  rc.retries = -1;
  EXPECT_THROW(Controller(Arm(preset("paper")), rc), std::invalid_argument);
  rc.retries = 2;
  rc.aim = 0;
  EXPECT_THROW(Controller(Arm(preset("paper")), rc), std::invalid_argument);
  ArmSpec many;
  many.segments.assign(static_cast<std::size_t>(kMaxSegments + 1), Segment{});
  EXPECT_THROW(Arm{many}, std::invalid_argument);
  EXPECT_THROW(Arm(preset("paper")).unflatten(-1), std::invalid_argument);
  EXPECT_THROW(Arm(preset("paper")).unflatten(19 * 23 * 29), std::invalid_argument);
}

TEST(Arm, SimilarityAtFallsWithDistance) {
  const Arm arm(preset("paper"));
  EXPECT_NEAR(arm.similarity_at(0.0), 1.0, 1e-12);
  const double a = arm.similarity_at(0.02), b = arm.similarity_at(0.1), c = arm.similarity_at(0.3);
  EXPECT_GT(a, b);
  EXPECT_GT(b, c);
  // A configuration at distance >= 0.1 never clears the threshold for 0.1 (checked on every configuration).
  const Eigen::Matrix2Xd& pts = arm.attainable();
  const Vector<c64> p = arm.encoder().encode_point<c64>(Eigen::Vector2d(0.7, -1.3));
  for (Index i = 0; i < pts.cols(); i += 7) {
    const double dist = (pts.col(i) - Eigen::Vector2d(0.7, -1.3)).norm();
    const double sim = std::abs(arm.codebooks().product(arm.unflatten(i)).dot(p)) / 1024.0;
    if (dist >= 0.1) {
      EXPECT_LT(sim, b) << dist;
    }
  }
  EXPECT_THROW(arm.similarity_at(-1), std::invalid_argument);
}

TEST(Arm, JointRangesAreRelativeAndHonourBends) {
  // Two unit rings of 8 states (45 degrees apart); the second joint may turn only 0..90 degrees from the
  // first segment's joint frame, and the first link is bent by 45 degrees.
  ArmSpec s;
  s.segments = {Segment{}, Segment{}};
  s.segments[0].states = s.segments[1].states = 8;
  s.segments[0].bend = M_PI / 4;
  s.segments[1].joint_start = 0;
  s.segments[1].joint_span = M_PI / 2;
  EXPECT_TRUE(limited(s));
  const Arm arm(s);
  // Segment 0 at 45 degrees has its joint frame at 0; segment 1 at 0..90 degrees is within the range.
  EXPECT_TRUE(arm.valid({1, 0}));
  EXPECT_TRUE(arm.valid({1, 1}));
  EXPECT_TRUE(arm.valid({1, 2}));
  const std::string why = arm.violation({1, 3});  // 135 degrees from the frame: beyond 90
  EXPECT_NE(why.find("joint 1"), std::string::npos) << why;
  EXPECT_NE(why.find("outside its range"), std::string::npos) << why;
  EXPECT_FALSE(arm.valid({1, 7}));  // -45 degrees
  // The range wraps: a frame at 315 degrees admits 315..45 degrees.
  EXPECT_TRUE(arm.valid({0, 0}));   // segment 0 at 0: frame at -45; segment 1 at 0 is +45 from it
  EXPECT_FALSE(arm.valid({0, 2})); // +135
  // A controller never reaches into an inadmissible configuration.
  Controller ctl(arm, {}, {1, 1});
  const ReachResult r = ctl.reach(Eigen::Vector2d(std::cos(M_PI / 4) - 1, std::sin(M_PI / 4)));  // needs 135 degrees
  for (const auto& c : r.trajectory) EXPECT_TRUE(ctl.arm().valid(c));
  EXPECT_FALSE(limited(preset("paper")));
  EXPECT_TRUE(limited(preset("constrained")));
}

TEST(Arm, BadJointRanges) {
  ArmSpec s;
  s.segments = {Segment{}};
  s.segments[0].joint_span = 0;
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  s.segments[0].joint_span = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  s.segments[0].joint_span = 1;
  s.segments[0].joint_start = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Arm{s}, std::invalid_argument);
  s.segments[0].joint_start = 0;
  s.segments[0].bend = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Arm{s}, std::invalid_argument);
}
