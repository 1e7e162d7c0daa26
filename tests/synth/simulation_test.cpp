#include "synth/simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "io/format/spec.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "synth/hinf_synthesis.h"

#include <unsupported/Eigen/KroneckerProduct>

namespace hinfdob::synth {
namespace {

using Eigen::MatrixXd;
constexpr double kPi = 3.14159265358979323846;

lft::StateSpace Scalar(double a, double b, double c, double d, double ts) {
  return lft::StateSpace(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Constant(1, 1, c),
                         MatrixXd::Constant(1, 1, d), ts);
}

struct Example {
  io::Spec spec;
  DobModels m;
  lft::StateSpace dob;
};
const Example& GetExample() {
  static const Example e = [] {
    Example x;
    x.spec = io::ParseSpecFile(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
    x.m = x.spec.Models();
    const SynthesisResult r = SynthesizeDob(BuildGeneralizedPlant(x.m), x.spec.synthesis);
    EXPECT_TRUE(r.ok()) << r.message;
    x.dob = r.dob;
    return x;
  }();
  return e;
}

TEST(Simulation, NoiseIsSeededAndStandardNormal) {
  GaussianNoise a(7), b(7), c(8);
  double s1 = 0, s2 = 0, diff = 0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double x = a.Next();
    EXPECT_EQ(x, b.Next());
    diff += std::abs(x - c.Next());
    s1 += x, s2 += x * x;
  }
  EXPECT_GT(diff, 0.1 * N);  // another seed, another series
  EXPECT_NEAR(s1 / N, 0.0, 5.0 / std::sqrt(N));  // 5 sigma of the sample mean
  EXPECT_NEAR(s2 / N, 1.0, 5.0 * std::sqrt(2.0 / N));
}

// A first-order loop in closed form: G = b/(z - a), C = c, no position loop
// (kp = 0), unit step of d: v[k] = b (1 - l^k) / (1 - l) with l = a - b c, and
// x[k] = Ts sum_{j<k} v[j].
TEST(Simulation, StepThroughAFirstOrderLoopMatchesTheClosedForm) {
  const double a = 0.9, b = 0.5, c = 0.6, ts = 0.01, l = a - b * c;
  DobModels m{Scalar(a, b, 1.0, 0.0, ts), lft::StateSpace::Gain(MatrixXd::Constant(1, 1, c), ts),
              lft::StateSpace::Gain(MatrixXd::Ones(1, 1), ts), lft::StateSpace::Gain(MatrixXd::Ones(1, 1), ts)};
  const std::vector<double> d(300, 1.0), n(300, 0.0);
  const Trace t = SimulateHover(m, nullptr, 0.0, d, n);
  double x = 0.0;
  for (int k = 0; k < 300; ++k) {
    const double v = b * (1.0 - std::pow(l, k)) / (1.0 - l);
    EXPECT_NEAR(t.v[k], v, 1e-12) << k;
    EXPECT_NEAR(t.x[k], x, 1e-12) << k;
    EXPECT_NEAR(t.u[k], -c * v, 1e-12) << k;
    x += ts * v;
  }
}

// The block-by-block stepping against the hover loop built by lft::Connect and
// run as one state-space model: the same trajectories to rounding.
TEST(Simulation, SteppingMatchesTheConnectedLoop) {
  const Example& e = GetExample();
  const double kp = 0.95;
  const lft::StateSpace L = HoverLoop(e.m, &e.dob, kp);
  GaussianNoise g(3);
  const int N = 4000;
  std::vector<double> d(N), n(N);
  for (int k = 0; k < N; ++k) d[k] = (k > 100 && k < 2000) ? 0.063 : 0.0, n[k] = 0.01 * g.Next();
  const Trace t = SimulateHover(e.m, &e.dob, kp, d, n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(L.order());
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d w(d[k], n[k]);
    const Eigen::VectorXd y = L.C * x + L.D * w;  // [x, d_hat, u_e, y_m]
    worst = std::max({worst, std::abs(y[0] - t.x[k]), std::abs(y[1] - t.d_hat[k]), std::abs(y[2] - t.u_e[k]),
                      std::abs(y[3] - t.y_m[k])});
    scale = std::max(scale, std::abs(t.x[k]));
    x = L.A * x + L.B * w;
  }
  EXPECT_LT(worst, 1e-9 * std::max(1.0, scale));
}

// Constant wind with integral action in the velocity loop: zero steady error,
// for the baseline and with either DOB.
TEST(Simulation, ConstantWindLeavesNoSteadyError) {
  const Example& e = GetExample();
  SimulationOptions o;
  const ConventionalDob conv = DesignConventionalDob(e.m, o, 0.5);
  ASSERT_TRUE(conv.ok) << conv.message;
  const int N = static_cast<int>(300.0 / e.m.plant.Ts);
  const std::vector<double> d(N, 0.063), n(N, 0.0);
  for (const lft::StateSpace* dob : {static_cast<const lft::StateSpace*>(nullptr), &e.dob, &conv.dob}) {
    const Trace t = SimulateHover(e.m, dob, 0.95, d, n);
    EXPECT_LT(std::abs(t.x.back()), 1e-4);
    EXPECT_LT(std::abs(t.v.back()), 1e-5);
    // the force is balanced: G's input u_e + d is zero in steady state (G integrates)
    EXPECT_NEAR(t.u_e.back() + 0.063, 0.0, 1e-5);
  }
}

// d = 1.2 against a +-1 actuator for 3 s: the DOB's state is updated with the
// saturated command, so d_hat estimates the true d (within 20 %) instead of
// winding up, and the plant never gets more than the limit.
TEST(Simulation, ActuatorLimitKeepsTheEstimateNearTheTrueDisturbance) {
  const Example& e = GetExample();
  const double ts = e.m.plant.Ts;
  const int on = static_cast<int>(5.0 / ts), off = on + static_cast<int>(std::lround(3.0 / ts)), N = off + 3000;
  std::vector<double> d(N, 0.0), n(N, 0.0);
  for (int k = on; k < off; ++k) d[k] = 1.2;
  const Trace t = SimulateHover(e.m, &e.dob, 0.95, d, n, 1.0);
  double dmax = 0.0, uemax = 0.0;
  for (int k = 0; k < N; ++k) {
    uemax = std::max(uemax, std::abs(t.u_e[k]));
    if (k >= on && k < off) dmax = std::max(dmax, std::abs(t.d_hat[k]));
  }
  EXPECT_LE(uemax, 1.0);
  EXPECT_LE(dmax, 1.2 * 1.2);
  EXPECT_NEAR(t.d_hat[off - 1], 1.2, 0.2 * 1.2);
  // unlimited, the same run never saturates and d_hat is the same estimator: it converges to d as well
  const Trace free = SimulateHover(e.m, &e.dob, 0.95, d, n);
  EXPECT_NEAR(free.d_hat[off - 1], 1.2, 0.2 * 1.2);
  double free_uemax = 0.0;
  for (double v : free.u_e) free_uemax = std::max(free_uemax, std::abs(v));
  EXPECT_GT(free_uemax, 1.0) << "the scenario must saturate the limited run";
}

// A sine force at one frequency: the simulated steady state has the amplitude
// and phase of the hover loop's frequency response d -> x and d -> d_hat.
TEST(Simulation, SineResponseMatchesTheFrequencyResponse) {
  const Example& e = GetExample();
  const double ts = e.m.plant.Ts, w = 2.0;
  const int N = static_cast<int>(250.0 / ts), fit0 = static_cast<int>(200.0 / ts);
  std::vector<double> d(N), n(N, 0.0);
  for (int k = 0; k < N; ++k) d[k] = std::sin(w * k * ts);
  const Trace t = SimulateHover(e.m, &e.dob, 0.95, d, n);
  const lft::FrequencyEvaluator ev(HoverLoop(e.m, &e.dob, 0.95));
  const Eigen::MatrixXcd H = ev.AtFrequency(w);
  for (int ch : {0, 1}) {
    const std::vector<double>& y = ch == 0 ? t.x : t.d_hat;
    // least squares y = p sin + q cos over the last 50 s
    double ss = 0, cc = 0, sc = 0, ys = 0, yc = 0;
    for (int k = fit0; k < N; ++k) {
      const double s = std::sin(w * k * ts), c = std::cos(w * k * ts);
      ss += s * s, cc += c * c, sc += s * c, ys += y[k] * s, yc += y[k] * c;
    }
    const double det = ss * cc - sc * sc, p = (ys * cc - yc * sc) / det, q = (yc * ss - ys * sc) / det;
    const std::complex<double> sim(p, q), ref = H(ch, 0);  // sin input: response Im(H e^{jwt}) = |H| sin(wt + arg H)
    EXPECT_LT(std::abs(sim - ref), 1e-6 * std::abs(ref)) << "channel " << ch << " sim " << sim << " ref " << ref;
  }
}

// Energy: with noise only, the stationary variance of the position error is
// sigma^2 C P C^T with P = A P A^T + B_n B_n^T of the connected hover loop (the
// discrete Lyapunov equation, solved densely here); the simulated sample
// variance over 2 x 10^5 samples must agree (the tolerance is 5 standard errors
// of a variance estimate from ~N/tau independent samples, tau the loop's slowest
// time constant in samples).
TEST(Simulation, NoiseEnergyMatchesTheLyapunovPrediction) {
  const Example& e = GetExample();
  const double sigma = 0.01, kp = 0.95;
  const lft::StateSpace L = HoverLoop(e.m, &e.dob, kp);
  const int n = static_cast<int>(L.order());
  const Eigen::MatrixXd Bn = L.B.col(1), Cx = L.C.row(0);
  Eigen::MatrixXd K = Eigen::MatrixXd::Identity(n * n, n * n) - Eigen::kroneckerProduct(L.A, L.A);
  const Eigen::MatrixXd Q = Bn * Bn.transpose();
  const Eigen::VectorXd p = K.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n));
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  const double predicted = sigma * sigma * (Cx * P * Cx.transpose())(0, 0);
  const int N = 200000, burn = 20000;
  GaussianNoise g(11);
  std::vector<double> d(N, 0.0), nz(N);
  for (int k = 0; k < N; ++k) nz[k] = sigma * g.Next();
  const Trace t = SimulateHover(e.m, &e.dob, kp, d, nz);
  double sq = 0.0;
  for (int k = burn; k < N; ++k) sq += t.x[k] * t.x[k];
  const double measured = sq / (N - burn);
  const double rho = lft::SpectralRadius(L), tau = 1.0 / (1.0 - rho);
  const double rel_tol = 5.0 * std::sqrt(2.0 * 2.0 * tau / (N - burn));
  std::printf("position variance: predicted %.4e, simulated %.4e (tolerance %.0f%%)\n", predicted, measured,
              100 * rel_tol);
  EXPECT_NEAR(measured, predicted, rel_tol * predicted);
}

