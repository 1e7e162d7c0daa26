#include "lft/interconnect.h"

#include <gtest/gtest.h>

#include <random>

#include "lft/polynomial.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

using testing::DirectEval;
// Interconnection formulas are exact algebra; the only error is rounding in the
// dense evaluations of well-conditioned random models.
constexpr double kAlgebraTol = 1e-10;

const std::vector<Complex> kPoints{std::polar(1.0, 0.01), std::polar(1.0, 0.7), std::polar(1.0, 2.9),
                                   Complex(1.5, 0.2)};

TEST(Interconnect, SeriesParallelAppend) {
  std::mt19937 rng(11);
  const StateSpace a = testing::RandomStable(3, 2, 2, rng), b = testing::RandomStable(4, 2, 2, rng);
  const StateSpace s = Series(a, b), p = Parallel(a, b), q = Append(a, b);
  for (const auto& z : kPoints) {
    const Eigen::MatrixXcd ga = DirectEval(a, z), gb = DirectEval(b, z);
    EXPECT_LE((DirectEval(s, z) - gb * ga).norm(), kAlgebraTol);
    EXPECT_LE((DirectEval(p, z) - (ga + gb)).norm(), kAlgebraTol);
    Eigen::MatrixXcd blk = Eigen::MatrixXcd::Zero(4, 4);
    blk.topLeftCorner(2, 2) = ga;
    blk.bottomRightCorner(2, 2) = gb;
    EXPECT_LE((DirectEval(q, z) - blk).norm(), kAlgebraTol);
  }
}

TEST(Interconnect, FeedbackBothSigns) {
  std::mt19937 rng(12);
  const StateSpace g = testing::RandomStable(3, 1, 1, rng), k = testing::RandomStable(2, 1, 1, rng);
  for (int sign : {-1, +1}) {
    const StateSpace cl = Feedback(g, k, sign);
    for (const auto& z : kPoints) {
      const Complex gg = DirectEval(g, z)(0, 0), kk = DirectEval(k, z)(0, 0);
      EXPECT_LE(std::abs(DirectEval(cl, z)(0, 0) - gg / (1.0 - double(sign) * gg * kk)), kAlgebraTol);
    }
  }
}

TEST(Interconnect, LowerLftMatchesFormula) {
  std::mt19937 rng(13);
  // P: 2 exogenous + 1 control inputs, 1 performance + 2 measured outputs.
  const StateSpace P = testing::RandomStable(4, 3, 3, rng);
  const StateSpace K = testing::RandomStable(2, 2, 1, rng);
  const StateSpace cl = LftLower(P, K);
  ASSERT_EQ(cl.inputs(), 2);
  ASSERT_EQ(cl.outputs(), 1);
  for (const auto& z : kPoints) {
    const Eigen::MatrixXcd p = DirectEval(P, z), k = DirectEval(K, z);
    const Eigen::MatrixXcd P11 = p.topLeftCorner(1, 2), P12 = p.topRightCorner(1, 1);
    const Eigen::MatrixXcd P21 = p.bottomLeftCorner(2, 2), P22 = p.bottomRightCorner(2, 1);
    const Eigen::MatrixXcd f =
        P11 + P12 * k * (Eigen::MatrixXcd::Identity(2, 2) - P22 * k).inverse() * P21;
    EXPECT_LE((DirectEval(cl, z) - f).norm(), kAlgebraTol);
  }
}

TEST(Interconnect, UpperLftMatchesFormula) {
  std::mt19937 rng(14);
  const StateSpace P = testing::RandomStable(3, 3, 3, rng);  // Delta is 1x1 on the first channel
  const StateSpace Dl = testing::RandomStable(1, 1, 1, rng);
  const StateSpace cl = LftUpper(P, Dl);
  for (const auto& z : kPoints) {
    const Eigen::MatrixXcd p = DirectEval(P, z);
    const Complex d = DirectEval(Dl, z)(0, 0);
    const Eigen::MatrixXcd P11 = p.topLeftCorner(1, 1), P12 = p.topRightCorner(1, 2);
    const Eigen::MatrixXcd P21 = p.bottomLeftCorner(2, 1), P22 = p.bottomRightCorner(2, 2);
    const Eigen::MatrixXcd f = P22 + P21 * d * (1.0 / (1.0 - P11(0, 0) * d)) * P12;
    EXPECT_LE((DirectEval(cl, z) - f).norm(), kAlgebraTol);
  }
}

TEST(Interconnect, StarProductAssociatesWithLft) {
  // star(P, Q) then closing Q's remaining channels with K equals closing P with
  // F_l(Q, K): the Redheffer product is the composition of LFTs.
  std::mt19937 rng(15);
  const StateSpace P = testing::RandomStable(3, 3, 3, rng);  // nu = ny = 1
  const StateSpace Q = testing::RandomStable(2, 2, 2, rng);  // Q11 1x1, one more channel each
  const StateSpace K = testing::RandomStable(1, 1, 1, rng);
  const StateSpace lhs = LftLower(StarProduct(P, Q, 1, 1), K);
  const StateSpace rhs = LftLower(P, LftLower(Q, K));
  for (const auto& z : kPoints) EXPECT_LE((DirectEval(lhs, z) - DirectEval(rhs, z)).norm(), kAlgebraTol);
}

TEST(Interconnect, SelectPicksChannels) {
  std::mt19937 rng(16);
  const StateSpace s = testing::RandomStable(3, 3, 2, rng);
  const StateSpace t = Select(s, {1}, {2, 0});
  const Eigen::MatrixXcd g = DirectEval(s, kPoints[1]), h = DirectEval(t, kPoints[1]);
  EXPECT_EQ(h.rows(), 1);
  EXPECT_EQ(h.cols(), 2);
  EXPECT_LE(std::abs(h(0, 0) - g(1, 2)) + std::abs(h(0, 1) - g(1, 0)), kAlgebraTol);
  EXPECT_THROW(Select(s, {2}, {0}), std::invalid_argument);
}

TEST(Interconnect, IllPosedLoopThrows) {
  const StateSpace one = StateSpace::Gain(Eigen::MatrixXd::Ones(1, 1), 0.1);
  EXPECT_THROW(Feedback(one, one, +1), std::domain_error);  // 1 - 1*1 = 0
  EXPECT_NO_THROW(Feedback(one, one, -1));
}

TEST(Interconnect, MismatchedSampleTimesThrow) {
  const StateSpace a = StateSpace::Gain(Eigen::MatrixXd::Ones(1, 1), 0.1);
  const StateSpace b = StateSpace::Gain(Eigen::MatrixXd::Ones(1, 1), 0.2);
  EXPECT_THROW(Series(a, b), std::invalid_argument);
}

}  // namespace
}  // namespace hinfdob::lft
