#include "lft/margins.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lft/interconnect.h"
#include "test_util.h"

namespace hinfdob::lft {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Closed forms are met to this (the crossings are solved to 1e-10 in log|L| / sin(phase)).
constexpr double kClosedFormTol = 1e-8;

StateSpace Siso(double a, double b, double c, double d, double ts) {
  return StateSpace(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b),
                    Eigen::MatrixXd::Constant(1, 1, c), Eigen::MatrixXd::Constant(1, 1, d), ts);
}

// L = a / (z - 1), a = k Ts: |L| = a / (2 sin(theta/2)), angle L = -(pi/2 + theta/2);
// gain crossover theta_c = 2 asin(a/2), PM = 90 deg - theta_c/2, phase crossover at
// Nyquist with GM = 2/a; ||S - 1/2|| peaks at Nyquist: alpha = 2 (2 - a)/(2 + a).
TEST(Margins, DiscreteIntegratorClosedForm) {
  const double ts = 0.01, k = 5.0, a = k * ts;
  const LoopMargins m = Margins(Siso(1.0, 1.0, a, 0.0, ts));
  ASSERT_TRUE(m.closed_loop_stable);
  const double thc = 2.0 * std::asin(a / 2.0);
  ASSERT_EQ(m.gain_crossovers.size(), 1u);
  EXPECT_NEAR(m.gain_crossovers[0].w, thc / ts, kClosedFormTol * thc / ts);
  const double pm = 90.0 - thc / 2.0 * 180.0 / kPi;
  EXPECT_NEAR(m.phase_margin_deg, pm, kClosedFormTol * 100);
  EXPECT_NEAR(m.delay_margin_s, pm * kPi / 180.0 / (thc / ts), 1e-9);
  EXPECT_NEAR(m.delay_margin_samples, m.delay_margin_s / ts, 1e-9);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
  EXPECT_NEAR(m.phase_crossovers[0].w, kPi / ts, 1e-9);
  EXPECT_NEAR(m.gain_margin_db, 20.0 * std::log10(2.0 / a), kClosedFormTol * 100);
  const double alpha = 2.0 * (2.0 - a) / (2.0 + a);
  EXPECT_NEAR(m.disk.alpha, alpha, 1e-7);
  EXPECT_NEAR(m.disk.gain_margin_db, 20 * std::log10((2 + alpha) / (2 - alpha)), 1e-5);
  EXPECT_NEAR(m.disk.phase_margin_deg, 2 * std::atan(alpha / 2) * 180 / kPi, 1e-5);
}

// Unstable closed loop: L = 3 / (z - 1) puts the closed-loop pole at -2.
TEST(Margins, UnstableLoopHasNoDiskMargin) {
  const LoopMargins m = Margins(Siso(1.0, 1.0, 3.0, 0.0, 0.01));
  EXPECT_FALSE(m.closed_loop_stable);
  EXPECT_EQ(m.disk.alpha, 0.0);
  // GM at Nyquist is 20 log10(2/3) < 0: the gain must drop to stabilize
  EXPECT_NEAR(m.gain_margin_db, 20 * std::log10(2.0 / 3.0), 1e-8);
}

// A loop with no gain crossing: |L| < 1 everywhere, PM infinite.
TEST(Margins, NoCrossoverGivesInfiniteMargins) {
  const LoopMargins m = Margins(Siso(0.5, 1.0, 0.2, 0.0, 0.01));  // 0.2/(z - 0.5), |L| <= 0.4
  EXPECT_TRUE(m.gain_crossovers.empty());
  EXPECT_TRUE(std::isinf(m.phase_margin_deg));
  EXPECT_TRUE(std::isinf(m.delay_margin_s));
}

// Independent method: a dense sweep (6e4 log points + Nyquist) counts the sign
// changes of log|L| and of Im L (with Re L < 0); every crossing it finds must be
// among ours (to the sweep's resolution) and the counts must agree.
TEST(Margins, AllCrossingsAgreeWithADenseSweep) {
  std::mt19937 rng(99);
  int multi_gain = 0, multi_phase = 0;
  for (int trial = 0; trial < 30; ++trial) {
    StateSpace L = testing::RandomStable(2 + trial % 7, 1, 1, rng, 0.98);
    L.D.setZero();
    const double peak = testing::MaxSv(testing::DirectEval(L, std::polar(1.0, 0.3)));
    L.C *= 3.0 / std::max(peak, 1e-3);  // |L| > 1 somewhere: crossings exist
    // every other loop gets a 4-sample delay: its phase wraps, several phase crossings
    if (trial % 2)
      for (int d = 0; d < 4; ++d) L = Series(L, Siso(0.0, 1.0, 1.0, 0.0, L.Ts));
    const LoopMargins m = Margins(L);
    std::vector<double> g_sweep, p_sweep;
    const int N = 60000;
    const double step = std::pow(10.0, 6.0 / N) - 1.0;  // relative grid step: the sweep's resolution
    auto at = [&](int i) { return i == N ? kPi : kPi * std::pow(10.0, -6.0 + 6.0 * i / N); };
    std::complex<double> prev = testing::DirectEval(L, std::polar(1.0, at(0)))(0, 0);
    for (int i = 1; i <= N; ++i) {
      const std::complex<double> cur = testing::DirectEval(L, std::polar(1.0, at(i)))(0, 0);
      if ((std::abs(prev) - 1) * (std::abs(cur) - 1) < 0) g_sweep.push_back(at(i) / L.Ts);
      if (prev.imag() * cur.imag() < 0 && cur.real() < 0) p_sweep.push_back(at(i) / L.Ts);
      prev = cur;
    }
    ASSERT_EQ(m.gain_crossovers.size(), g_sweep.size()) << "trial " << trial;
    for (size_t k = 0; k < g_sweep.size(); ++k) EXPECT_NEAR(m.gain_crossovers[k].w, g_sweep[k], step * g_sweep[k]);
    // ours may add the Nyquist point (L real negative there), which a sign test misses
    std::vector<double> ours;
    for (const auto& p : m.phase_crossovers)
      if (p.w < kPi / L.Ts * (1 - 1e-12) && p.w > 0) ours.push_back(p.w);
    ASSERT_EQ(ours.size(), p_sweep.size()) << "trial " << trial;
    for (size_t k = 0; k < p_sweep.size(); ++k) EXPECT_NEAR(ours[k], p_sweep[k], step * p_sweep[k]);
    for (const auto& g : m.gain_crossovers)
      EXPECT_NEAR(std::abs(testing::DirectEval(L, std::polar(1.0, g.w * L.Ts))(0, 0)), 1.0, 1e-9);
    multi_gain += g_sweep.size() > 1;
    multi_phase += p_sweep.size() > 1;
  }
  // the test exercises loops with several crossings of each kind
  EXPECT_GE(multi_gain, 3);
  EXPECT_GE(multi_phase, 3);
}

TEST(Margins, MagnitudeCrossingsOfAFirstOrderLowPass) {
  // H = (1 - p) / (z - p): |H|^2 = (1-p)^2 / (1 - 2p cos t + p^2) = 1/2 at cos t = 1 - (1-p)^2/(2p)
  const double p = 0.9, ts = 0.01;
  const auto w = MagnitudeCrossings(Siso(p, 1.0, 1.0 - p, 0.0, ts), std::sqrt(0.5));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0], std::acos(1 - (1 - p) * (1 - p) / (2 * p)) / ts, 1e-8);
}

}  // namespace
}  // namespace hinfdob::lft
