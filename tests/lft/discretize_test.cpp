// Discretization of continuous models: the zero-order hold with whole and
// fractional delays against an independent sampled simulation of the
// continuous system, Tustin (plain and prewarped) and matched against closed
// forms, makeweight's three magnitudes, and the response check.
#include "lft/discretize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lft/freq_response.h"
#include "lft/analysis.h"

namespace hinfdob::lft {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 15 / (s (0.05 s + 1)) and a lightly damped mode times a lag: the shapes of a
// hover velocity channel and of an airframe with a flexible mode.
ContinuousModel Integrator() {
  Zpk z;
  z.Ts = 1.0;
  z.gain = 15.0 / 0.05;
  z.poles = {Complex(0.0, 0.0), Complex(-20.0, 0.0)};
  return ContinuousFromZpk(z);
}
ContinuousModel Resonant() {
  Zpk z;
  z.Ts = 1.0;
  const double w = 2 * kPi * 4.0, zeta = 0.05;
  const Complex p(-zeta * w, w * std::sqrt(1 - zeta * zeta));
  z.poles = {p, std::conj(p), Complex(-8.0, 0.0)};
  z.zeros = {Complex(-30.0, 0.0)};
  z.gain = 5.0;
  return ContinuousFromZpk(z);
}

// The continuous system driven by a held input u[k] on [k ts, (k+1) ts), delayed
// by delay_s, integrated with RK4 on steps of ts / sub (the delayed edges fall on
// step boundaries when delay_s is a multiple of ts / sub), sampled at k ts.
std::vector<double> SimulateHeld(const ContinuousModel& c, double ts, double delay_s, const std::vector<double>& u,
                                 int sub) {
  const Eigen::Index n = c.A.rows();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const double h = ts / sub;
  auto input = [&](double t) {  // u held, delayed; evaluated inside a step, never on an edge
    const double td = t - delay_s;
    if (td < 0) return 0.0;
    const size_t k = static_cast<size_t>(std::floor(td / ts));
    return k < u.size() ? u[k] : 0.0;
  };
  std::vector<double> y;
  for (size_t k = 0; k < u.size(); ++k) {
    const double t0 = k * ts;
    y.push_back((c.C * x)(0) + c.D(0, 0) * input(t0 + 1e-12 * ts));
    for (int i = 0; i < sub; ++i) {
      const double t = t0 + i * h, v = input(t + 0.5 * h);  // constant over the step
      auto f = [&](const Eigen::VectorXd& z) { return (c.A * z + c.B * v).eval(); };
      const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  return y;
}

std::vector<double> RunDiscrete(const StateSpace& d, const std::vector<double>& u) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(d.order());
  std::vector<double> y;
  for (double v : u) {
    y.push_back((d.C * x)(0) + d.D(0, 0) * v);
    x = (d.A * x + d.B * v).eval();
  }
  return y;
}

TEST(Discretize, ZohWithWholeAndFractionalDelaysMatchesASampledSimulation) {
  const double ts = 0.004;
  std::vector<double> u(400);
  for (size_t k = 0; k < u.size(); ++k) u[k] = std::sin(0.05 * k) + (k % 37 < 5 ? 0.5 : 0.0);
  for (const ContinuousModel& c : {Integrator(), Resonant()})
    for (double delay : {0.0, 0.004, 0.005, 0.0092, 0.012}) {
      const StateSpace d = DiscretizeZoh(c, ts, delay);
      const std::vector<double> yd = RunDiscrete(d, u), yc = SimulateHeld(c, ts, delay, u, 1000);
      double peak = 0, err = 0;
      for (size_t k = 0; k < u.size(); ++k) {
        peak = std::max(peak, std::abs(yc[k]));
        err = std::max(err, std::abs(yd[k] - yc[k]));
      }
      EXPECT_LT(err, 1e-9 * peak) << "delay " << delay << " s: the hold is exact at the samples";
      // the delay adds its states: whole samples, plus one for a fraction
      const int whole = static_cast<int>(std::floor(delay / ts + 1e-9));
      const bool frac = std::abs(delay - whole * ts) > 1e-12;
      EXPECT_EQ(d.order(), c.A.rows() + whole + (frac ? 1 : 0)) << delay;
      EXPECT_LE(DiscretizationMismatch(c, d, delay), 1.0) << delay;
    }
}

TEST(Discretize, TustinIsTheBilinearMapInClosedForm) {
  // b / (s + a) -> b (z + 1) / ((alpha + a) z - (alpha - a)), alpha = 2 / ts
  const double a = 3.0, b = 2.0, ts = 0.01, alpha = 2 / ts;
  Zpk z;
  z.Ts = 1.0;
  z.gain = b;
  z.poles = {Complex(-a, 0.0)};
  const StateSpace d = DiscretizeTustin(ContinuousFromZpk(z), ts);
  const FrequencyEvaluator ev(d);
  for (double th : {0.001, 0.3, 1.5, 3.0}) {
    const Complex q = std::polar(1.0, th);
    const Complex closed = b * (q + 1.0) / ((alpha + a) * q - (alpha - a));
    EXPECT_NEAR(std::abs(ev(q)(0, 0) - closed), 0.0, 1e-12 * std::abs(closed)) << th;
  }
}

TEST(Discretize, PrewarpedTustinIsExactAtItsFrequency) {
  const ContinuousModel c = Resonant();
  const double ts = 0.02, f = 4.0;  // the mode's frequency, a fifth of Nyquist
  const StateSpace plain = DiscretizeTustin(c, ts), warped = DiscretizeTustin(c, ts, f);
  const double w = 2 * kPi * f;
  const Complex hc = ContinuousResponse(c, Complex(0.0, w));
  const Complex hw = FrequencyEvaluator(warped)(std::polar(1.0, w * ts))(0, 0);
  const Complex hp = FrequencyEvaluator(plain)(std::polar(1.0, w * ts))(0, 0);
  EXPECT_NEAR(std::abs(hw - hc), 0.0, 1e-9 * std::abs(hc));
  EXPECT_GT(std::abs(hp - hc), 1e-3 * std::abs(hc)) << "plain Tustin warps the mode";
}

TEST(Discretize, MatchedMapsPolesAndZerosAndMatchesTheLowFrequencyGain) {
  const double ts = 0.01;
  Zpk z;
  z.Ts = 1.0;
  z.gain = 12.0;
  z.zeros = {Complex(-5.0, 0.0)};
  z.poles = {Complex(0.0, 0.0), Complex(-2.0, 3.0), Complex(-2.0, -3.0)};  // relative degree 2
  const Zpk d = DiscretizeMatched(z, ts);
  ASSERT_EQ(d.poles.size(), 3u);
  ASSERT_EQ(d.zeros.size(), 2u) << "one of the two zeros at infinity goes to z = -1";
  bool one = false, minus_one = false, mapped = false;
  for (const Complex& p : d.poles) one = one || std::abs(p - 1.0) < 1e-15;
  for (const Complex& q : d.zeros) {
    minus_one = minus_one || std::abs(q + 1.0) < 1e-15;
    mapped = mapped || std::abs(q - std::exp(-5.0 * ts)) < 1e-15;
  }
  EXPECT_TRUE(one && minus_one && mapped);
  for (const Complex& p : d.poles) {
    if (p.imag() > 0) {
      EXPECT_NEAR(std::abs(p - std::exp(Complex(-2.0, 3.0) * ts)), 0.0, 1e-15);
    }
  }
  const double w0 = kMatchedGainTheta / ts;
  const Complex hc = Evaluate(z, Complex(0.0, w0)), hd = Evaluate(d, std::polar(1.0, w0 * ts));
  EXPECT_NEAR(std::abs(hd), std::abs(hc), 1e-12 * std::abs(hc));
  EXPECT_GT(std::real(hc * std::conj(hd)), 0.0) << "same sign";
  EXPECT_LE(DiscretizationMismatch(ContinuousFromZpk(z), ZpkToSs(d), 0.0), 1.0);
}

TEST(Discretize, MakeWeightHasItsThreeMagnitudes) {
  for (auto [dc, hf, f, m] : {std::tuple{100.0, 0.0, 0.008, 70.7}, std::tuple{0.01, 100.0, 10.0, 10.0},
                              std::tuple{2.0, 0.5, 3.0, 1.0}}) {
    const Zpk w = MakeWeight(dc, hf, f, m);
    EXPECT_NEAR(std::abs(Evaluate(w, Complex(0.0, 0.0))), dc, 1e-12 * dc);
    EXPECT_NEAR(std::abs(Evaluate(w, Complex(0.0, 1e12))), hf, 1e-6 * std::max(hf, 1.0));
    EXPECT_NEAR(std::abs(Evaluate(w, Complex(0.0, 2 * kPi * f))), m, 1e-12 * m);
  }
  EXPECT_THROW(MakeWeight(1.0, 2.0, 1.0, 3.0), std::invalid_argument);  // mag outside (dc, hf)
}

// The check fails a discrete model that is not the continuous one (1 % of
// gain). A sample of timing error (|e^{-j theta} - 1| ~ theta) is within its
// first-order allowance, as the hold's own half sample is; the delay's
// arithmetic is checked against the sampled simulation above instead. A mode
// beyond Nyquist is refused by the spec before (tests/io/spec_test.cpp).
TEST(Discretize, TheCheckCatchesAWrongModel) {
  const ContinuousModel c = Integrator();
  StateSpace d = DiscretizeZoh(c, 0.004);
  EXPECT_LE(DiscretizationMismatch(c, d, 0.0), 1.0);
  StateSpace off = d;
  off.C *= 1.01;
  EXPECT_GT(DiscretizationMismatch(c, off, 0.0), 1.0);
  EXPECT_LE(DiscretizationMismatch(c, DiscretizeZoh(c, 0.004, 0.004), 0.004), 1.0);
}

}  // namespace
}  // namespace hinfdob::lft
