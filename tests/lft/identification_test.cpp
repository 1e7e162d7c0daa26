// Identification from a simulated closed-loop chirp experiment, as PX4's
// excitation runs one: a log chirp injected at the plant input with the PID in
// the loop and noise on the measurement; the plant a zero-order hold of
// K e^{-s tau} / (s (T s + 1)) with a fractional delay.
#include "lft/identification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lft/discretize.h"
#include "lft/freq_response.h"

namespace hinfdob::lft {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Truth {
  double K, T, tau, ts;
};

struct Experiment {
  std::vector<double> u, y, r;
};

// PID u = -(kp e + ki sum e ts + kd de / ts) on e = y_m (setpoint 0), chirp r
// from f0 to f1 Hz over the run, plant input u + r.
Experiment RunChirp(const Truth& t, double seconds, double noise, unsigned seed) {
  Zpk z;
  z.Ts = 1.0;
  z.gain = t.K / t.T;
  z.poles = {Complex(0.0, 0.0), Complex(-1.0 / t.T, 0.0)};
  const StateSpace G = DiscretizeZoh(ContinuousFromZpk(z), t.ts, t.tau);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  const double kp = 0.12, ki = 0.027, kd = 0.013, f0 = 0.1, f1 = 40.0;
  const size_t N = static_cast<size_t>(seconds / t.ts);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(G.order());
  double I = 0, e1 = 0;
  Experiment ex;
  for (size_t k = 0; k < N; ++k) {
    const double tt = k * t.ts;
    const double phase = 2 * kPi * f0 * seconds / std::log(f1 / f0) * (std::pow(f1 / f0, tt / seconds) - 1.0);
    const double r = 0.05 * std::sin(phase);
    const double y = (G.C * x)(0), ym = y + n(rng);
    const double e = -ym;
    I += ki * t.ts * e;
    const double u = kp * e + I + kd * (e - e1) / t.ts + r;
    e1 = e;
    x = (G.A * x + G.B * u).eval();
    ex.u.push_back(u);
    ex.y.push_back(ym);
    ex.r.push_back(r);
  }
  return ex;
}

TEST(Identification, ClosedLoopChirpRecoversTheHoverChannel) {
  for (const Truth& t : {Truth{15.0, 0.05, 0.005, 0.004}, Truth{6.0, 0.15, 0.03, 0.02}}) {
    const Experiment ex = RunChirp(t, 120.0, 0.002, 29);
    const FrequencyEstimate est = WelchEstimate(ex.u, ex.y, t.ts, t.ts < 0.01 ? 2048 : 512, &ex.r);
    const IntegratorLagDelay fit = FitIntegratorLagDelay(est);
    ASSERT_TRUE(fit.ok);
    EXPECT_GT(fit.points, 20);
    std::printf("K %.4g +- %.2g (%.4g), T %.4g +- %.2g (%.4g), tau %.4g +- %.2g (%.4g), %d points\n", fit.K, fit.sd_K,
                t.K, fit.T, fit.sd_T, t.T, fit.tau, fit.sd_tau, t.tau, fit.points);
    // the model within 1 dB and 5 deg of the truth over the coherent band
    IntegratorLagDelay truth;
    truth.K = t.K, truth.T = t.T, truth.tau = t.tau;
    for (size_t i = 0; i < est.freq_hz.size(); ++i) {
      if (est.coherence[i] < kFitMinCoherence) continue;
      const double w = 2 * kPi * est.freq_hz[i];
      const Complex ratio = fit.At(w) / truth.At(w);
      EXPECT_LT(std::abs(20 * std::log10(std::abs(ratio))), 1.0) << est.freq_hz[i] << " Hz";
      EXPECT_LT(std::abs(std::arg(ratio)) * 180 / kPi, 5.0) << est.freq_hz[i] << " Hz";
    }
    // the parameters within their reported uncertainty (3 sigma), or 2 % where the noise is tiny
    EXPECT_LT(std::abs(fit.K - t.K), std::max(3 * fit.sd_K, 0.02 * t.K));
    EXPECT_LT(std::abs(fit.T - t.T), std::max(3 * fit.sd_T, 0.02 * t.T));
    EXPECT_LT(std::abs(fit.tau - t.tau), std::max(3 * fit.sd_tau, 0.1 * t.ts));
  }
}

// A general structure: an airframe with a lightly damped 4 Hz mode, fitted as
// integrator, lag, pair and delay.
TEST(Identification, AStructureWithAModeIsFitted) {
  const double ts = 0.004, K = 15.0, T = 0.05, tau = 0.005, w = 2 * kPi * 4.0, zeta = 0.1;
  Zpk z;
  z.Ts = 1.0;
  const Complex pp(-zeta * w, w * std::sqrt(1 - zeta * zeta));
  z.poles = {Complex(0.0, 0.0), Complex(-1.0 / T, 0.0), pp, std::conj(pp)};
  z.gain = K / T * w * w;
  const StateSpace G = DiscretizeZoh(ContinuousFromZpk(z), ts, tau);
  // open-loop white excitation on a leaky version is enough for the frequency response: H1 of G itself
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> u(1 << 17), y(u.size());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(G.order());
  for (size_t k = 0; k < u.size(); ++k) {
    u[k] = n(rng) - 0.02 * (G.C * x)(0);  // a weak loop keeps the integrator bounded
    y[k] = (G.C * x)(0) + 1e-4 * n(rng);
    x = (G.A * x + G.B * u[k]).eval();
  }
  const FrequencyEstimate e = WelchEstimate(u, y, ts, 2048);
  const ModelStructure st = ParseStructure("integrator,lags=1,pairs=1,delay");
  const FittedModel m = FitStructure(e, st);
  ASSERT_TRUE(m.ok);
  EXPECT_NEAR(m.K, K, 0.03 * K);
  EXPECT_NEAR(m.lag_T[0], T, 0.05 * T);
  EXPECT_NEAR(m.pair_w[0], w, 0.02 * w);
  EXPECT_NEAR(m.pair_zeta[0], zeta, 0.02);
  EXPECT_NEAR(m.tau, tau, 0.5 * ts);
  EXPECT_EQ(m.values.size(), 5u);  // K, T1, w1, zeta1, tau
  EXPECT_THROW(ParseStructure("lags=9"), std::invalid_argument);
  EXPECT_THROW(ParseStructure("integrators=0,lags=0,zeros=1"), std::invalid_argument);
  EXPECT_THROW(ParseStructure("poles=2"), std::invalid_argument);
  EXPECT_EQ(ParseStructure("").ToString(), "integrators=1,lags=1,zeros=0,pairs=0,delay");
}

// Without the excitation, H1 in closed loop estimates the controller's inverse
// where the noise dominates, with coherence 1: the reason the excitation is used.
TEST(Identification, H1InClosedLoopIsBiasedWhereTheNoiseDominates) {
  const Truth t{15.0, 0.05, 0.005, 0.004};
  const Experiment ex = RunChirp(t, 60.0, 0.002, 7);
  const FrequencyEstimate h1 = WelchEstimate(ex.u, ex.y, t.ts, 2048);
  IntegratorLagDelay truth;
  truth.K = t.K, truth.T = t.T, truth.tau = t.tau;
  int biased = 0;
  for (size_t i = 0; i < h1.freq_hz.size(); ++i)
    if (h1.freq_hz[i] > 60 && h1.coherence[i] > 0.99 &&
        std::abs(h1.response[i]) > 10 * std::abs(truth.At(2 * kPi * h1.freq_hz[i])))
      ++biased;
  EXPECT_GT(biased, 100);
}

// The held-out check in time: the true model on noise-free data fits 100 %; a
// model with half again the gain fits less.
TEST(Identification, WindowedNrmseIsOneForTheTrueModel) {
  const Truth t{15.0, 0.05, 0.005, 0.004};
  Zpk z;
  z.Ts = 1.0;
  z.gain = t.K / t.T;
  z.poles = {Complex(0.0, 0.0), Complex(-1.0 / t.T, 0.0)};
  const StateSpace G = DiscretizeZoh(ContinuousFromZpk(z), t.ts, t.tau);
  const Experiment ex = RunChirp(t, 30.0, 0.0, 1);
  EXPECT_NEAR(WindowedNrmse(G, ex.u, ex.y, 250), 1.0, 1e-6);
  StateSpace wrong = G;
  wrong.C *= 1.5;
  EXPECT_LT(WindowedNrmse(wrong, ex.u, ex.y, 250), 0.9);
}

TEST(Identification, WelchOfAKnownFilterIsItsResponse) {
  // white noise through a known first-order filter: H1 equals its response, coherence ~1
  const double ts = 0.01, a = 0.9;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> u(1 << 16), y(u.size());
  double s = 0;
  for (size_t k = 0; k < u.size(); ++k) {
    u[k] = n(rng);
    y[k] = s;
    s = a * s + u[k];
  }
  const FrequencyEstimate e = WelchEstimate(u, y, ts, 256);
  EXPECT_EQ(e.segments, 2 * static_cast<int>(u.size() / 256) - 1);
  for (size_t i = 4; i < e.freq_hz.size(); i += 16) {  // above the lowest bins, where the window smears the pole
    const Complex z = std::polar(1.0, 2 * kPi * e.freq_hz[i] * ts), h = 1.0 / (z - a);
    EXPECT_NEAR(std::abs(e.response[i] / h - 1.0), 0.0, 0.05) << e.freq_hz[i];
    EXPECT_GT(e.coherence[i], 0.95) << e.freq_hz[i];
  }
}

}  // namespace
}  // namespace hinfdob::lft
