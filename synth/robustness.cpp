#include "synth/robustness.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstdio>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "synth/dob_analysis.h"

namespace hinfdob::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;
// The default mode grid (Uncertainty::Default).
constexpr double kModeLowHz = 2.0, kModeHighNyquist = 0.95;
constexpr int kModeFrequencies = 12, kModeDampings = 6;
constexpr double kDampingLow = 0.005, kDampingHigh = 0.2;

std::vector<double> LogSpace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(n == 1 ? lo : lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  return v;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

Uncertainty Uncertainty::Default(double ts) {
  Uncertainty u;
  const double nyquist = 0.5 / ts;
  for (double f : LogSpace(kModeLowHz, kModeHighNyquist * nyquist, kModeFrequencies))
    for (double z : LogSpace(kDampingLow, kDampingHigh, kModeDampings)) u.modes.push_back({f, z});
  return u;
}

lft::StateSpace FlexibleModeModel(double freq_hz, double damping, double ts) {
  const double w = 2 * kPi * freq_hz;
  // x' = Ac x + Bc u, y = x1: the companion form of w^2 / (s^2 + 2 zeta w s + w^2).
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, 3);
  M(0, 1) = 1.0;
  M(1, 0) = -w * w;
  M(1, 1) = -2 * damping * w;
  M(1, 2) = w * w;
  const Eigen::MatrixXd E = (M * ts).exp();  // [Ad Bd; 0 1]
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, 2);
  C(0, 0) = 1.0;
  return lft::StateSpace(E.topLeftCorner(2, 2), E.topRightCorner(2, 1), C, Eigen::MatrixXd::Zero(1, 1), ts);
}

LoopRobustness AnalyzeLoopRobustness(const lft::StateSpace& G, const lft::StateSpace& C, const lft::StateSpace* dob,
                                     const Uncertainty& u) {
  LoopRobustness r;
  const double ts = G.Ts;
  auto loop = [&](const lft::StateSpace& plant) {
    return dob ? DobLoopGain(plant, C, *dob) : lft::Series(plant, C);
  };
  const lft::StateSpace L = loop(G);
  r.nominal_stable = lft::ClosedLoopSpectralRadius(L, 1.0) < 1.0;
  if (!r.nominal_stable) {
    r.violations.push_back("unstable on the nominal plant");
    return r;
  }
  r.gain_range = lft::StableGainRange(L);
  r.delay_margin_samples = lft::DelayMarginSamples(L, 1000);
  r.delay_margin_s = r.delay_margin_samples * ts;
  if (u.multiplicative) {
    const lft::StateSpace one = lft::StateSpace::Gain(Eigen::MatrixXd::Identity(1, 1), ts);
    const lft::StateSpace T = lft::Feedback(L, one, -1);  // L / (1 + L)
    const lft::HinfNormResult h = lft::HinfNorm(lft::Series(T, *u.multiplicative));
    r.multiplicative_margin = 1.0 / h.value;
    r.multiplicative_w = h.peak_w;
  }
  int stable = 0;
  for (const FlexibleMode& m : u.modes) {
    ModePoint p;
    p.mode = m;
    p.spectral_radius = lft::ClosedLoopSpectralRadius(loop(lft::Series(FlexibleModeModel(m.freq_hz, m.damping, ts), G)), 1.0);
    p.stable = p.spectral_radius < 1.0;
    stable += p.stable;
    r.modes.push_back(p);
  }
  r.modes_stable_fraction = u.modes.empty() ? 1.0 : static_cast<double>(stable) / u.modes.size();
  if (!(r.gain_range.low < u.gain_low && u.gain_high < r.gain_range.high))
    r.violations.push_back("gain range (" + Num(r.gain_range.low) + ", " + Num(r.gain_range.high) +
                           ") does not cover [" + Num(u.gain_low) + ", " + Num(u.gain_high) + "]");
  if (r.delay_margin_samples < u.extra_delay_samples)
    r.violations.push_back("delay margin " + std::to_string(r.delay_margin_samples) + " samples < " +
                           std::to_string(u.extra_delay_samples));
  if (r.multiplicative_margin && *r.multiplicative_margin < 1.0)
    r.violations.push_back("multiplicative margin " + Num(*r.multiplicative_margin) + " < 1");
  if (stable < static_cast<int>(u.modes.size()))
    r.violations.push_back(std::to_string(u.modes.size() - stable) + " of " + std::to_string(u.modes.size()) +
                           " flexible modes unstable");
  r.family_stable = r.violations.empty();
  return r;
}

}  // namespace hinfdob::synth
