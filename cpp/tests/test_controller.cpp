#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "cmlarm/controller.hpp"
#include "cmlarm/local_search.hpp"

using namespace cmlarm;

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

TEST(Controller, ExposesTheFactorizerSettingsItDerivesFromTheTolerance) {
  const Arm arm(preset("paper"));
  ReachConfig config;
  config.tolerance = 0.05;
  config.factorize.method = Method::Hopfield;
  config.factorize.seed = 9;
  const FactorizeConfig fc = reach_factorize_config(arm, config);
  EXPECT_EQ(fc.threshold, arm.similarity_at(config.aim * config.tolerance, config.factorize.acceptance));
  EXPECT_EQ(fc.threshold_floor, std::min(fc.threshold, arm.similarity_at(config.tolerance, config.factorize.acceptance)));
  EXPECT_EQ(fc.method, Method::Hopfield);  // the rest is config.factorize's
  EXPECT_EQ(fc.seed, 9u);
  EXPECT_EQ(fc.max_inits, config.factorize.max_inits);
  Controller c(arm, config);
  EXPECT_EQ(c.factorize_config().threshold, fc.threshold);
  EXPECT_EQ(c.factorize_config().threshold_floor, fc.threshold_floor);
  for (const Eigen::Vector2d& target : {Eigen::Vector2d(1.5, 1.2), Eigen::Vector2d(-0.4, 2.0)}) {
    const auto r = c.reach(target);
    EXPECT_EQ(r.threshold_start, fc.threshold);  // what the reach used, exactly
    EXPECT_EQ(r.threshold_floor, fc.threshold_floor);
  }
  config.tolerance = -1;
  EXPECT_THROW(reach_factorize_config(arm, config), std::invalid_argument);
}

TEST(Controller, MinChangeTakesTheAcceptedConfigurationThatMovesLeastThenDescends) {
  ReachConfig least;
  least.min_change = true;
  {
    const std::vector<bool> ring{true, true, true};
    for (const Eigen::Vector2d& t : {Eigen::Vector2d(1.5, 1.2), Eigen::Vector2d(-0.8, 1.9), Eigen::Vector2d(0.3, -2.2)}) {
      Controller plain(Arm(preset("paper"))), fewest(Arm(preset("paper")), least);
      const auto a = plain.reach(t), b = fewest.reach(t);
      ASSERT_TRUE(b.success) << b.reason;
      const auto sizes = plain.arm().sizes();
      // the same factorization, so the same accepted set: the least-change pick, then the descent, moves no
      // more than the most similar
      EXPECT_LE(state_steps(b.start, b.indices, sizes, ring), state_steps(a.start, a.indices, sizes, ring));
    }
  }
  // Chained reaches of the constrained arm: each ends where no configuration within two single-state moves is
  // within the tolerance, keeps the limits and changes the arm less.
  const std::vector<bool> line{false, false, false};
  Controller c(Arm(preset("constrained")), least);
  const Arm& arm = c.arm();
  const auto sizes = arm.sizes();
  Index reached = 0;
  for (Index i = 0; i < 24; ++i) {
    const double a = 0.3 + 2.5 * static_cast<double>(i % 8) / 8.0, r = 0.9 + 1.4 * static_cast<double>(i % 5) / 5.0;
    const Eigen::Vector2d t(r * std::cos(a), r * std::sin(a));
    const auto b = c.reach(t);
    if (!b.success) continue;
    ++reached;
    const Index steps = state_steps(b.start, b.indices, sizes, line);
    for (Index k = 0; k < 3; ++k)
      for (Index j = k; j < 3; ++j)
        for (Index dk : {-2, -1, 1, 2})
          for (Index dj : {-1, 0, 1}) {
            if ((j == k) != (dj == 0) || (j != k && std::abs(dk) > 1)) continue;
            std::vector<Index> n = b.indices;
            n[k] += dk;
            if (j != k) n[j] += dj;
            if (n[k] < 0 || n[k] >= sizes[k] || n[j] < 0 || n[j] >= sizes[j] || !arm.valid(n)) continue;
            if ((arm.end_effector(n) - t).norm() <= least.tolerance) {
              EXPECT_GE(state_steps(b.start, n, sizes, line), steps) << "target " << i << ": a neighbour moves less";
            }
          }
  }
  EXPECT_GE(reached, 12);
}

