#include <gtest/gtest.h>

#include "cmlarm/bounds.hpp"
#include "cmlarm/preset.hpp"

using namespace cmlarm;

TEST(Bounds, AnnulusOfRingsAndHullOfRanges) {
  const Bounds ring(preset("paper"));
  EXPECT_DOUBLE_EQ(ring.outer_radius(), 3.0);
  EXPECT_DOUBLE_EQ(ring.inner_radius(), 0.0);
  EXPECT_TRUE(ring.contains({0, 0}));
  EXPECT_FALSE(ring.contains({3.1, 0}));
  EXPECT_LT((ring.nearest({0, 6}) - Eigen::Vector2d(0, 3)).norm(), 1e-12);
  ArmSpec uneven;  // lengths 2 and 0.5: the end effector stays 1.5 or more from the base
  uneven.segments = {Segment{}, Segment{}};
  uneven.segments[0].length = 2.0;
  uneven.segments[1].length = 0.5;
  const Bounds annulus(uneven);
  EXPECT_DOUBLE_EQ(annulus.inner_radius(), 1.5);
  EXPECT_FALSE(annulus.contains({0.5, 0}));
  EXPECT_LT((annulus.nearest({0.5, 0}) - Eigen::Vector2d(1.5, 0)).norm(), 1e-12);
  const Bounds floor(preset("constrained"));
  ASSERT_GT(floor.hull().cols(), 3);
  EXPECT_GE(floor.hull().row(1).minCoeff(), 0.0);  // clipped at the floor
  EXPECT_TRUE(floor.contains({1.2, 0.9}));
  EXPECT_FALSE(floor.contains({1.0, -0.1}));
  EXPECT_FALSE(floor.contains({-2.0, 0.5}));  // segments 1 and 2 never point left: x >= -1
  const Eigen::Vector2d q = floor.nearest({1.0, -0.5});
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
  EXPECT_NEAR(q.x(), 1.0, 1e-12);
}
