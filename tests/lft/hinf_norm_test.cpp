#include "lft/hinf_norm.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The algorithm promises relative accuracy 1e-8 (HinfNormOptions::rel_tol).
constexpr double kNormRelTol = 1e-8;

// Independent reference: a dense sweep (uniform in theta and log-spaced near 0),
// then golden-section refinement around the best few grid points.
double SweepNorm(const StateSpace& s, double* theta = nullptr) {
  std::vector<double> grid;
  const int N = 6000;
  for (int i = 0; i <= N; ++i) grid.push_back(kPi * i / N);
  for (double t : LogGrid(1e-7, 1e-2, 500)) grid.push_back(t);
  std::sort(grid.begin(), grid.end());
  auto f = [&](double th) { return testing::MaxSv(testing::DirectEval(s, std::polar(1.0, th))); };
  std::vector<std::pair<double, size_t>> vals;
  for (size_t i = 0; i < grid.size(); ++i) vals.push_back({f(grid[i]), i});
  std::partial_sort(vals.begin(), vals.begin() + 5, vals.end(), std::greater<>());
  double best = 0.0, best_th = 0.0;
  for (int k = 0; k < 5; ++k) {
    const size_t i = vals[k].second;
    double a = grid[i == 0 ? 0 : i - 1], b = grid[std::min(i + 1, grid.size() - 1)];
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 200 && b - a > 1e-15; ++it) {
      const double c = b - gr * (b - a), d = a + gr * (b - a);
      if (f(c) > f(d)) b = d; else a = c;
    }
    for (double t : {a, b, grid[i]})
      if (f(t) > best) { best = f(t); best_th = t; }
  }
  if (theta) *theta = best_th;
  return best;
}

TEST(HinfNorm, FirstOrderClosedForm) {
  for (double a : {0.5, 0.9, 0.999, -0.8}) {
    Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D = Eigen::MatrixXd::Zero(1, 1);
    A << a;
    B << 1;
    C << 2.0;
    const auto r = HinfNorm(StateSpace(A, B, C, D, 0.01));
    EXPECT_NEAR(r.value, 2.0 / (1.0 - std::abs(a)), kNormRelTol * 2.0 / (1.0 - std::abs(a)));
    EXPECT_NEAR(r.peak_theta, a > 0 ? 0.0 : kPi, 1e-6);
    EXPECT_TRUE(r.stable);
  }
}

TEST(HinfNorm, LightlyDampedResonanceClosedForm) {
  // G = (1 - r)^2-ish resonance: poles r e^{+-j w0}, peak near w0.
  const double r = 0.999, w0 = 0.7;
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << r * std::cos(w0), r * std::sin(w0), -r * std::sin(w0), r * std::cos(w0);
  B << 0, 1;
  C << 1, 0;
  const StateSpace s(A, B, C, D, 0.01);
  double th_ref = 0.0;
  const double ref = SweepNorm(s, &th_ref);
  const auto res = HinfNorm(s);
  EXPECT_NEAR(res.value, ref, kNormRelTol * ref);
  EXPECT_NEAR(res.peak_theta, th_ref, 1e-4);
  EXPECT_NEAR(res.peak_w, res.peak_theta / 0.01, 1e-12);
}

TEST(HinfNorm, StaticGainAndAllPass) {
  Eigen::MatrixXd D(2, 2);
  D << 3, 0, 0, 4;
  EXPECT_NEAR(HinfNorm(StateSpace::Gain(D, 0.1)).value, 4.0, 1e-14);
  // all-pass (z - 1/a)/(z - a) * a has |G| = 1 everywhere
  const double a = 0.6;
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), Dd(1, 1);
  A << a;
  B << 1;
  C << (a - 1.0 / a) * a;
  Dd << a;
  EXPECT_NEAR(HinfNorm(StateSpace(A, B, C, Dd, 0.1)).value, 1.0, 1e-8);
}