TEST(Simulation, StageMetricsOfAKnownTrace) {
  SimulationOptions o;
  o.settle_hold_s = 0.05;
  const double ts = 0.01;
  Trace tr;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * ts;
    tr.x.push_back(t < 1.0 ? 0.0 : t < 2.0 ? -0.5 : t < 3.0 ? 0.25 : 0.0);
    tr.u_e.push_back(t < 1.0 ? 2.0 : 0.0);
  }
  const StageMetrics s = Stage(tr, ts, 1.0, 2.5, o);
  EXPECT_TRUE(s.settled);
  EXPECT_NEAR(s.end_s, 3.0, 1e-9);
  EXPECT_EQ(s.max_neg_error, -0.5);
  EXPECT_EQ(s.max_pos_error, 0.25);
  EXPECT_NEAR(s.mean_abs_error, (100 * 0.5 + 100 * 0.25) / 201.0, 1e-12);
  EXPECT_NEAR(s.quiet_u_e_rms, 2.0, 1e-12);
}

TEST(Simulation, ExperimentIsReproducibleAndTheDobsHelp) {
  const Example& e = GetExample();
  SimulationOptions o;
  const Uncertainty& u = e.spec.uncertainty;
  const SimulationResult a = RunHoverExperiment(e.m, e.dob, o, u), b = RunHoverExperiment(e.m, e.dob, o, u);
  o.seed = 2;
  const SimulationResult c = RunHoverExperiment(e.m, e.dob, o, u);
  ASSERT_EQ(a.scenarios.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.scenarios[i].hinf.x, b.scenarios[i].hinf.x);
    EXPECT_NE(a.scenarios[i].hinf.x, c.scenarios[i].hinf.x);
    const auto& s = a.scenarios[i];
    EXPECT_LT(s.m_hinf.mean_abs_error, s.m_baseline.mean_abs_error / 3);
    EXPECT_LT(s.m_conventional.mean_abs_error, s.m_baseline.mean_abs_error);
    // the default wind makes the baseline err by tenths of a metre, as in the paper
    EXPECT_GT(s.m_baseline.max_pos_error, 0.3);
    EXPECT_LT(s.m_baseline.max_pos_error, 1.0);
  }
  EXPECT_TRUE(a.hinf_hover_stable);
  EXPECT_GE(a.conventional.margins.disk.alpha, a.requirement.min_disk_alpha);
  EXPECT_TRUE(a.conventional.margins.closed_loop_stable);
}

