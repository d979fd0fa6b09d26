#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"

using namespace cmlarm;

namespace {
Codebooks<c64> random_books(std::uint64_t seed) {
  return Codebooks<c64>({random_phasors<c64>(1024, 19, seed), random_phasors<c64>(1024, 23, seed + 1),
                         random_phasors<c64>(1024, 29, seed + 2)});
}
}  // namespace

TEST(Codebooks, ProductAndSizes) {
  const auto b = random_books(1);
  EXPECT_EQ(b.count(), 3);
  EXPECT_EQ(b.size(2), 29);
  EXPECT_DOUBLE_EQ(b.configurations(), 19.0 * 23 * 29);
  const Vector<c64> p = b.product({3, 4, 5});
  EXPECT_LT((p - Vector<c64>(b[0].col(3).cwiseProduct(b[1].col(4)).cwiseProduct(b[2].col(5)))).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_THROW(b.product({3, 4}), std::invalid_argument);
  EXPECT_THROW(b.product({3, 4, 29}), std::invalid_argument);
}

class Methods : public ::testing::TestWithParam<Method> {};

TEST_P(Methods, RecoversExactProductsOfRandomCodebooks) {
  const auto b = random_books(7);
  FactorizeConfig cfg;
  cfg.method = GetParam();
  Rng rng(3);
  int exact = 0;
  for (int t = 0; t < 40; ++t) {
    const std::vector<Index> truth{static_cast<Index>(rng.below(19)), static_cast<Index>(rng.below(23)),
                                   static_cast<Index>(rng.below(29))};
    cfg.seed = static_cast<std::uint64_t>(t);
    const auto r = factorize<c64>(b, b.product(truth), cfg);
    exact += r.indices == truth;
    EXPECT_TRUE(r.converged);
    EXPECT_GE(r.similarity, 0.99);
    EXPECT_EQ(r.factor_similarities.size(), 3u);
  }
  EXPECT_GE(exact, 39);
}

INSTANTIATE_TEST_SUITE_P(Both, Methods, ::testing::Values(Method::Resonator, Method::Hopfield));

TEST(Factorize, AntiParallelAndRotatedEstimatesDecodeByMagnitude) {
  const auto b = random_books(2);
  const Vector<c64> p = b.product({1, 2, 3});
  // A global phase on p: the real similarity of the right product is cos(2.5) < 0, its magnitude 1.
  const Vector<c64> rotated = p * std::polar(1.0f, 2.5f);
  FactorizeConfig mag;
  const auto r = factorize<c64>(b, rotated, mag);
  EXPECT_EQ(r.indices, (std::vector<Index>{1, 2, 3}));
  EXPECT_NEAR(r.similarity_magnitude, 1.0, 1e-4);
  EXPECT_NEAR(r.similarity_real, std::cos(2.5), 1e-4);
  EXPECT_TRUE(r.first_round);  // (another initialization of the round may have been accepted first)
}

TEST(Factorize, ThresholdRelaxesToTheFloorAndStops) {
  const auto b = random_books(4);
  const Vector<c64> noise = random_phasors<c64>(1024, 1, 77).col(0);  // no configuration matches
  FactorizeConfig cfg;
  cfg.max_inits = 2;
  cfg.threshold_floor = 0.9;
  const auto r = factorize<c64>(b, noise, cfg);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.inits, 2 * 10);  // thresholds 0.99, 0.98, ..., 0.90
  EXPECT_NEAR(r.threshold, 0.90, 1e-9);
  EXPECT_EQ(r.indices.size(), 3u);
  EXPECT_FALSE(r.reason.empty());
}

TEST(Factorize, CurrentConfigurationSeedsFirstInit) {
  const auto b = random_books(5);
  FactorizeConfig cfg;
  cfg.trace = true;
  const auto r = factorize<c64>(b, b.product({4, 5, 6}), cfg, {4, 5, 6});
  EXPECT_TRUE(r.first_init);
  ASSERT_EQ(r.trace.size(), 3u);
  EXPECT_NEAR(r.trace[0](0, 4), 1.0, 1e-5);  // starts on the given entry
  EXPECT_EQ(r.trace[2].cols(), 29);
}

TEST(Factorize, BatchIsDeterministicAcrossThreadCounts) {
  const auto b = random_books(6);
  Matrix<c64> t(1024, 6);
  for (int i = 0; i < 6; ++i) t.col(i) = b.product({i, i + 1, i + 2});
  const auto one = factorize_batch<c64>(b, t, {}, 1);
  const auto two = factorize_batch<c64>(b, t, {}, 2);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(one[i].indices, two[i].indices);
    EXPECT_EQ(one[i].inits, two[i].inits);
    EXPECT_EQ(one[i].indices, (std::vector<Index>{i, i + 1, i + 2}));
  }
}

TEST(Factorize, ExhaustiveFindsTheExactProduct) {
  const auto b = random_books(8);
  const auto r = exhaustive_search<c64>(b, b.product({10, 0, 28}));
  EXPECT_EQ(r.indices, (std::vector<Index>{10, 0, 28}));
  EXPECT_NEAR(r.similarity, 1.0, 1e-5);
  EXPECT_EQ(r.above_threshold, 1);
}

