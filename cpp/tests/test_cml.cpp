#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "cmlarm/cml.hpp"

using namespace cmlarm;

namespace {
Index ring_distance(Index a, Index b, Index m) { return std::min((a - b + m) % m, (b - a + m) % m); }
}  // namespace

TEST(Cml, ActionsAreStateDifferences) {
  const Encoder enc(256, 2, 1);
  const auto c = ring_cml<c64>(enc, 7);
  ASSERT_EQ(c.num_edges(), 14);
  for (Index e = 0; e < c.num_edges(); ++e) {
    const Edge ed = c.edges()[static_cast<std::size_t>(e)];
    EXPECT_LT((c.actions().col(e) - (c.states().col(ed.to) - c.states().col(ed.from))).cwiseAbs().maxCoeff(), 1e-6f);
  }
  // A^+ is a pseudo-inverse: A A^+ A = A.
  const Matrix<c64> aaa = c.actions() * c.pinv() * c.actions();
  EXPECT_LT((aaa - c.actions()).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(Cml, NodeStatesAreFpeOfSegmentEnds) {
  const Encoder enc(128, 2, 2);
  const auto c = ring_cml<c64>(enc, 5, 0.7, 0.1);
  for (Index k = 0; k < 5; ++k) {
    const double a = 0.1 + 2 * M_PI * k / 5;
    EXPECT_NEAR(c.node_angles()(k), a, 1e-12);
    const Vector<c64> s = enc.encode_point<c64>(Eigen::Vector2d(0.7 * std::cos(a), 0.7 * std::sin(a)));
    EXPECT_LT((c.states().col(k) - s).cwiseAbs().maxCoeff(), 1e-5f);
  }
}

TEST(Cml, RingPlansAreShortest) {
  const Encoder enc(1024, 2, 0);
  for (Index m : {19, 23}) {
    const auto c = ring_cml<c64>(enc, m);
    for (Index s = 0; s < m; ++s)
      for (Index g = 0; g < m; ++g) {
        const auto p = c.plan(s, g);
        ASSERT_TRUE(p.arrived()) << s << "->" << g << ": " << p.reason;
        EXPECT_EQ(p.steps(), ring_distance(s, g, m)) << s << "->" << g;
        for (std::size_t i = 1; i < p.nodes.size(); ++i)
          EXPECT_EQ(ring_distance(p.nodes[i - 1], p.nodes[i], m), 1);  // one ring step at a time
      }
  }
}

TEST(Cml, RingRoutesAroundBlockedNode) {
  const Encoder enc(1024, 2, 0);
  auto c = ring_cml<c64>(enc, 19);
  c.block_node(3);
  const auto p = c.plan(0, 6);
  ASSERT_TRUE(p.arrived()) << p.reason;
  EXPECT_EQ(p.steps(), 13);  // the other way round
  for (Index n : p.nodes) EXPECT_NE(n, 3);
  EXPECT_EQ(c.gating().row(2).sum(), 0.0);  // edge 2 -> 3 is gated off
  c.unblock_node(3);
  EXPECT_EQ(c.plan(0, 6).steps(), 6);
}

TEST(Cml, BlockingNodesAtOnceEqualsOneByOne) {
  const Encoder enc(256, 2, 0);
  auto one = ring_cml<c64>(enc, 19), all = ring_cml<c64>(enc, 19);
  for (Index n : {3, 4, 11}) one.block_node(n);
  all.block_nodes({3, 4, 11});
  for (Index n = 0; n < 19; ++n) EXPECT_EQ(one.node_blocked(n), all.node_blocked(n));
  EXPECT_TRUE(all.gating().isApprox(one.gating()));
  const auto a = all.plan(0, 7), b = one.plan(0, 7);
  EXPECT_EQ(a.nodes, b.nodes);  // the same pseudo-inverse, the same utilities
  EXPECT_FALSE(a.arrived());    // 3, 4 and 11 cut the ring both ways round from 0 to 7
  auto bad = ring_cml<c64>(enc, 19);
  EXPECT_THROW(bad.block_nodes({2, 19}), std::invalid_argument);
  EXPECT_FALSE(bad.node_blocked(2));  // none blocked when one is out of range
}

// A block's utility (from the actions' Gram matrix, or an SVD beyond kGramEdges) is that of the SVD
// pseudo-inverse of the open actions, for constructed, learned and large CMLs, and one-way blocks.
TEST(Cml, BlockedUtilityIsThePseudoInverseOfTheOpenActions) {
  const Encoder enc(512, 2, 4);
  LearnConfig cfg;
  cfg.d = 256;
  cfg.seed = 5;
  std::vector<Cml<c64>> cmls = {ring_cml<c64>(enc, 19), learn_cml<c64>(19, ring_edges(19), cfg)};
#if !(defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__))  // near kGramEdges: minutes under a sanitizer
  cmls.push_back(ring_cml<c64>(Encoder(256, 2, 1), 500, 40.0));  // 1,000 edges: the Gram route
  cmls.push_back(ring_cml<c64>(Encoder(128, 2, 1), 520, 40.0));  // 1,040 edges > kGramEdges: the SVD
  ASSERT_LE(cmls[2].num_edges(), kGramEdges);
  ASSERT_GT(cmls[3].num_edges(), kGramEdges);
#endif
  for (auto& c : cmls) {
    const Index n = c.num_nodes();
    c.block_nodes({3, 4});
    c.block_edge(n / 2);  // one way: edge n/2 -> n/2 + 1 only
    Matrix<c64> open = Matrix<c64>::Zero(c.dim(), c.num_edges());
    for (Index e = 0; e < c.num_edges(); ++e) {
      const Edge& ed = c.edges()[static_cast<std::size_t>(e)];
      Index r = -1;
      for (Index q = 0; q < c.num_edges(); ++q)
        if (c.edges()[static_cast<std::size_t>(q)].from == ed.to && c.edges()[static_cast<std::size_t>(q)].to == ed.from) r = q;
      if (c.edge_available(e) && !c.node_blocked(ed.from) && (r < 0 || c.edge_available(r))) open.col(e) = c.actions().col(e);
    }
    const Matrix<c64> p = pseudo_inverse<c64>(open, kBlockedRcond);
    for (const auto& [s, g] : std::vector<std::pair<Index, Index>>{{0, 7}, {5, n - 1}, {n / 2 + 3, 1}}) {
      const Vector<c64> from = c.states().col(s), to = c.states().col(g);
      const Eigen::VectorXd want = (p * (to - from)).real().cast<double>(), got = c.utility(from, to);
      ASSERT_EQ(got.size(), want.size());
      EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, want.cwiseAbs().maxCoeff())) << n << ": " << s << "->" << g;
    }
    if (n > 100) continue;  // 128 or 256 dimensions do not plan round a ring of 500 nodes
    // round the blocks, the other way from 0 to 7 (and through the one-way edge backwards)
    const auto plan = c.plan(0, 7);
    ASSERT_TRUE(plan.arrived()) << plan.reason;
    EXPECT_EQ(plan.steps(), n - 7);
    c.unblock_all();
    EXPECT_EQ(c.plan(0, 7).steps(), 7);
  }
}

