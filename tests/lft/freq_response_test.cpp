#include "lft/freq_response.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

namespace hinfdob::lft {
namespace {

// Hessenberg elimination vs a dense LU: both backward stable, so agreement is
// rounding times the condition of zI - A (moderate for these random models).
constexpr double kEvalRelTol = 1e-9;

TEST(FreqResponse, HessenbergMatchesDenseSolve) {
  std::mt19937 rng(21);
  for (int n : {1, 2, 5, 13, 40}) {
    const StateSpace s = testing::RandomStable(n, 2, 3, rng, 0.995);
    const FrequencyEvaluator ev(s);
    for (double th : LogGrid(1e-4, 3.14, 50)) {
      const Complex z = std::polar(1.0, th);
      const Eigen::MatrixXcd a = ev(z), b = testing::DirectEval(s, z);
      EXPECT_LE((a - b).norm(), kEvalRelTol * std::max(1.0, b.norm())) << "n=" << n << " th=" << th;
    }
    EXPECT_LE((ev(Complex(2.0, 1.0)) - FrequencyResponse(s, Complex(2.0, 1.0))).norm(), 1e-9);
  }
}

TEST(FreqResponse, FirstOrderClosedForm) {
  // G = 0.5/(z - 0.8): |G(e^{j th})| = 0.5/|e^{j th} - 0.8|
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  A << 0.8;
  B << 1;
  C << 0.5;
  D << 0;
  const FrequencyEvaluator ev(StateSpace(A, B, C, D, 0.1));
  for (double th : {0.0, 0.3, 3.14159}) EXPECT_NEAR(ev.MaxSingularValue(th), 0.5 / std::abs(std::polar(1.0, th) - 0.8), 1e-14);
  EXPECT_NEAR(std::abs(ev.AtFrequency(3.0)(0, 0)), 0.5 / std::abs(std::polar(1.0, 0.3) - 0.8), 1e-14);
}

TEST(FreqResponse, LogGridEndpoints) {
  const auto w = LogGrid(0.1, 100.0, 4);
  ASSERT_EQ(w.size(), 4u);
  EXPECT_NEAR(w[0], 0.1, 1e-15);
  EXPECT_NEAR(w[1], 1.0, 1e-14);
  EXPECT_NEAR(w[3], 100.0, 1e-12);
}

}  // namespace
}  // namespace hinfdob::lft