TEST(Factorize, SolutionsAreDistinctAndClosestIsChosen) {
  const Encoder enc(1024, 2, 0);
  std::vector<Matrix<c64>> books;
  for (Index m : {19, 23, 29}) {
    Eigen::MatrixXd pts(2, m);
    for (Index k = 0; k < m; ++k) pts.col(k) << std::cos(2 * M_PI * k / m), std::sin(2 * M_PI * k / m);
    books.push_back(enc.encode<c64>(pts));
  }
  const Codebooks<c64> b(books);
  FactorizeConfig cfg;
  cfg.seed = 1;
  const auto sols = factorize_solutions<c64>(b, enc.encode_point<c64>(Eigen::Vector2d(1.2, 0.5)), 20, cfg);
  for (std::size_t i = 0; i < sols.size(); ++i)
    for (std::size_t j = i + 1; j < sols.size(); ++j) EXPECT_NE(sols[i].indices, sols[j].indices);
  for (const auto& s : sols) EXPECT_GE(s.similarity, cfg.threshold);
  EXPECT_EQ(closest_configuration({{0, 0, 0}, {18, 1, 28}, {5, 5, 5}}, {0, 0, 0}, {19, 23, 29}, {true, true, true}), 0);
  EXPECT_EQ(closest_configuration({{9, 9, 9}, {18, 1, 28}}, {0, 0, 0}, {19, 23, 29}, {true, true, true}), 1);
  EXPECT_EQ(closest_configuration({{9, 9, 9}, {18, 1, 28}}, {0, 0, 0}, {19, 23, 29}, {false, false, false}), 0);
  EXPECT_EQ(closest_configuration({}, {0}, {3}, {true}), -1);
}

TEST(Factorize, BadInput) {
  EXPECT_THROW(Codebooks<c64>({}), std::invalid_argument);
  EXPECT_THROW(Codebooks<c64>({Matrix<c64>(16, 0)}), std::invalid_argument);
  EXPECT_THROW(Codebooks<c64>({random_phasors<c64>(16, 3, 0), random_phasors<c64>(8, 3, 0)}), std::invalid_argument);
  Matrix<c64> nan_book = random_phasors<c64>(16, 3, 0);
  nan_book(2, 1) = c64(std::numeric_limits<float>::quiet_NaN(), 0);
  EXPECT_THROW(Codebooks<c64>({nan_book}), std::invalid_argument);
  const auto b = random_books(9);
  const Vector<c64> p = b.product({0, 0, 0});
  EXPECT_THROW(factorize<c64>(b, Vector<c64>(p.head(100)), {}), std::invalid_argument);
  Vector<c64> zero = p;
  zero(5) = c64(0, 0);
  EXPECT_THROW(factorize<c64>(b, zero, {}), std::invalid_argument);
  Vector<c64> nanp = p;
  nanp(5) = c64(std::numeric_limits<float>::quiet_NaN(), 0);
  EXPECT_THROW(factorize<c64>(b, nanp, {}), std::invalid_argument);
  const auto bad = [&](auto mutate) {
    FactorizeConfig c;
    mutate(c);
    EXPECT_THROW(factorize<c64>(b, p, c), std::invalid_argument);
  };
  bad([](FactorizeConfig& c) { c.threshold = 0.0; });
  bad([](FactorizeConfig& c) { c.threshold = 1.5; });
  bad([](FactorizeConfig& c) { c.threshold = std::nan(""); });
  bad([](FactorizeConfig& c) { c.beta = 0.0; });
  bad([](FactorizeConfig& c) { c.max_iterations = 0; });
  bad([](FactorizeConfig& c) { c.max_inits = 0; });
  bad([](FactorizeConfig& c) { c.threshold_floor = 0.995; });
  bad([](FactorizeConfig& c) { c.threshold_step = 0.0; });
  EXPECT_THROW(factorize<c64>(b, p, {}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(factorize_batch<c64>(b, Matrix<c64>(1024, 0), {}), std::invalid_argument);
}

TEST(Factorize, AdmissibleFilterRejectsConfigurations) {
  const auto b = random_books(10);
  const Vector<c64> p = b.product({2, 3, 4});
  FactorizeConfig cfg;
  cfg.max_inits = 3;
  cfg.threshold_floor = 0.95;
  const auto none = factorize<c64>(b, p, cfg, {}, [](const std::vector<Index>&) { return false; });
  EXPECT_TRUE(none.indices.empty());
  EXPECT_FALSE(none.converged);
  EXPECT_EQ(none.inits, 3 * 5);  // 0.99 .. 0.95
  // Random codebooks have one solution, which every initialization finds: rejecting it leaves none
  // (decoded once per initialization, at convergence, without the read-out every iteration).
  int calls = 0;
  FactorizeConfig at_end = cfg;
  at_end.readout_every_iteration = false;
  const auto other = factorize<c64>(b, p, at_end, {}, [&](const std::vector<Index>& i) {
    ++calls;
    return i[0] != 2;
  });
  EXPECT_TRUE(other.indices.empty());
  EXPECT_EQ(calls, 15);
  // With the read-out every iteration, intermediate decodings are tested too: never the rejected one.
  calls = 0;
  const auto early = factorize<c64>(b, p, cfg, {}, [&](const std::vector<Index>& i) {
    ++calls;
    return i[0] != 2;
  });
  EXPECT_FALSE(early.converged);
  EXPECT_GE(calls, 15);
  if (!early.indices.empty()) {
    EXPECT_NE(early.indices[0], 2);
  }
  const auto all = factorize<c64>(b, p, cfg, {}, [](const std::vector<Index>&) { return true; });
  EXPECT_EQ(all.indices, (std::vector<Index>{2, 3, 4}));
}