TEST(Cml, OneWayGraphsStillSearchForTheGoal) {
  // 0 -> 1 -> 2 -> 3, one way: every node is reached from 0 but none reaches 0, so plans must search.
  const auto s = random_phasors<c64>(1024, 4, 7);
  const Cml<c64> c(s, {{0, 1}, {1, 2}, {2, 3}});
  EXPECT_TRUE(c.plan(0, 3).arrived());
  const auto back = c.plan(3, 0);
  EXPECT_EQ(back.status, PlanStatus::Unreachable) << back.reason;
  // a ring stays connected with one node blocked (the other way round), a line does not
  const Encoder enc(512, 2, 1);
  auto ring = ring_cml<c64>(enc, 12);
  ring.block_node(4);
  EXPECT_TRUE(ring.plan(2, 6).arrived());
  auto line = linear_cml<c64>(enc, 12, 1.0, -1.0, 1.0);
  line.block_node(4);
  EXPECT_EQ(line.plan(2, 6).status, PlanStatus::Unreachable);
  EXPECT_TRUE(line.plan(6, 11).arrived());
  line.unblock_node(4);
  EXPECT_TRUE(line.plan(2, 6).arrived());
}

TEST(Cml, PlansWhileAnotherThreadChangesBlocks) {
  const Encoder enc(256, 2, 0);
  auto c = ring_cml<c64>(enc, 23);
  std::atomic<bool> stop{false};
  std::thread blocker([&] {
    for (Index k = 0; !stop; k = (k + 1) % 22) {
      c.block_node(k + 1);
      c.unblock_all();
    }
  });
  std::vector<std::thread> planners;
  std::atomic<int> bad{0};
  for (int t = 0; t < 4; ++t)
    planners.emplace_back([&, t] {
      for (int i = 0; i < 200; ++i) {
        const auto p = c.plan(0, 1 + (t * 7 + i) % 22);
        for (std::size_t j = 1; j < p.nodes.size(); ++j) {  // every step moves to a ring neighbour
          const Index d = std::abs(p.nodes[j] - p.nodes[j - 1]);
          if (std::min(d, 23 - d) != 1) ++bad;
        }
      }
    });
  for (auto& t : planners) t.join();
  stop = true;
  blocker.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(c.plan(0, 6).steps(), 6);
}

