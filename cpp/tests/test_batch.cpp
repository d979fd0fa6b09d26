#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "books.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"

using namespace cmlarm;
using cmlarm_tests::random_books;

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