TEST(Factorize, AcceptedListsTheReturnedConfigurationFirstAndEachOnce) {
  const Arm arm(preset("paper"));
  FactorizeConfig c;
  c.threshold = 0.98;
  const auto r = factorize<c64>(arm.codebooks(), arm.encoder().encode_point<c64>(Eigen::Vector2d(1.1, 0.7)), c);
  ASSERT_TRUE(r.converged);
  ASSERT_FALSE(r.accepted.empty());
  EXPECT_EQ(r.accepted.front(), r.indices);
  for (std::size_t i = 0; i < r.accepted.size(); ++i)
    for (std::size_t j = i + 1; j < r.accepted.size(); ++j) EXPECT_NE(r.accepted[i], r.accepted[j]);
  const Vector<c64> p = arm.encoder().encode_point<c64>(Eigen::Vector2d(1.1, 0.7));
  for (std::size_t i = 1; i < r.accepted.size(); ++i) {
    const Vector<c64> q = arm.codebooks().product(r.accepted[i]);
    EXPECT_GE(std::abs(std::complex<double>(p.dot(q))) / (p.norm() * q.norm()), r.threshold - 1e-6);
  }
}

// Coarse to fine: a tight tolerance met by a loose factorization refined locally, in fewer iterations than
// the factorizer at the tight tolerance spends; a per-reach tolerance judges the result; bad settings named.
TEST(Controller, CoarseToFineReachesTheTightTolerance) {
  ArmSpec spec;
  spec.name = "fine";
  for (Index m : {64, 64, 64}) spec.segments.push_back(Segment{1.0, m});
  ReachConfig tight;
  tight.tolerance = 0.02;
  ReachConfig coarse = tight;
  coarse.coarse = 0.1;
  Controller direct(Arm(spec), tight), refined(Arm(spec), coarse);
  Index direct_iterations = 0, refined_iterations = 0, refined_reached = 0, direct_reached = 0, said = 0;
  const std::vector<Eigen::Vector2d> targets = {{1.5, 1.2}, {-1.0, 2.0}, {0.4, -2.1}, {2.2, 0.3}, {-1.7, -1.1}, {0.9, 0.8}};
  for (const auto& t : targets) {
    const auto a = direct.reach(t), b = refined.reach(t);
    direct_iterations += a.factorization.iterations, refined_iterations += b.factorization.iterations;
    direct_reached += a.success, refined_reached += b.success;
    EXPECT_EQ(b.success, b.displacement <= 0.02) << b.reason;
    said += b.reason.find("refined to the tolerance by a local search") != std::string::npos;
  }
  EXPECT_GE(refined_reached, static_cast<Index>(targets.size()) - 1);  // (2.2, 0.3) is missed by both here
  EXPECT_GE(refined_reached, direct_reached);
  EXPECT_GT(said, 0);  // some reaches were refined rather than factorized at 0.02
  EXPECT_LT(refined_iterations, direct_iterations);

  // A reach's own tolerance: judged by it, and the result's config says so
  Controller c(Arm(preset("paper")));
  const auto r = c.reach(Eigen::Vector2d(1.5, 1.2), 0.05);
  EXPECT_EQ(r.config.tolerance, 0.05);
  EXPECT_EQ(r.success, r.displacement <= 0.05) << r.reason;
  EXPECT_THROW(c.reach(Eigen::Vector2d(1.5, 1.2), 0.0), std::invalid_argument);
  EXPECT_THROW(c.reach(Eigen::Vector2d(1.5, 1.2), std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  ReachConfig bad;
  bad.coarse = 0.05;  // not above the tolerance 0.1
  EXPECT_THROW(Controller(Arm(preset("paper")), bad), std::invalid_argument);
  bad.coarse = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Controller(Arm(preset("paper")), bad), std::invalid_argument);
}