TEST(Cml, RingRoutesAroundBlockedEdge) {
  const Encoder enc(1024, 2, 0);
  auto c = ring_cml<c64>(enc, 19);
  c.block_edge(1);  // 1 -> 2
  const auto p = c.plan(0, 6);
  ASSERT_TRUE(p.arrived());
  for (std::size_t i = 0; i < p.edges.size(); ++i) EXPECT_NE(p.edges[i], 1);
  EXPECT_TRUE(c.edge_blocked(1));
  c.unblock_all();
  EXPECT_FALSE(c.edge_blocked(1));
}

TEST(Cml, LinearStaysInRangeAndReportsUnreachable) {
  const Encoder enc(1024, 2, 0);
  auto c = linear_cml<c64>(enc, 19, 1.0, 1.5 * M_PI, 2.5 * M_PI);
  EXPECT_EQ(c.num_edges(), 36);
  for (Index s = 0; s < 19; s += 3)
    for (Index g = 0; g < 19; ++g) {
      const auto p = c.plan(s, g);
      ASSERT_TRUE(p.arrived());
      EXPECT_EQ(p.steps(), std::abs(g - s));
    }
  c.block_node(9);
  const auto cut = c.plan(2, 15);
  EXPECT_EQ(cut.status, PlanStatus::Unreachable);
  EXPECT_EQ(cut.steps(), 0);
  EXPECT_TRUE(c.plan(2, 8).arrived());
}

TEST(Cml, NoisyInputsAreCleanedUpAndBadOnesRejected) {
  const Encoder enc(1024, 2, 0);
  const auto c = ring_cml<c64>(enc, 19);
  const auto noise = random_phasors<c64>(1024, 2, 5);
  const Vector<c64> start = c.states().col(2) + Vector<c64>(noise.col(0));
  const Vector<c64> goal = c.states().col(9) + Vector<c64>(noise.col(1));
  const auto p = c.plan(start, goal);
  ASSERT_TRUE(p.arrived());
  EXPECT_EQ(p.nodes.front(), 2);
  EXPECT_EQ(p.nodes.back(), 9);
  EXPECT_THROW(c.plan(Vector<c64>(noise.col(0)), goal), std::invalid_argument);
  EXPECT_THROW(c.plan(start, Vector<c64>(noise.col(1))), std::invalid_argument);
}

TEST(Cml, PlanIsBoundedAndKeepsStates) {
  const Encoder enc(512, 2, 0);
  const auto c = ring_cml<c64>(enc, 19);
  PlanConfig cfg;
  cfg.max_steps = 3;
  cfg.keep_states = true;
  const auto p = c.plan(0, 9, cfg);
  EXPECT_EQ(p.status, PlanStatus::MaxSteps);
  EXPECT_EQ(p.steps(), 3);
  EXPECT_EQ(p.states.cols(), 4);
}

TEST(Cml, CircularCmlPlansAndLooksUpAngles) {
  const auto c = circular_cml<c64>(1024, 16, 3);
  EXPECT_EQ(c.nearest_node(M_PI), 8);
  EXPECT_EQ(c.nearest_node(-M_PI / 8 + 0.01), 15);
  const auto p = c.plan(1, 14);
  ASSERT_TRUE(p.arrived());
  EXPECT_EQ(p.steps(), 3);
}

