#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cmlarm/cml.hpp"
#include "cmlarm/fpe.hpp"
#include "cmlarm/local_search.hpp"

using namespace cmlarm;

namespace {

/// An arm's codebooks: unit rings of m = 11, 13 and a linear range of 9 states (d = 256).
struct Books {
  Encoder enc{256, 2, 5};
  Codebooks<c64> books{{ring_cml<c64>(enc, 11).states(), ring_cml<c64>(enc, 13).states(),
                        linear_cml<c64>(enc, 9, 0.5, 0.0, 3.0).states()}};
  std::vector<bool> ring{true, true, false};
  std::vector<Index> sizes{11, 13, 9};
};

double magnitude(const Codebooks<c64>& b, const Vector<c64>& p, const std::vector<Index>& idx) {
  const Vector<c64> q = b.product(idx);
  return std::abs(std::complex<double>(p.dot(q))) / (static_cast<double>(p.norm()) * static_cast<double>(q.norm()));
}

/// Brute force: the smallest state distance at which some configuration clears the threshold, and all of them there.
std::pair<Index, std::vector<std::vector<Index>>> brute_force(const Books& s, const Vector<c64>& p, const std::vector<Index>& cur,
                                                              double threshold) {
  Index best = std::numeric_limits<Index>::max();
  std::vector<std::vector<Index>> at;
  for (Index a = 0; a < 11; ++a)
    for (Index b = 0; b < 13; ++b)
      for (Index c = 0; c < 9; ++c) {
        const std::vector<Index> idx{a, b, c};
        if (magnitude(s.books, p, idx) < threshold) continue;
        const Index r = state_steps(idx, cur, s.sizes, s.ring);
        if (r < best) best = r, at.clear();
        if (r == best) at.push_back(idx);
      }
  return {best, at};
}

}  // namespace

TEST(LocalSearch, MatchesBruteForceOnTheNearestRadius) {
  const Books s;
  Rng rng(4);
  for (int trial = 0; trial < 30; ++trial) {
    const std::vector<Index> cur{static_cast<Index>(rng.below(11)), static_cast<Index>(rng.below(13)), static_cast<Index>(rng.below(9))};
    const Eigen::Vector2d target(rng.uniform() * 3 - 1.5, rng.uniform() * 3 - 1.5);
    const Vector<c64> p = s.enc.encode_point<c64>(target);
    LocalSearchConfig cfg;
    cfg.threshold = 0.9;
    cfg.max_radius = 40;
    cfg.max_candidates = 100000;
    const auto r = local_search<c64>(s.books, p, cur, s.ring, cfg);
    const auto [radius, expected] = brute_force(s, p, cur, cfg.threshold);
    if (expected.empty()) {
      EXPECT_TRUE(r.accepted.empty());
      EXPECT_TRUE(r.exhausted);
      continue;
    }
    ASSERT_EQ(r.radius, radius) << "trial " << trial;
    ASSERT_EQ(r.accepted.size(), expected.size()) << "trial " << trial;
    for (std::size_t i = 0; i < r.accepted.size(); ++i) {
      EXPECT_NEAR(r.accepted[i].similarity, magnitude(s.books, p, r.accepted[i].indices), 1e-4);
      EXPECT_EQ(r.accepted[i].steps, radius);
      if (i > 0) {
        EXPECT_GE(r.accepted[i - 1].similarity, r.accepted[i].similarity);
      }
      EXPECT_NE(std::find(expected.begin(), expected.end(), r.accepted[i].indices), expected.end());
    }
  }
}

TEST(LocalSearch, TheCurrentConfigurationIsRadiusZero) {
  const Books s;
  const std::vector<Index> cur{3, 4, 5};
  const auto r = local_search<c64>(s.books, s.books.product(cur), cur, s.ring);
  EXPECT_EQ(r.radius, 0);
  ASSERT_EQ(r.accepted.size(), 1u);
  EXPECT_EQ(r.accepted[0].indices, cur);
  EXPECT_EQ(r.scored, 1);
}

TEST(LocalSearch, RingsWrapAndLinesStopAtTheirEnds) {
  const Books s;
  // The product of {10, 0, 8}: one step from {0, 0, 8} on the first ring (0 -> 10 wraps), none beyond the line's end.
  const std::vector<Index> cur{0, 0, 8};
  LocalSearchConfig cfg;
  cfg.threshold = 0.999;
  const auto r = local_search<c64>(s.books, s.books.product({10, 0, 8}), cur, s.ring, cfg);
  EXPECT_EQ(r.radius, 1);
  ASSERT_FALSE(r.accepted.empty());
  EXPECT_EQ(r.accepted[0].indices, (std::vector<Index>{10, 0, 8}));
  EXPECT_EQ(r.scored, 1 + 2 + 2 + 1);  // current, both ways round two rings, one way along the line
}

