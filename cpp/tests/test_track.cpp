#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "cmlarm/controller.hpp"
#include "cmlarm/local_search.hpp"

using namespace cmlarm;

namespace {

std::vector<bool> rings(const Arm& arm) {
  std::vector<bool> r;
  for (const auto& s : arm.spec().segments) r.push_back(s.ring);
  return r;
}

/// The fewest state steps from `from` to any valid configuration within `tol` of `target`, by enumeration.
Index fewest_steps(const Arm& arm, const std::vector<Index>& from, const Eigen::Vector2d& target, double tol) {
  const auto sizes = arm.sizes();
  const auto ring = rings(arm);
  Index best = std::numeric_limits<Index>::max();
  std::vector<Index> idx(3);
  for (idx[0] = 0; idx[0] < sizes[0]; ++idx[0])
    for (idx[1] = 0; idx[1] < sizes[1]; ++idx[1])
      for (idx[2] = 0; idx[2] < sizes[2]; ++idx[2])
        if ((arm.end_effector(idx) - target).norm() <= tol && arm.valid(idx)) best = std::min(best, state_steps(idx, from, sizes, ring));
  return best;
}

std::vector<Eigen::Vector2d> circle(Eigen::Vector2d c, double radius, double speed, int ticks) {
  std::vector<Eigen::Vector2d> out;
  for (int t = 0; t < ticks; ++t) out.push_back(c + radius * Eigen::Vector2d(std::cos(speed / radius * t), std::sin(speed / radius * t)));
  return out;
}

}  // namespace

TEST(Track, StaysWhenTheCurrentConfigurationIsWithinTheTolerance) {
  Controller c(Arm(preset("paper")));
  const auto r = c.track(c.arm().end_effector(c.current()) - Eigen::Vector2d(0.02, 0.0));
  EXPECT_TRUE(r.success) << r.reason;
  EXPECT_EQ(r.search, "local");
  EXPECT_EQ(r.radius, 0);
  EXPECT_EQ(r.state_steps, 0);
  EXPECT_EQ(r.trajectory.size(), 1u);
  EXPECT_GT(r.latency_s, 0.0);
}

TEST(Track, FollowsACircleWithTheFewestStateSteps) {
  Controller c(Arm(preset("paper")));
  c.reach(Eigen::Vector2d(1.2, 0.0));
  const auto path = circle({0, 0}, 1.2, 0.05, 120);
  int optimal = 0;
  for (const auto& t : path) {
    const auto before = c.current();
    const Index fewest = fewest_steps(c.arm(), before, t, 0.1);
    const auto r = c.track(t);
    ASSERT_TRUE(r.success) << r.reason;
    EXPECT_LE(r.displacement, 0.1);
    EXPECT_EQ(r.start, before);
    EXPECT_EQ(r.indices, c.current());
    EXPECT_GE(r.state_steps, fewest);  // no configuration within the tolerance is nearer
    optimal += r.state_steps == fewest;
    EXPECT_EQ(r.trajectory.back(), r.indices);
  }
  EXPECT_GE(optimal, 114) << "of 120 ticks took the fewest state steps";
}

TEST(Track, TheConstrainedArmKeepsItsLimitsOnEveryPose) {
  Controller c(Arm(preset("constrained")));
  c.reach(Eigen::Vector2d(1.7, 1.0));
  for (const auto& t : circle({1.2, 1.0}, 0.5, 0.05, 80)) {
    const auto r = c.track(t);
    EXPECT_TRUE(r.success) << r.reason;
    for (const auto& pose : r.trajectory) EXPECT_EQ(c.arm().violation(pose), "");
  }
}

TEST(Track, AFarTargetGoesToTheGlobalFactorizerAndMovesLittle) {
  Controller c(Arm(preset("paper")));
  const auto r = c.track(Eigen::Vector2d(-1.5, -1.2));
  EXPECT_TRUE(r.success) << r.reason;
  EXPECT_EQ(r.search, "global");
  EXPECT_GT(r.inits, 0);
  EXPECT_GT(r.candidates, 0);
}

TEST(Track, ATinyBudgetReturnsTheBestSoFarAndSaysSo) {
  ArmSpec spec = preset("ring12");
  Controller c{Arm(spec)};
  const auto r = c.track(Eigen::Vector2d(-3.0, 2.0), 1e-7);
  EXPECT_TRUE(r.budget_exhausted);
  EXPECT_NE(r.status, ReachStatus::Reached);
  EXPECT_EQ(r.indices, c.current());
  // it stopped early: less work than the same tick without a budget (counted, not timed)
  Controller unbudgeted{Arm(spec)};
  const auto full = unbudgeted.track(Eigen::Vector2d(-3.0, 2.0));
  EXPECT_FALSE(full.budget_exhausted);
  EXPECT_LT(r.inits, full.inits);
  EXPECT_LT(r.candidates, full.candidates);
}

TEST(Track, OutOfReachTracksTheNearestPoint) {
  Controller c(Arm(preset("paper")));
  c.reach(Eigen::Vector2d(2.9, 0.0));
  const auto r = c.track(Eigen::Vector2d(3.3, 0.0));
  EXPECT_EQ(r.status, ReachStatus::OutOfReach);
  EXPECT_TRUE(r.used_nearest);
  EXPECT_LE((r.end_effector - r.aim).norm(), 0.1);
}

TEST(Track, BlockedStatesAreNeverEntered) {
  Controller c(Arm(preset("paper")));
  c.reach(Eigen::Vector2d(1.2, 0.0));
  const auto start = c.current();
  c.arm().cml(1).block_node((start[1] + 1) % 23);
  c.arm().cml(1).block_node((start[1] + 22) % 23);
  for (const auto& t : circle({0, 0}, 1.2, 0.05, 30)) {
    const auto r = c.track(t);
    for (const auto& pose : r.trajectory) EXPECT_FALSE(c.arm().cml(1).node_blocked(pose[1]));
  }
}

TEST(Track, BadInputNamesTheArgumentAndLeavesTheArm) {
  Controller c(Arm(preset("paper")));
  const auto before = c.current();
  const auto message = [&](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message([&] { c.track(Eigen::Vector2d(nan, 0.0)); }).rfind("target:", 0), 0u);
  EXPECT_EQ(message([&] { c.track(Eigen::Vector2d(1.0, 0.0), 0.0); }).rfind("deadline:", 0), 0u);
  EXPECT_EQ(message([&] { c.track(Eigen::Vector2d(1.0, 0.0), nan); }).rfind("deadline:", 0), 0u);
  EXPECT_EQ(message([&] { c.track(Eigen::Vector2d(1.0, 0.0), std::nullopt, -1.0); }).rfind("tolerance:", 0), 0u);
  EXPECT_EQ(c.current(), before);
  ReachConfig bad;
  bad.track.max_candidates = 0;
  EXPECT_EQ(message([&] { Controller(Arm(preset("paper")), bad); }).rfind("max_candidates:", 0), 0u);
  bad = {};
  bad.track.deadline = -1;
  EXPECT_EQ(message([&] { Controller(Arm(preset("paper")), bad); }).rfind("deadline:", 0), 0u);
}