TEST(Cml, LearnedRingPlansShortest) {
  LearnConfig cfg;
  cfg.d = 512;
  cfg.seed = 3;
  const auto c = learn_cml<c64>(19, ring_edges(19), cfg);
  int arrived = 0, shortest = 0;
  for (Index s = 0; s < 19; s += 2)
    for (Index g = 0; g < 19; g += 3) {
      if (s == g) continue;
      const auto p = c.plan(s, g);
      arrived += p.arrived();
      shortest += p.arrived() && p.steps() == ring_distance(s, g, 19);
    }
  EXPECT_EQ(arrived, shortest);
  EXPECT_GE(arrived, 55);  // of 60 pairs
}

TEST(Graphs, RandomGraphIsConnectedWithDegreesInRange) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const auto e = random_connected_graph(32, 2, 5, seed);
    const auto h = bfs_hops(32, e, 0);
    for (Index v : h) EXPECT_GE(v, 0);
    std::vector<int> deg(32, 0);
    for (const auto& ed : e) ++deg[ed.from];
    for (int dg : deg) {
      EXPECT_GE(dg, 2);
      EXPECT_LE(dg, 5);
    }
  }
}

TEST(Cml, BadInput) {
  const Encoder enc(64, 2, 0);
  const auto s = random_phasors<c64>(64, 4, 0);
  EXPECT_THROW(Cml<c64>(s, {}), std::invalid_argument);
  EXPECT_THROW(Cml<c64>(s, {{0, 4}}), std::invalid_argument);
  EXPECT_THROW(Cml<c64>(s, {{-1, 2}}), std::invalid_argument);
  EXPECT_THROW(Cml<c64>(Matrix<c64>(64, 0), {{0, 1}}), std::invalid_argument);
  EXPECT_THROW(Cml<c64>(s, Matrix<c64>(32, 1), {{0, 1}}), std::invalid_argument);  // d mismatch
  EXPECT_THROW(Cml<c64>(s, Matrix<c64>(64, 2), {{0, 1}}), std::invalid_argument);  // e mismatch
  Matrix<c64> nan_s = s;
  nan_s(0, 0) = c64(std::numeric_limits<float>::quiet_NaN(), 0);
  EXPECT_THROW(Cml<c64>(nan_s, {{0, 1}}), std::invalid_argument);
  EXPECT_THROW(Cml<c64>(s, {{0, 1}}, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(ring_cml<c64>(enc, 1), std::invalid_argument);
  EXPECT_THROW(ring_cml<c64>(enc, 5, 0.0), std::invalid_argument);
  EXPECT_THROW(ring_cml<c64>(enc, 5, -1.0), std::invalid_argument);
  EXPECT_THROW(ring_cml<c64>(enc, 5, std::nan("")), std::invalid_argument);
  EXPECT_THROW(linear_cml<c64>(enc, 5, 1.0, 1.0, 1.0), std::invalid_argument);   // empty range
  EXPECT_THROW(linear_cml<c64>(enc, 5, 1.0, 2.0, 1.0), std::invalid_argument);   // inverted
  EXPECT_THROW(linear_cml<c64>(enc, 5, 1.0, 0.0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(ring_cml<c64>(Encoder(64, 3, 0), 5), std::invalid_argument);
  const auto c = ring_cml<c64>(enc, 5);
  EXPECT_THROW(c.plan(0, 5), std::invalid_argument);
  EXPECT_THROW(c.plan(-1, 2), std::invalid_argument);
  PlanConfig bad;
  bad.max_steps = -1;
  EXPECT_THROW(c.plan(0, 2, bad), std::invalid_argument);
  EXPECT_THROW(c.plan(Vector<c64>(Vector<c64>::Ones(32)), Vector<c64>(Vector<c64>::Ones(64))), std::invalid_argument);
  auto c2 = c;
  EXPECT_THROW(c2.block_node(9), std::invalid_argument);
  EXPECT_THROW(c2.block_edge(99), std::invalid_argument);
  EXPECT_THROW(c.nearest_node(std::nan("")), std::invalid_argument);
  LearnConfig lc;
  lc.eta_q = 0;
  EXPECT_THROW(learn_cml<c64>(5, ring_edges(5), lc), std::invalid_argument);
  EXPECT_THROW(learn_cml<c64>(5, {{0, 7}}, LearnConfig{}), std::invalid_argument);
  EXPECT_THROW(random_connected_graph(1, 2, 5, 0), std::invalid_argument);
}