TEST(LocalSearch, AdmissibleRejectsAndTheBestIsAdmissible) {
  const Books s;
  const std::vector<Index> cur{3, 4, 5};
  const Vector<c64> p = s.books.product({4, 4, 5});
  const Admissible no_four = [](const std::vector<Index>& idx) { return idx[0] != 4; };
  LocalSearchConfig cfg;
  cfg.threshold = 0.999;
  cfg.max_radius = 1;
  const auto r = local_search<c64>(s.books, p, cur, s.ring, cfg, no_four);
  EXPECT_TRUE(r.accepted.empty());
  EXPECT_TRUE(r.exhausted);
  ASSERT_FALSE(r.best.indices.empty());
  EXPECT_NE(r.best.indices[0], 4);
}

TEST(LocalSearch, StopsAtTheCandidateCapAndReportsIt) {
  const Books s;
  LocalSearchConfig cfg;
  cfg.threshold = 1.0;  // nothing but the exact product, which is far away
  cfg.max_candidates = 10;
  cfg.max_radius = 40;
  const auto r = local_search<c64>(s.books, s.books.product({6, 7, 0}), {0, 0, 8}, s.ring, cfg);
  EXPECT_TRUE(r.accepted.empty());
  EXPECT_TRUE(r.exhausted);
  EXPECT_EQ(r.scored, 10);
  EXPECT_FALSE(r.best.indices.empty());
}

TEST(LocalSearch, ScreeningFirstAcceptsTheSameAtTheSameRadius) {
  const Books s;
  Rng rng(9);
  for (int trial = 0; trial < 30; ++trial) {
    const std::vector<Index> cur{static_cast<Index>(rng.below(11)), static_cast<Index>(rng.below(13)), static_cast<Index>(rng.below(9))};
    const Vector<c64> p = s.enc.encode_point<c64>(Eigen::Vector2d(rng.uniform() * 3 - 1.5, rng.uniform() * 3 - 1.5));
    // a selective condition: the first factor even and the last one at most 3
    const Admissible accept = [](const std::vector<Index>& idx) { return idx[0] % 2 == 0 && idx[2] <= 3; };
    LocalSearchConfig cfg;
    cfg.threshold = 0.8;
    cfg.max_radius = 40;
    cfg.max_candidates = trial % 3 == 0 ? 50 : 100000;  // a cap cuts both searches at the same candidate
    const auto plain = local_search<c64>(s.books, p, cur, s.ring, cfg, {}, accept);
    cfg.screen_first = true;
    const auto screened = local_search<c64>(s.books, p, cur, s.ring, cfg, {}, accept);
    EXPECT_EQ(screened.radius, plain.radius) << "trial " << trial;
    EXPECT_EQ(screened.scored, plain.scored) << "trial " << trial;
    ASSERT_EQ(screened.accepted.size(), plain.accepted.size()) << "trial " << trial;
    for (std::size_t i = 0; i < plain.accepted.size(); ++i) {
      EXPECT_EQ(screened.accepted[i].indices, plain.accepted[i].indices);
      EXPECT_NEAR(screened.accepted[i].similarity, plain.accepted[i].similarity, 1e-5);  // one product, not the partial ones
    }
    if (!screened.best.indices.empty() && screened.best.steps > 0) {
      EXPECT_TRUE(accept(screened.best.indices));  // the best seen is among those screened in
    }
  }
}

TEST(LocalSearch, BadInputNamesTheArgument) {
  const Books s;
  const Vector<c64> p = s.books.product({1, 2, 3});
  const auto message = [&](const LocalSearchConfig& c, const std::vector<Index>& cur, const std::vector<bool>& ring) {
    try {
      local_search<c64>(s.books, p, cur, ring, c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  LocalSearchConfig bad;
  bad.threshold = std::nan("");
  EXPECT_EQ(message(bad, {1, 2, 3}, s.ring).rfind("threshold:", 0), 0u);
  bad = {};
  bad.deadline = 0;
  EXPECT_EQ(message(bad, {1, 2, 3}, s.ring).rfind("deadline:", 0), 0u);
  bad = {};
  bad.max_candidates = 0;
  EXPECT_EQ(message(bad, {1, 2, 3}, s.ring).rfind("max_candidates:", 0), 0u);
  bad = {};
  bad.max_radius = -1;
  EXPECT_EQ(message(bad, {1, 2, 3}, s.ring).rfind("max_radius:", 0), 0u);
  EXPECT_EQ(message({}, {1, 2}, s.ring).rfind("current:", 0), 0u);
  EXPECT_EQ(message({}, {1, 2, 3}, {true}).rfind("ring:", 0), 0u);
  const Vector<c64> zero = Vector<c64>::Zero(256);
  EXPECT_THROW(local_search<c64>(s.books, zero, {1, 2, 3}, s.ring), std::invalid_argument);
}

TEST(StateSteps, RingsTheShortWayLinesStraight) {
  const std::vector<Index> sizes{10, 10};
  EXPECT_EQ(state_steps({0, 0}, {9, 9}, sizes, {true, false}), 1 + 9);
  EXPECT_EQ(largest_step({0, 0}, {9, 9}, sizes, {true, false}), 9);
  EXPECT_EQ(state_steps({2, 5}, {7, 5}, sizes, {true, true}), 5);
  EXPECT_THROW(state_steps({0}, {0, 0}, sizes, {true, true}), std::invalid_argument);
}
