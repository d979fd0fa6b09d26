#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cmlarm/fpe.hpp"

using namespace cmlarm;

namespace {
Eigen::VectorXd pt(double a, double b) { return Eigen::Vector2d(a, b); }
}  // namespace

TEST(Encoder, AdditiveInTheExponent) {
  const Encoder e(1024, 2, 3);
  const Vector<c64> p = e.encode_point<c64>(pt(0.3, -1.1)).cwiseProduct(e.encode_point<c64>(pt(1.2, 2.0)));
  const Vector<c64> q = e.encode_point<c64>(pt(1.5, 0.9));
  EXPECT_LT((p - q).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(Encoder, Equation9) {
  const Encoder e(1024, 2, 8);
  const auto enc = [&](double a, double b) { return e.encode_point<c128>(pt(a, b)); };
  const Vector<c128> lhs = enc(3, 4);
  const Vector<c128> mid = enc(1, 2.2).cwiseProduct(enc(2, 1.8));
  const Vector<c128> rhs = enc(5, 5).cwiseProduct(enc(2, 1).conjugate());
  EXPECT_LT((lhs - mid).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Encoder, OriginIsAllOnesAndBasesArePowersOne) {
  const Encoder e(64, 3, 1);
  const Vector<c64> o = e.encode_point<c64>(Eigen::Vector3d::Zero());
  EXPECT_LT((o.array() - c64(1, 0)).abs().maxCoeff(), 1e-7f);
  const Matrix<c64> x = e.bases<c64>();
  EXPECT_LT((e.encode_point<c64>(Eigen::Vector3d(0, 1, 0)) - x.col(1)).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(Encoder, SimilarityFollowsKernel) {
  const Encoder e(1024, 2, 21);
  const Vector<c64> p0 = e.encode_point<c64>(pt(0.4, 0.7));
  const double tol = 4.0 / std::sqrt(1024.0);
  for (double dx : {0.0, 0.05, 0.1, 0.25, 0.5, 1.0})
    for (double dy : {0.0, 0.1, 0.3}) {
      const Vector<c64> p = e.encode_point<c64>(pt(0.4 + dx, 0.7 + dy));
      EXPECT_NEAR(similarity<c64>(p0, p), e.kernel(pt(dx, dy)), tol) << dx << "," << dy;
    }
  EXPECT_NEAR(e.kernel(pt(0, 0)), 1.0, 1e-15);
  EXPECT_NEAR(e.kernel(pt(0.5, 0)), 0.0, 1e-12);  // sin(pi)/pi
  EXPECT_NEAR(e.kernel(pt(0.25, 0)), 2.0 / M_PI, 1e-12);
}

TEST(Encoder, BandwidthScales) {
  const Encoder wide(256, 2, 4, 2.0), unit(256, 2, 4, 1.0);
  EXPECT_LT((wide.encode_point<c64>(pt(1.0, 0.6)) - unit.encode_point<c64>(pt(0.5, 0.3))).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(Encoder, BatchEqualsSingle) {
  const Encoder e(128, 2, 9);
  Eigen::MatrixXd pts(2, 3);
  pts << 0, 1, -2.5, 0, 0.5, 3;
  const Matrix<c64> b = e.encode<c64>(pts);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Vector<c64>(b.col(i)), e.encode_point<c64>(pts.col(i)));
}

TEST(Encoder, SameSeedSameBases) {
  EXPECT_EQ(Encoder(64, 2, 5).phases(), Encoder(64, 2, 5).phases());
  EXPECT_NE(Encoder(64, 2, 5).phases(), Encoder(64, 2, 6).phases());
}

TEST(Encoder, BadInput) {
  EXPECT_THROW(Encoder(0), std::invalid_argument);
  EXPECT_THROW(Encoder(16, 0), std::invalid_argument);
  EXPECT_THROW(Encoder(16, 2, 0, 0.0), std::invalid_argument);
  EXPECT_THROW(Encoder(16, 2, 0, std::nan("")), std::invalid_argument);
  const Encoder e(16);
  EXPECT_THROW(e.encode_point<c64>(Eigen::Vector3d(1, 2, 3)), std::invalid_argument);
  EXPECT_THROW(e.encode_point<c64>(pt(std::numeric_limits<double>::infinity(), 0)), std::invalid_argument);
  EXPECT_THROW(e.encode<c64>(Eigen::MatrixXd(2, 0)), std::invalid_argument);
  Matrix<c64> wrong(16, 2);
  EXPECT_THROW(e.encode_into<c64>(Eigen::MatrixXd::Zero(2, 3), wrong), std::invalid_argument);
}

TEST(Circular, RepeatsAfterMAndIsOrthogonal) {
  const Index m = 11;
  const auto s = circular_states<c64>(1024, m, 3);
  const Vector<c64> step = circular_step<c64>(s);
  for (Index k = 0; k + 1 < m; ++k)
    EXPECT_LT((Vector<c64>(s.col(k).cwiseProduct(step)) - s.col(k + 1)).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_LT((Vector<c64>(s.col(m - 1).cwiseProduct(step)) - s.col(0)).cwiseAbs().maxCoeff(), 1e-4f);
  for (Index k = 1; k < m; ++k) EXPECT_LT(std::abs(similarity<c64>(s.col(0), s.col(k))), 0.12);
}

TEST(Circular, LiteralReadingIsParallel) {
  const Index m = 8;
  const auto s = circular_states<c128>(256, m, 3, true);
  for (Index k = 0; k < m; ++k) {
    EXPECT_NEAR(similarity<c128>(s.col(0), s.col(k)), std::cos(2 * M_PI * k / m), 1e-9);
    EXPECT_NEAR(similarity_magnitude<c128>(s.col(0), s.col(k)), 1.0, 1e-9);
  }
  EXPECT_THROW(circular_states<c64>(16, 1, 0), std::invalid_argument);
  EXPECT_THROW(circular_states<c64>(0, 4, 0), std::invalid_argument);
}
