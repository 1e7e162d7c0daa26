#include "synth/robustness.h"

#include "lft/margins.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstdio>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "synth/dob_analysis.h"
#include "synth/splitmix.h"

namespace hinfdob::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;
// The default mode grid (Uncertainty::Default).
constexpr double kModeHighNyquist = 0.95;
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

double DefaultModeLowHz(const lft::StateSpace& L0, double ts) {
  const double top = kModeHighNyquist * 0.5 / ts;
  double wc = 0.0;
  for (const lft::GainCrossover& c : lft::Margins(L0).gain_crossovers) wc = std::max(wc, c.w);
  const double f = wc / (2 * kPi) * std::pow(10.0, kModeLowDecadesAboveCrossover);
  return wc > 0 ? std::min(f, 0.5 * top) : 0.5 * top;
}

Uncertainty Uncertainty::Default(double ts, double mode_low_hz) {
  Uncertainty u;
  const double nyquist = 0.5 / ts;
  for (double f : LogSpace(mode_low_hz, kModeHighNyquist * nyquist, kModeFrequencies))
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

std::string FamilyMember::Describe() const {
  if (gain == 1.0 && delay == 0 && !has_mode) return "nominal";
  std::string s = "gain " + Num(gain) + ", delay " + std::to_string(delay);
  if (has_mode) s += ", mode " + Num(mode.freq_hz) + " Hz / " + Num(mode.damping);
  return s;
}

lft::StateSpace FamilyMember::Apply(const lft::StateSpace& G) const {
  lft::StateSpace p = G;
  p.C *= gain;
  p.D *= gain;
  if (has_mode) p = lft::Series(FlexibleModeModel(mode.freq_hz, mode.damping, G.Ts), p);
  return delay > 0 ? lft::WithDelay(p, delay) : p;
}

FamilyMember FamilyMember::Draw(const Uncertainty& u, unsigned long long index) {
  // A SplitMix64 stream per member, started at a hash of (seed, index): the
  // starting points are scattered over 2^64, so the few steps a draw takes never
  // run into another member's stream (consecutive raw states would: each step
  // adds the same constant).
  unsigned long long s = u.monte_carlo_seed;
  unsigned long long state = SplitMix64Next(s) ^ index;
  state = SplitMix64Next(state);
  FamilyMember m;
  m.gain = u.gain_low * std::pow(u.gain_high / u.gain_low, SplitMix64Uniform(state));
  m.delay = static_cast<int>(SplitMix64Next(state) % static_cast<unsigned long long>(u.extra_delay_samples + 1));
  if (!u.modes.empty()) {
    m.has_mode = true;
    m.mode = u.modes[SplitMix64Next(state) % u.modes.size()];
  }
  return m;
}

std::vector<FamilyMember> FamilyCorners(const Uncertainty& u) {
  std::vector<FamilyMember> v;
  std::vector<int> delays{0};
  if (u.extra_delay_samples > 0) delays.push_back(u.extra_delay_samples);
  std::vector<double> gains{u.gain_low};
  if (u.gain_low < 1.0 && 1.0 < u.gain_high) gains.push_back(1.0);
  if (u.gain_high > u.gain_low) gains.push_back(u.gain_high);
  for (double g : gains)
    for (int d : delays) {
      FamilyMember m;
      m.gain = g;
      m.delay = d;
      v.push_back(m);
    }
  for (const FlexibleMode& mode : u.modes) {
    FamilyMember m;
    m.has_mode = true;
    m.mode = mode;
    v.push_back(m);
  }
  return v;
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


std::vector<std::string> NewInstabilities(const LoopRobustness& dob, const LoopRobustness& base, const Uncertainty& u) {
  std::vector<std::string> v;
  if (!base.nominal_stable) return v;
  if (!dob.nominal_stable) return {"unstable on the nominal plant"};
  // gains of the family the baseline tolerates (an open interval at the baseline's ends)
  const double lo = std::max(u.gain_low, base.gain_range.low), hi = std::min(u.gain_high, base.gain_range.high);
  if (lo < hi && (dob.gain_range.low > lo || (dob.gain_range.low == lo && lo == u.gain_low) ||
                  dob.gain_range.high < hi || (dob.gain_range.high == hi && hi == u.gain_high)))
    v.push_back("gain range (" + Num(dob.gain_range.low) + ", " + Num(dob.gain_range.high) + ") does not cover [" +
                Num(lo) + ", " + Num(hi) + "], where the baseline is stable");
  const int delay = std::min(u.extra_delay_samples, base.delay_margin_samples);
  if (dob.delay_margin_samples < delay)
    v.push_back("delay margin " + std::to_string(dob.delay_margin_samples) + " samples < " + std::to_string(delay) +
                ", which the baseline tolerates");
  if (dob.multiplicative_margin && base.multiplicative_margin && *base.multiplicative_margin >= 1.0 &&
      *dob.multiplicative_margin < 1.0)
    v.push_back("multiplicative margin " + Num(*dob.multiplicative_margin) + " < 1 (the baseline's " +
                Num(*base.multiplicative_margin) + ")");
  int modes = 0;
  for (size_t i = 0; i < dob.modes.size() && i < base.modes.size(); ++i) modes += base.modes[i].stable && !dob.modes[i].stable;
  if (modes > 0)
    v.push_back(std::to_string(modes) + " flexible modes unstable that the baseline tolerates");
  return v;
}

}  // namespace hinfdob::synth
