#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "books.hpp"
#include "cmlarm/factorize.hpp"
#include "cmlarm/fpe.hpp"

using namespace cmlarm;
using cmlarm_tests::random_books;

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
