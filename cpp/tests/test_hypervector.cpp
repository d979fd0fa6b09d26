#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cmlarm/hypervector.hpp"

using namespace cmlarm;

TEST(Rng, SameSeedSameSequence) {
  // The sequence itself is checked against an independent Python xoshiro256** in tests/core/test_hypervector.py.
  Rng a(0), b(0), c(1);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(Rng(0).next(), c.next());
  Rng r(42);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(Rng, BelowIsInRangeAndCoversAll) {
  Rng r(7);
  std::vector<int> seen(5, 0);
  for (int i = 0; i < 1000; ++i) {
    const auto v = r.below(5);
    ASSERT_LT(v, 5u);
    ++seen[v];
  }
  for (int s : seen) EXPECT_GT(s, 150);
  EXPECT_THROW(r.below(0), std::invalid_argument);
}

TEST(RandomPhasors, UnitModulusAndReproducible) {
  const auto a = random_phasors<c64>(256, 3, 5);
  const auto b = random_phasors<c64>(256, 3, 5);
  EXPECT_EQ(a, b);
  EXPECT_NEAR((a.cwiseAbs().array() - 1.0f).abs().maxCoeff(), 0.0f, 1e-6f);
  const auto c = random_phasors<c128>(256, 3, 5);
  EXPECT_NEAR((c.cast<c64>() - a).cwiseAbs().maxCoeff(), 0.0f, 1e-6f);
  EXPECT_THROW(random_phasors<c64>(0, 1, 0), std::invalid_argument);
  EXPECT_THROW(random_phasors<c64>(4, 0, 0), std::invalid_argument);
}

TEST(Algebra, UnbindRecoversFactor) {
  const auto m = random_phasors<c64>(1024, 2, 1);
  const Matrix<c64> a = m.col(0), b = m.col(1);
  const Matrix<c64> p = cmlarm::bind<c64>(a, b);
  const Matrix<c64> back = cmlarm::unbind<c64>(p, a);
  EXPECT_LT((back - b).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_NEAR(similarity<c64>(back.col(0), b.col(0)), 1.0, 1e-5);
  EXPECT_LT(std::abs(similarity<c64>(p.col(0), a.col(0))), 0.1);
}

TEST(Algebra, BundleIsSimilarToItsParts) {
  const auto m = random_phasors<c64>(1024, 4, 2);
  const Vector<c64> q = bundle<c64>(m.leftCols(3));
  const auto s = similarity_all<c64>(q, m);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s(i), 1.0, 0.15);
  EXPECT_LT(std::abs(s(3)), 0.15);
}

TEST(Algebra, NormalizeHandlesZero) {
  Matrix<c64> a(3, 1);
  a << c64(3, 4), c64(0, 0), c64(-2, 0);
  const auto n = normalize<c64>(a);
  EXPECT_NEAR(std::abs(n(0, 0) - c64(0.6f, 0.8f)), 0.0f, 1e-6f);
  EXPECT_EQ(n(1, 0), c64(1, 0));
  EXPECT_EQ(n(2, 0), c64(-1, 0));
}

TEST(Algebra, NormalizeInChunksAgreesWithUnitEverywhere) {
  // Columns longer than one chunk (256), a block with an outer stride, and special values in some chunks
  // only: every element equals the scalar unit(z), to a float's rounding.
  Matrix<c64> big = random_phasors<c64>(700, 3, 11) * c64(2.5f, -1.0f);
  big(5, 0) = c64(0, 0);                    // zero -> 1
  big(300, 1) = c64(1e-30f, 1e-30f);        // |z|^2 underflows
  big(650, 1) = c64(3e38f, 3e38f);          // |z|^2 overflows
  big(699, 2) = c64(std::nanf(""), 1.0f);   // NaN stays NaN
  const Matrix<c64> before = big;
  auto block = big.block(0, 1, 700, 2);     // columns 1, 2 of a 3-column matrix
  normalize_in_place<c64>(block);
  auto first = big.leftCols(1);
  normalize_in_place<c64>(first);
  for (Index c = 0; c < 3; ++c)
    for (Index r = 0; r < 700; ++r) {
      const c64 want = unit(before(r, c));
      if (std::isnan(want.real())) {
        EXPECT_TRUE(std::isnan(big(r, c).real())) << r << "," << c;
        continue;
      }
      EXPECT_NEAR(std::abs(big(r, c) - want), 0.0f, 1e-6f) << r << "," << c;
    }
  EXPECT_EQ(big(5, 0), c64(1, 0));
  EXPECT_NEAR(std::abs(big(300, 1) - c64(std::sqrt(0.5f), std::sqrt(0.5f))), 0.0f, 1e-6f);
}

TEST(Similarity, RealAndMagnitude) {
  const auto m = random_phasors<c128>(512, 1, 3);
  const Vector<c128> a = m.col(0);
  const Vector<c128> rotated = a * std::polar(1.0, 2.0);
  EXPECT_NEAR(similarity<c128>(a, a), 1.0, 1e-12);
  EXPECT_NEAR(similarity<c128>(a, Vector<c128>(-a)), -1.0, 1e-12);
  EXPECT_NEAR(similarity<c128>(a, rotated), std::cos(2.0), 1e-12);
  EXPECT_NEAR(similarity_magnitude<c128>(a, rotated), 1.0, 1e-12);
}

TEST(Similarity, RandomVectorsArePseudoOrthogonal) {
  const auto m = random_phasors<c64>(1024, 60, 11);
  int above = 0, pairs = 0;
  for (int i = 0; i < 60; ++i)
    for (int j = i + 1; j < 60; ++j, ++pairs)
      if (std::abs(similarity<c64>(m.col(i), m.col(j))) >= 0.05) ++above;
  // sd of the real similarity is 1/sqrt(2d) = 0.022, so 0.05 is 2.3 sd: about 2 % of pairs.
  EXPECT_LT(static_cast<double>(above) / pairs, 0.05);
}

TEST(Cleanup, FindsNoisyVectorAndSaysNoMatch) {
  const auto m = random_phasors<c64>(1024, 10, 4);
  Vector<c64> q = m.col(6);
  const auto noise = random_phasors<c64>(1024, 1, 99);
  q = (q + Vector<c64>(noise.col(0))) ;  // sim with column 6 about 0.5
  const Match hit = cleanup<c64>(q, m, 0.3);
  EXPECT_TRUE(hit.found);
  EXPECT_EQ(hit.index, 6);
  const Match miss = cleanup<c64>(Vector<c64>(noise.col(0)), m, 0.3);
  EXPECT_FALSE(miss.found);
  EXPECT_LT(miss.similarity, 0.3);
}

TEST(BadInput, ShapesAndNaN) {
  const auto m = random_phasors<c64>(16, 2, 0);
  const Matrix<c64> a = m.col(0);
  const Matrix<c64> b = random_phasors<c64>(8, 1, 0);
  EXPECT_THROW(cmlarm::bind<c64>(a, b), std::invalid_argument);
  EXPECT_THROW(cmlarm::unbind<c64>(a, b), std::invalid_argument);
  EXPECT_THROW(similarity<c64>(a.col(0), b.col(0)), std::invalid_argument);
  EXPECT_THROW(bundle<c64>(Matrix<c64>(16, 0)), std::invalid_argument);
  Vector<c64> nan_q = m.col(0);
  nan_q(3) = c64(std::numeric_limits<float>::quiet_NaN(), 0);
  try {
    cleanup<c64>(nan_q, m, 0.5);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("query"), std::string::npos);
  }
  EXPECT_THROW(cleanup<c64>(m.col(0), m, std::nan("")), std::invalid_argument);
  EXPECT_THROW(similarity_all<c64>(b.col(0), m), std::invalid_argument);
}
