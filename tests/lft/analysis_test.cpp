#include "lft/analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lft/interconnect.h"
#include "lft/transfer_function.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

StateSpace First(double pole, double gain) { return testing::FirstOrder(pole, gain, 0.1); }

TEST(Analysis, PolesAndSpectralRadius) {
  Eigen::MatrixXd A(3, 3);
  A << 0.5, 0.2, 0, -0.2, 0.5, 0, 0, 0, -0.9;
  const StateSpace s(A, Eigen::MatrixXd::Ones(3, 1), Eigen::MatrixXd::Ones(1, 3), Eigen::MatrixXd::Zero(1, 1), 0.1);
  const Roots p = Poles(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].real(), -0.9, 1e-15);
  EXPECT_NEAR(p[1].real(), 0.5, 1e-15);
  EXPECT_NEAR(p[1].imag(), 0.2, 1e-15);
  EXPECT_NEAR(SpectralRadius(s), 0.9, 1e-15);
  EXPECT_TRUE(IsStable(s));
  EXPECT_FALSE(IsStable(s, 0.2));
}

TEST(Analysis, InvariantZerosOfKnownModels) {
  Zpk z;
  z.Ts = 0.012;
  z.gain = 0.0055547;
  z.zeros = {-3.184, -0.2115, 0.5806};
  z.poles = {0.412, 0.929, 1.0, {-0.01535, 0.221}, {-0.01535, -0.221}};
  const Roots zz = InvariantZeros(ZpkToSs(z));
  ASSERT_EQ(zz.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(zz[i].real(), z.zeros[i].real(), 1e-9);
  // biproper: as many zeros as poles
  z.zeros.push_back(0.3);
  z.zeros.push_back(0.7);
  EXPECT_EQ(InvariantZeros(ZpkToSs(z)).size(), 5u);
}

TEST(Analysis, MinimalRealizationRemovesHiddenModes) {
  // 1/(z-0.5) in parallel with a mode that is uncontrollable, and a pole-zero cancellation.
  const StateSpace g = First(0.5, 1.0);
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << 0.5, 0, 0, 0.9;
  B << 1, 0;  // second mode uncontrollable
  C << 1, 1;
  const StateSpace s(A, B, C, D, 0.1);
  EXPECT_EQ(MinimalRealization(s).order(), 1);
  EXPECT_EQ(ControllablePart(s).order(), 1);
  EXPECT_EQ(ObservablePart(s).order(), 2);
  // (z-0.3)/(z-0.3) * 1/(z-0.5): cancellation removed
  Zpk c;
  c.Ts = 0.1;
  c.gain = 1.0;
  c.zeros = {0.3};
  c.poles = {0.3, 0.5};
  const StateSpace m = MinimalRealization(ZpkToSs(c));
  EXPECT_EQ(m.order(), 1);
  EXPECT_NEAR(Poles(m)[0].real(), 0.5, 1e-10);
  // The response is unchanged.
  for (double th : {0.1, 1.0, 3.0}) {
    const Complex zz = std::polar(1.0, th);
    EXPECT_NEAR(std::abs(testing::DirectEval(m, zz)(0, 0) - 1.0 / (zz - 0.5)), 0.0, 1e-12);
  }
  // Random minimal systems are kept whole.
  std::mt19937 rng(5);
  for (int n = 1; n <= 12; ++n) EXPECT_EQ(MinimalRealization(testing::RandomStable(n, 1, 1, rng)).order(), n);
}

TEST(Analysis, BalanceImprovesScalingAndKeepsResponse) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << 0.9, 1e6, 0, 0.5;
  B << 0, 1e-3;
  C << 1e-4, 0;
  const StateSpace s(A, B, C, D, 0.1);
  const StateSpace b = Balance(s);
  EXPECT_LT(b.A.cwiseAbs().maxCoeff(), 1e3);
  for (double th : {0.01, 1.0}) {
    const Complex z = std::polar(1.0, th);
    EXPECT_NEAR(std::abs(testing::DirectEval(b, z)(0, 0) - testing::DirectEval(s, z)(0, 0)), 0.0, 1e-12);
  }
}

TEST(Analysis, PbhFindsUncontrollableAndUnobservableModes) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << 1.2, 0, 0, 0.5;
  B << 0, 1;  // unstable mode 1.2 uncontrollable
  C << 1, 0;  // mode 0.5 unobservable
  const StateSpace s(A, B, C, D, 0.1);
  const Roots u = UncontrollableModes(s);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_NEAR(u[0].real(), 1.2, 1e-14);
  EXPECT_TRUE(UnobservableModes(s).empty());        // 0.5 is stable: not reported with margin 0
  EXPECT_EQ(UnobservableModes(s, 0.6).size(), 1u);  // reported when near-stable modes count
}

// H2 norm: c^2 / (1 - a^2) + d^2 for c/(z - a) + d in closed form, and, on a
// random stable model with a pole at 0.9995, the Gramian from the Kronecker
// form (I - A (x) A) vec P = vec(B B') and the impulse response summed directly.
TEST(Analysis, H2NormAgainstClosedFormAndKronecker) {
  StateSpace f = First(0.9, 2.0);
  f.D(0, 0) = 0.5;
  EXPECT_NEAR(H2Norm(f), std::sqrt(4.0 / (1 - 0.81) + 0.25), 1e-13);
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  const int n = 7;
  Eigen::MatrixXd A(n, n), B(n, 2), C(2, n);
  for (auto* M : {&A, &B, &C})
    for (Eigen::Index i = 0; i < M->size(); ++i) M->data()[i] = g(rng);
  A *= 0.9995 / SpectralRadius(StateSpace(A, B, C, Eigen::MatrixXd::Zero(2, 2), 0.1));
  const StateSpace s(A, B, C, Eigen::MatrixXd::Zero(2, 2), 0.1);
  Eigen::MatrixXd K = Eigen::MatrixXd::Identity(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) K.block(i * n, j * n, n, n) -= A(i, j) * A;
  const Eigen::MatrixXd BB = B * B.transpose();
  const Eigen::VectorXd p = K.fullPivLu().solve(Eigen::Map<const Eigen::VectorXd>(BB.data(), n * n));
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  const double kron = std::sqrt((C * P * C.transpose()).trace());
  EXPECT_NEAR(H2Norm(s), kron, 1e-9 * kron);
  double sum = 0.0;
  Eigen::MatrixXd Ak = B;
  for (int k = 0; k < 200000; ++k, Ak = (A * Ak).eval()) sum += (C * Ak).squaredNorm();
  EXPECT_NEAR(H2Norm(s), std::sqrt(sum), 1e-7 * kron);
  EXPECT_THROW(H2Norm(First(1.0, 1.0)), std::domain_error);
}

}  // namespace
}  // namespace hinfdob::lft
