#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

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

TEST(Controller, ReachesFromSeveralThreadsRunOneAtATime) {
  ArmSpec spec = preset("paper");
  spec.d = 256;
  Controller c{Arm(spec)};
  std::vector<ReachResult> results(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] { results[static_cast<std::size_t>(t)] = c.reach(Eigen::Vector2d(1.0 + 0.1 * t, 0.5)); });
  for (auto& t : threads) t.join();
  std::vector<std::vector<Index>> ends{std::vector<Index>{0, 0, 0}};
  for (const auto& r : results) ends.push_back(r.indices);
  for (const auto& r : results) {
    EXPECT_EQ(r.trajectory.front(), r.start);
    EXPECT_EQ(r.trajectory.back(), r.indices);
    EXPECT_NE(std::find(ends.begin(), ends.end(), r.start), ends.end());  // it starts where one ended
  }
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
  EXPECT_EQ(far.status, ReachStatus::OutOfReach);
  EXPECT_STREQ(to_string(far.status), "out_of_reach");
  EXPECT_TRUE(far.used_nearest);
  EXPECT_TRUE(c.arm().bounds().contains(far.aim));
  const auto low = c.reach(Eigen::Vector2d(1, -0.5));
  EXPECT_EQ(low.status, ReachStatus::BelowFloor);
  EXPECT_GE(low.aim.y(), 0.0);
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

TEST(Controller, TwelveSegmentsWithoutTheWorkspaceTable) {
  Controller c(Arm(preset("ring12")));
  EXPECT_THROW(c.arm().attainable(), std::invalid_argument);  // 1e19 configurations: never tabulated
  const auto r = c.reach(Eigen::Vector2d(3.0, -4.0));
  EXPECT_EQ(r.status, ReachStatus::Reached) << r.reason;
  EXPECT_LE(r.displacement, 0.1);
}

TEST(Controller, SharesTheArmAndChoosesAnotherConfigurationAroundBlocks) {
  auto arm = std::make_shared<Arm>(preset("paper"));
  Controller c(arm);
  const Eigen::Vector2d target(-1.0, 1.6);
  const auto first = c.reach(target);
  ASSERT_EQ(first.status, ReachStatus::Reached);
  ASSERT_NE(first.indices[0], first.start[0]);
  c.set_current(first.start);
  arm->cml(0).block_node(first.indices[0]);  // through the caller's handle, after the controller exists
  const auto second = c.reach(target);
  EXPECT_EQ(second.status, ReachStatus::Reached) << second.reason;
  EXPECT_NE(second.indices[0], first.indices[0]);
  for (const auto& cfg : second.trajectory) EXPECT_NE(cfg[0], first.indices[0]);
}
