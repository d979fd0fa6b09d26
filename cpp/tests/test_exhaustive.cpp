#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "books.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"

using namespace cmlarm;
using cmlarm_tests::random_books;

TEST(Factorize, ExhaustiveFindsTheExactProduct) {
  const auto b = random_books(8);
  const auto r = exhaustive_search<c64>(b, b.product({10, 0, 28}));
  EXPECT_EQ(r.indices, (std::vector<Index>{10, 0, 28}));
  EXPECT_NEAR(r.similarity, 1.0, 1e-5);
  EXPECT_EQ(r.above_threshold, 1);
}