TEST(Simulation, ConventionalDobIsTheNominalInverseBehindQ) {
  const Example& e = GetExample();
  SimulationOptions o;
  const ConventionalDob c = DesignConventionalDob(e.m, o, 0.5);
  ASSERT_TRUE(c.ok);
  // Q(1) = 1, so D1(1) = -1 and D2 / D1 -> -Gn^-1: at low frequency D2 ~ Q s (T s + 1)/k
  const lft::FrequencyEvaluator ev(c.dob);
  const Eigen::MatrixXcd D0 = ev(1.0);
  EXPECT_NEAR(D0(0, 0).real(), -1.0, 1e-9);
  EXPECT_NEAR(std::abs(D0(0, 1)), 0.0, 1e-9);  // Gn^-1 has a zero at s = 0 (integrator in Gn)
  const double w = 0.05;
  const Eigen::MatrixXcd Dw = ev.AtFrequency(w);
  const std::complex<double> gn_inv = -Dw(0, 1) / Dw(0, 0), s(0.0, w);
  const std::complex<double> expect = s * (c.T * s + 1.0) / c.k;
  EXPECT_LT(std::abs(gn_inv - expect), 1e-3 * std::abs(expect));
  EXPECT_GT(c.tau, e.m.plant.Ts);
}

// The noise gain n -> u_e (an H2 norm) is the stationary RMS of u_e under unit
// white measurement noise: checked against 400000 simulated samples (the
// sample RMS of a process this correlated is within a few per cent).
TEST(Simulation, NoiseGainIsTheSimulatedActuatorRms) {
  const Example& e = GetExample();
  const ConventionalDob conv = DesignConventionalDob(e.m, SimulationOptions(), 0.74);
  ASSERT_TRUE(conv.ok);
  const size_t N = 400000, skip = 20000;
  GaussianNoise g(3);
  std::vector<double> n(N), d(N, 0.0);
  for (double& x : n) x = g.Next();
  for (const lft::StateSpace* dob : {static_cast<const lft::StateSpace*>(nullptr), &e.dob, &conv.dob}) {
    const Trace t = SimulateHover(e.m, dob, 0.95, d, n);
    double sq = 0.0;
    for (size_t k = skip; k < N; ++k) sq += t.u_e[k] * t.u_e[k];
    const double rms = std::sqrt(sq / static_cast<double>(N - skip));
    EXPECT_NEAR(NoiseActuatorGain(e.m, dob, 0.95), rms, 0.03 * rms);
  }
}

