#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cmlarm/arm.hpp"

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

TEST(Controller, ReachesAndRemembersConfiguration) {
  Controller c(Arm(preset("paper")));
  EXPECT_EQ(c.current(), (std::vector<Index>{0, 0, 0}));
  const auto r = c.reach(Eigen::Vector2d(1.5, 1.2));
  EXPECT_TRUE(r.success) << r.reason;
  EXPECT_LE(r.displacement, 0.1);
  EXPECT_EQ(c.current(), r.indices);
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_EQ(r.trajectory.front(), r.start);
  EXPECT_EQ(r.trajectory.back(), r.indices);
  for (std::size_t t = 1; t < r.trajectory.size(); ++t)  // each step moves every segment at most one state
    for (int k = 0; k < 3; ++k) {
      const Index m = c.arm().sizes()[static_cast<std::size_t>(k)];
      const Index diff = std::abs(r.trajectory[t][static_cast<std::size_t>(k)] - r.trajectory[t - 1][static_cast<std::size_t>(k)]);
      EXPECT_LE(std::min(diff, m - diff), 1);
    }
  const auto again = c.reach(Eigen::Vector2d(-1.0, 0.5));
  EXPECT_EQ(again.start, r.indices);
}

TEST(Controller, ConstrainedTrajectoriesStayValid) {
  Controller c(Arm(preset("constrained")));
  Rng rng(5);
  for (int i = 0; i < 25; ++i) {
    const Eigen::Vector2d t(0.2 + 2.0 * rng.uniform(), 0.1 + 1.8 * rng.uniform());
    const auto r = c.reach(t);
    for (const auto& cfg : r.trajectory) EXPECT_TRUE(c.arm().valid(cfg)) << c.arm().violation(cfg);
  }
}

TEST(Controller, OutOfReachBelowFloorAndBadInput) {
  Controller c(Arm(preset("constrained")));
  const auto far = c.reach(Eigen::Vector2d(10, 10));
  EXPECT_FALSE(far.success);
  EXPECT_EQ(far.status, "out_of_reach");
  EXPECT_TRUE(far.used_nearest);
  const auto low = c.reach(Eigen::Vector2d(1, -0.5));
  EXPECT_EQ(low.status, "below_floor");
  EXPECT_THROW(c.reach(Eigen::Vector2d(std::nan(""), 1)), std::invalid_argument);
  EXPECT_THROW(c.set_current({0, 0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(c.set_current({0, 0, 14}), std::invalid_argument);  // below the floor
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
  rc.tolerance = 0.1;
  rc.retries = -1;
  EXPECT_THROW(Controller(Arm(preset("paper")), rc), std::invalid_argument);
}
