// Gain range and delay margin in samples (issue 18's loop figures): closed
// forms, and the closed-loop poles on a dense sweep of gains.
#include "lft/robustness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lft/analysis.h"
#include "lft/interconnect.h"
#include "lft/transfer_function.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

StateSpace FirstOrder(double a, double c) { return testing::FirstOrder(a, c, 0.01); }

// L = c / (z - a): the closed-loop pole a - k c is inside the unit circle for
// k in ((a - 1) / c, (a + 1) / c).
TEST(Robustness, FirstOrderGainRangeClosedForm) {
  for (auto [a, c] : {std::pair{0.5, 0.2}, {0.9, 0.05}, {-0.3, 0.4}, {0.99, 1.5}}) {
    const GainRange g = StableGainRange(FirstOrder(a, c), /*include_negative=*/true);
    const GainRange gp = StableGainRange(FirstOrder(a, c));
    if ((a - 1) / c < 1 && 1 < (a + 1) / c) {
      ASSERT_TRUE(g.stable);
      EXPECT_NEAR(g.low, (a - 1) / c, 1e-9 * std::abs((a - 1) / c)) << a << " " << c;
      EXPECT_NEAR(g.high, (a + 1) / c, 1e-9 * std::abs((a + 1) / c)) << a << " " << c;
      // as a gain error (k > 0): the same upper end, the lower end clipped at 0
      ASSERT_TRUE(gp.stable);
      EXPECT_EQ(gp.high, g.high);
      if ((a - 1) / c <= 0)
        EXPECT_EQ(gp.low, 0.0) << a << " " << c;
      else
        EXPECT_EQ(gp.low, g.low) << a << " " << c;
    } else {
      EXPECT_FALSE(g.stable);
      EXPECT_FALSE(gp.stable);
    }
  }
}

// L = g / (z - 1): crossover at theta_c = 2 asin(g / 2), phase margin
// pi/2 - theta_c/2, so e samples of delay are stable while e theta_c < PM.
TEST(Robustness, IntegratorDelayMarginClosedForm) {
  for (double g : {0.1, 0.3, 0.02}) {
    const StateSpace L = FirstOrder(1.0, g);
    const double th = 2 * std::asin(g / 2), pm = M_PI / 2 - th / 2;
    const int expected = static_cast<int>(std::ceil(pm / th)) - 1;
    EXPECT_EQ(DelayMarginFromCrossovers(L), expected) << g;
    EXPECT_EQ(DelayMarginSamples(L, 500), expected) << g;
    EXPECT_LT(ClosedLoopSpectralRadius(WithDelay(L, expected), 1.0), 1.0);
    EXPECT_GE(ClosedLoopSpectralRadius(WithDelay(L, expected + 1), 1.0), 1.0);
  }
}

// On random stable loops, the range agrees with a dense sweep of k through the
// closed-loop poles (the sweep's step is the tolerance), and its ends are
// boundaries: stable just inside, unstable just outside.
TEST(Robustness, GainRangeMatchesADenseSweepOfClosedLoopPoles) {
  std::mt19937 rng(18);
  int checked = 0;
  for (int t = 0; t < 40 && checked < 12; ++t) {
    StateSpace L = testing::RandomStable(2 + t % 5, 1, 1, rng, 0.95);
    L.C *= 0.3;
    if (!(ClosedLoopSpectralRadius(L, 1.0) < 1.0)) continue;
    const GainRange g = StableGainRange(L, /*include_negative=*/true);
    ASSERT_TRUE(g.stable);
    const GainRange gp = StableGainRange(L);
    EXPECT_EQ(gp.high, g.high) << t;
    EXPECT_EQ(gp.low, std::max(0.0, g.low)) << t;
    const double step = 0.01;
    double lo = 1.0, hi = 1.0;
    while (hi < 50 && ClosedLoopSpectralRadius(L, hi + step) < 1.0) hi += step;
    while (lo > -50 && ClosedLoopSpectralRadius(L, lo - step) < 1.0) lo -= step;
    if (hi < 50) {
      EXPECT_NEAR(g.high, hi, 1.01 * step) << t;
      EXPECT_LT(ClosedLoopSpectralRadius(L, g.high * (1 - 1e-7)), 1.0);
      EXPECT_GE(ClosedLoopSpectralRadius(L, g.high * (1 + 1e-7)), 1.0 - 1e-9);
    } else {
      EXPECT_GE(g.high, 50.0) << t;
    }
    if (lo > -50) {
      EXPECT_NEAR(g.low, lo, 1.01 * step) << t;
    } else {
      EXPECT_LE(g.low, -50.0) << t;
    }
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

// The z channel's case: a loop that is stable for 0 < k < k_max but unstable
// for k < 0 (an integrator in G and one in the PID: k = -1 puts a pole outside
// the unit circle). The gain range is the positive interval, 0 at its lower
// end exactly (not a rounding-level 1e-12 from the integrators' crossings),
// and the closed-loop poles confirm both sides.
TEST(Robustness, TypeTwoLoopGainRangeStartsAtZero) {
  // L = C G, G = 0.02 / ((z - 1)(z - 0.8)), C = PI: 0.5 + 0.01 / (z - 1)
  const double ts = 0.01;
  auto tf = [ts](std::vector<double> n, std::vector<double> d) {
    Tf h;
    h.num = Eigen::Map<Eigen::VectorXd>(n.data(), static_cast<Eigen::Index>(n.size()));
    h.den = Eigen::Map<Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
    h.Ts = ts;
    return TfToSs(h);
  };
  const StateSpace G = tf({0.02}, {1.0, -1.8, 0.8});
  const StateSpace C = tf({0.5, -0.49}, {1.0, -1.0});
  const StateSpace L = Series(C, G);
  ASSERT_LT(ClosedLoopSpectralRadius(L, 1.0), 1.0);
  const GainRange g = StableGainRange(L);
  ASSERT_TRUE(g.stable);
  EXPECT_EQ(g.low, 0.0);
  EXPECT_GT(ClosedLoopSpectralRadius(L, -1.0), 1.0);  // the negative side is unstable
  for (double k : {1e-4, 1e-2, 0.5}) EXPECT_LT(ClosedLoopSpectralRadius(L, k), 1.0) << k;
  EXPECT_LT(ClosedLoopSpectralRadius(L, g.high * (1 - 1e-7)), 1.0);
  EXPECT_GE(ClosedLoopSpectralRadius(L, g.high * (1 + 1e-7)), 1.0 - 1e-9);
  const GainRange gn = StableGainRange(L, /*include_negative=*/true);
  EXPECT_EQ(gn.low, 0.0);  // stability is lost at k = 0 itself (the integrators)
}

}  // namespace
}  // namespace hinfdob::lft
