#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "books.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"

using namespace cmlarm;
using cmlarm_tests::random_books;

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