// The paper's rule on the example: the accepted tau destabilizes no member the
// baseline flies on and puts no more noise into u_e than the H-inf DOB (both
// checked again here), and one step smaller fails one of the two; the rule
// reports the tau each criterion alone needed.
TEST(Simulation, PaperTuningIsTheFirstTauMeetingBothCriteria) {
  const Example& e = GetExample();
  SimulationOptions o;
  ASSERT_EQ(o.conventional_tuning, ConventionalTuning::kPaper);
  const Uncertainty& u = e.spec.uncertainty;
  const ConventionalRequirement req = RequiredConventional(e.m, o, e.dob, u);
  EXPECT_EQ(req.rule, ConventionalTuning::kPaper);
  EXPECT_DOUBLE_EQ(req.max_noise_gain, NoiseActuatorGain(e.m, &e.dob, o.position_gain));
  const ConventionalDob c = DesignConventionalDob(e.m, o, req);
  ASSERT_TRUE(c.ok) << c.message;
  const lft::StateSpace Ch = HoverController(e.m, o.position_gain);
  const LoopRobustness base = AnalyzeLoopRobustness(e.m.plant, Ch, nullptr, u);
  auto meets = [&](const lft::StateSpace& dob) {
    return NoiseActuatorGain(e.m, &dob, o.position_gain) <= req.max_noise_gain &&
           NewInstabilities(AnalyzeLoopRobustness(e.m.plant, Ch, &dob, u), base, u).empty();
  };
  EXPECT_TRUE(meets(c.dob));
  SimulationOptions smaller = o;
  smaller.conventional_tau_s = c.tau / kTauStep;
  const ConventionalDob s = DesignConventionalDob(e.m, smaller, req);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_FALSE(meets(s.dob));
  EXPECT_GT(c.tau_family, 0.0);
  EXPECT_GT(c.tau_quiet, 0.0);
  EXPECT_DOUBLE_EQ(c.tau, std::max(c.tau_family, c.tau_quiet));
  // the disk-margin rule gives a smaller tau on this plant (a faster, noisier DOB)
  SimulationOptions disk = o;
  disk.conventional_tuning = ConventionalTuning::kDiskMargin;
  const ConventionalDob d = DesignConventionalDob(e.m, disk, RequiredConventional(e.m, disk, e.dob, u));
  ASSERT_TRUE(d.ok);
  EXPECT_LT(d.tau, c.tau);
  EXPECT_GT(d.noise_gain, c.noise_gain);
}