TEST(HinfNorm, PoleOnUnitCircleIsInfinite) {
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D = Eigen::MatrixXd::Zero(1, 1);
  A << 1.0;
  B << 1;
  C << 1;
  const auto r = HinfNorm(StateSpace(A, B, C, D, 0.1));
  EXPECT_FALSE(r.finite);
  EXPECT_TRUE(std::isinf(r.value));
}

TEST(HinfNorm, RandomStableSystemsMatchDenseSweep) {
  std::mt19937 rng(2024);
  for (int n = 1; n <= 40; ++n) {
    const int m = 1 + n % 3, p = 1 + (n / 3) % 2;
    const StateSpace s = testing::RandomStable(n, m, p, rng, 0.995);
    const auto res = HinfNorm(s);
    const double ref = SweepNorm(s);
    // never below a measured point, and within the promised accuracy of the refined sweep
    EXPECT_GE(res.value, ref * (1.0 - kNormRelTol)) << "n=" << n;
    EXPECT_LE(res.value, ref * (1.0 + kNormRelTol)) << "n=" << n;
    EXPECT_GE(res.upper_bound, res.value);
    // the reported peak attains the value (two evaluation methods: rounding times cond(zI - A))
    EXPECT_NEAR(testing::MaxSv(testing::DirectEval(s, std::polar(1.0, res.peak_theta))), res.value,
                1e-10 * res.value);
  }
}

}  // namespace
// The fallback of SingularValueCrossings (Francis QR on the shift-and-inverted
// pencil, used when QZ does not converge) finds the crossings QZ finds, on
// random models and on the lightly damped resonance.
TEST(HinfNorm, ShiftInvertFallbackFindsTheCrossingsQzFinds) {
  std::mt19937 rng(7);
  std::vector<StateSpace> models;
  for (int k = 0; k < 20; ++k) models.push_back(testing::RandomStable(2 + k % 6, 1 + k % 2, 1 + k % 3, rng));
  {
    const double r = 0.999, w0 = 0.7;
    Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
    A << r * std::cos(w0), r * std::sin(w0), -r * std::sin(w0), r * std::cos(w0);
    B << 0, 1;
    C << 1, 0;
    models.push_back(StateSpace(A, B, C, D, 0.01));
  }
  int compared = 0;
  for (const StateSpace& s : models) {
    const double g = 0.7 * HinfNorm(s).value;  // a level with crossings
    if (!(g > MaxSingularValue(s.D.cast<Complex>()))) continue;
    const auto qz = SingularValueCrossings(s, g, 1e-5, CrossingMethod::kQz);
    const auto si = SingularValueCrossings(s, g, 1e-5, CrossingMethod::kShiftInvert);
    ASSERT_EQ(qz.size(), si.size());
    if (qz.empty()) continue;  // sigma_max stays above the level (a flat response)
    for (size_t i = 0; i < qz.size(); ++i) EXPECT_NEAR(qz[i], si[i], 1e-6);
    ++compared;
  }
  EXPECT_GE(compared, 10);
}

// No loop of lft/ spins on a non-finite model: the norm, the poles and the
// balancing refuse it (std::domain_error), including a model whose entries are
// finite but whose row sums overflow.
TEST(HinfNorm, NonFiniteModelsAreRefusedNotIterated) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  A << 0.5, 0, 0, 0.2;
  B << 1, 1;
  C << 1, 1;
  StateSpace s(A, B, C, D, 0.01);
  s.A(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(HinfNorm(s), std::domain_error);
  EXPECT_THROW(Poles(s), std::domain_error);
  s.A(0, 1) = std::nan("");
  EXPECT_THROW(Balance(s), std::domain_error);
  s.A(0, 1) = 1e308;
  s.B(0, 0) = 1e308;
  EXPECT_THROW(Balance(s), std::domain_error);
}

}  // namespace hinfdob::lft
