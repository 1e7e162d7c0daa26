// Gain range and delay margin in samples (issue 18's loop figures): closed
// forms, and the closed-loop poles on a dense sweep of gains.
#include "lft/robustness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lft/analysis.h"
#include "lft/interconnect.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

StateSpace FirstOrder(double a, double c) { return testing::FirstOrder(a, c, 0.01); }

// L = c / (z - a): the closed-loop pole a - k c is inside the unit circle for
// k in ((a - 1) / c, (a + 1) / c).
TEST(Robustness, FirstOrderGainRangeClosedForm) {
  for (auto [a, c] : {std::pair{0.5, 0.2}, {0.9, 0.05}, {-0.3, 0.4}, {0.99, 1.5}}) {
    const GainRange g = StableGainRange(FirstOrder(a, c));
    if ((a - 1) / c < 1 && 1 < (a + 1) / c) {
      ASSERT_TRUE(g.stable);
      EXPECT_NEAR(g.low, (a - 1) / c, 1e-9 * std::abs((a - 1) / c)) << a << " " << c;
      EXPECT_NEAR(g.high, (a + 1) / c, 1e-9 * std::abs((a + 1) / c)) << a << " " << c;
    } else {
      EXPECT_FALSE(g.stable);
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
    const GainRange g = StableGainRange(L);
    ASSERT_TRUE(g.stable);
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

}  // namespace
}  // namespace hinfdob::lft