// On a true plant equal to the design plant the experiment is the nominal one;
// on a plant 1.5 times the gain and one sample late the DOBs stay the ones
// designed for the nominal plant, and every trace is SimulateHover's on that
// plant.
TEST(Simulation, TruePlantRunsTheNominalDobsOnAnotherPlant) {
  const Example& e = GetExample();
  SimulationOptions o;
  o.constant_duration_s = 10;
  o.periodic_half_period_s = 3;
  o.settle_s = 20;
  const Uncertainty& u = e.spec.uncertainty;
  const SimulationResult nominal = RunHoverExperiment(e.m, e.dob, o, u);
  const SimulationResult same = RunHoverExperiment(e.m, e.dob, o, u, &e.m.plant);
  EXPECT_FALSE(nominal.on_true_plant);
  EXPECT_TRUE(same.on_true_plant);
  EXPECT_EQ(nominal.scenarios[0].hinf.x, same.scenarios[0].hinf.x);
  FamilyMember f;
  f.gain = 1.5;
  f.delay = 1;
  const lft::StateSpace truth = f.Apply(e.m.plant);
  const SimulationResult r = RunHoverExperiment(e.m, e.dob, o, u, &truth);
  EXPECT_EQ(r.conventional.tau, nominal.conventional.tau);
  DobModels tm = e.m;
  tm.plant = truth;
  for (const Scenario& s : r.scenarios) {
    EXPECT_EQ(s.hinf.x, SimulateHover(tm, &e.dob, o.position_gain, s.d, s.n).x);
    EXPECT_EQ(s.conventional.x, SimulateHover(tm, &r.conventional.dob, o.position_gain, s.d, s.n).x);
    EXPECT_EQ(s.baseline.x, SimulateHover(tm, nullptr, o.position_gain, s.d, s.n).x);
  }
  EXPECT_NE(r.scenarios[0].m_hinf.mean_abs_error, nominal.scenarios[0].m_hinf.mean_abs_error);
  EXPECT_DOUBLE_EQ(r.hinf_hover_spectral_radius, lft::SpectralRadius(HoverLoop(tm, &e.dob, o.position_gain)));
  EXPECT_LT(r.hinf_hover_margins.disk.alpha, nominal.hinf_hover_margins.disk.alpha);
}

}  // namespace
}  // namespace hinfdob::synth
