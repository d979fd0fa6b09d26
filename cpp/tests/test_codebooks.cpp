#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <thread>
#include <vector>

#include "books.hpp"
#include "cmlarm/factorize.hpp"

using namespace cmlarm;
using cmlarm_tests::random_books;

namespace {
/// The ridge projection's matrices computed afresh, as the factorizer's engine computed them for every
/// call before Codebooks kept them.
std::pair<Matrix<c64>, Matrix<c64>> fresh_ridge(const Codebooks<c64>& books, Index k, double ridge) {
  Matrix<c64> g = books.gram(k);
  g.diagonal().array() += static_cast<float>(ridge) * g.diagonal().real().mean();
  const Matrix<c64> g_inv = g.ldlt().solve(Matrix<c64>::Identity(g.rows(), g.cols()));
  return {books[k].conjugate() * g_inv.transpose(), g};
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

TEST(Codebooks, RidgeProjectionsEqualAFreshComputation) {
  const auto b = random_books(11);
  for (double ridge : {FactorizeConfig{}.ridge, 0.1}) {
    const auto proj = b.projection(ridge);
    ASSERT_EQ(proj->gram.size(), 3u);
    for (Index k = 0; k < b.count(); ++k) {
      const auto [coef, gram] = fresh_ridge(b, k, ridge);
      EXPECT_TRUE(proj->coefficients_transposed[static_cast<std::size_t>(k)] == coef) << "ridge " << ridge << ", k " << k;
      EXPECT_TRUE(proj->gram[static_cast<std::size_t>(k)] == gram);
    }
  }
  const auto pinv = b.projection(0.0);  // ridge 0: the pseudo-inverse
  for (Index k = 0; k < b.count(); ++k) {
    EXPECT_TRUE(pinv->coefficients_transposed[static_cast<std::size_t>(k)] == b.pinv_transposed(k));
    EXPECT_TRUE(pinv->gram[static_cast<std::size_t>(k)] == Matrix<c64>(b[k].adjoint() * b[k]));
  }
  EXPECT_THROW(b.projection(-0.1), std::invalid_argument);
  EXPECT_THROW(b.projection(std::nan("")), std::invalid_argument);
}

TEST(Codebooks, RidgeProjectionsAreSharedBetweenCallsCopiesAndThreads) {
  const auto b = random_books(12);
  EXPECT_EQ(b.projection(0.0).get(), b.projection(0.0).get());
  EXPECT_EQ(b.projection(FactorizeConfig{}.ridge).get(), b.projection(FactorizeConfig{}.ridge).get());
  const auto first = b.projection(0.25);
  EXPECT_EQ(first.get(), b.projection(0.25).get());
  const Codebooks<c64> copy = b;
  EXPECT_EQ(copy.projection(0.25).get(), first.get());
  std::vector<const ProjectionMatrices<c64>*> seen(4, nullptr);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < seen.size(); ++t) threads.emplace_back([&, t] { seen[t] = b.projection(0.5).get(); });
  for (auto& t : threads) t.join();
  for (const auto* s : seen) EXPECT_EQ(s, seen[0]);
  // Many other ridge values evict the oldest; a pointer held stays valid, a new one is computed alike.
  for (int i = 1; i <= 20; ++i) b.projection(0.01 * i + 1.0);
  const auto again = b.projection(0.25);
  EXPECT_TRUE(again->coefficients_transposed[1] == first->coefficients_transposed[1]);
}

TEST(Codebooks, FactorizationsWithACachedRidgeRepeatExactly) {
  const auto b = random_books(13);
  FactorizeConfig cfg;
  cfg.ridge = 0.07;
  cfg.seed = 3;
  const Vector<c64> p = b.product({4, 8, 15});
  const auto one = factorize<c64>(b, p, cfg);  // computes the projection
  const auto two = factorize<c64>(b, p, cfg);  // reuses it
  EXPECT_EQ(one.indices, two.indices);
  EXPECT_EQ(one.similarity, two.similarity);
  EXPECT_EQ(one.iterations, two.iterations);
  EXPECT_EQ(one.indices, (std::vector<Index>{4, 8, 15}));
}
