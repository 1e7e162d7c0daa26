#include "lft/robustness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/interconnect.h"
#include "lft/margins.h"

namespace hinfdob::lft {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
// Two candidate gains closer than this (relative) are one boundary.
constexpr double kSameGainRelTol = 1e-9;
// A pole of the loop gain this close to |z| = 1 sits on the unit circle (an
// integrator's pole at z = 1 comes out of the eigenvalues within ~1e-15).
constexpr double kOnUnitCircleTol = 1e-9;

void RequireSiso(const StateSpace& s, const char* what) {
  if (s.inputs() != 1 || s.outputs() != 1) throw std::invalid_argument(std::string(what) + ": model is not SISO");
}

}  // namespace

double ClosedLoopSpectralRadius(const StateSpace& L, double k) {
  RequireSiso(L, "ClosedLoopSpectralRadius");
  const double den = 1.0 + k * L.D(0, 0);
  if (den == 0.0 || !std::isfinite(den)) return kInf;
  if (L.order() == 0) return 0.0;
  const Eigen::MatrixXd Acl = L.A - (k / den) * L.B * L.C;
  return SpectralRadius(StateSpace(Acl, L.B, L.C, L.D, L.Ts));
}

GainRange StableGainRange(const StateSpace& L, bool include_negative) {
  RequireSiso(L, "StableGainRange");
  RequireFinite(L, "StableGainRange");
  GainRange g;
  if (!(ClosedLoopSpectralRadius(L, 1.0) < 1.0)) return g;
  g.stable = true;
  const FrequencyEvaluator ev(L);
  std::vector<double> cand;
  std::vector<double> thetas = RealAxisCrossings(L);
  thetas.push_back(0.0);
  thetas.push_back(kPi);
  for (double th : thetas) {
    const Complex l = ev(std::polar(1.0, th))(0, 0);
    if (!std::isfinite(l.real()) || std::abs(l.imag()) > 1e-6 * std::abs(l) || l.real() == 0.0) continue;
    cand.push_back(-1.0 / l.real());
  }
  if (L.D(0, 0) != 0.0) cand.push_back(-1.0 / L.D(0, 0));
  std::sort(cand.begin(), cand.end());
  std::vector<double> k;
  for (double c : cand) {
    if (std::abs(c) < kMinResolvedGain || (!include_negative && c <= 0.0)) continue;
    if (k.empty() || std::abs(c - k.back()) > kSameGainRelTol * std::max(1.0, std::abs(c))) k.push_back(c);
  }
  // A pole of L on the unit circle (an integrator) is a closed-loop pole there at
  // k = 0: stability may change sign with k, so 0 is a boundary of the negative side.
  if (include_negative) {
    bool on_circle = false;
    for (const Complex& p : Poles(L)) on_circle = on_circle || std::abs(std::abs(p) - 1.0) < kOnUnitCircleTol;
    if (on_circle) k.insert(std::upper_bound(k.begin(), k.end(), 0.0), 0.0);
  }
  auto stable = [&](double kk) { return ClosedLoopSpectralRadius(L, kk) < 1.0; };
  // Walk up from 1: each next interval (k_i, k_{i+1}) is tested at its midpoint.
  auto above = std::upper_bound(k.begin(), k.end(), 1.0);
  g.high = kInf;
  for (auto it = above; it != k.end(); ++it) {
    const double next = (it + 1 != k.end()) ? 0.5 * (*it + *(it + 1)) : 2.0 * std::abs(*it) + 1.0;
    if (!stable(next)) {
      g.high = *it;
      break;
    }
  }
  // Walk down from 1; without the negative side the last interval is (0, k_lowest).
  g.low = include_negative ? -kInf : 0.0;
  for (auto it = std::make_reverse_iterator(above); it != k.rend(); ++it) {
    const double next = (it + 1 != k.rend()) ? 0.5 * (*it + *(it + 1))
                        : include_negative   ? -2.0 * std::abs(*it) - 1.0
                                             : 0.5 * *it;
    if (!stable(next)) {
      g.low = *it;
      break;
    }
  }
  return g;
}

StateSpace WithDelay(const StateSpace& L, int d) {
  if (d < 0) throw std::invalid_argument("WithDelay: negative delay");
  if (d == 0) return L;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(d, d), B = Eigen::MatrixXd::Zero(d, 1), C = Eigen::MatrixXd::Zero(1, d);
  for (int i = 1; i < d; ++i) A(i, i - 1) = 1.0;
  B(0, 0) = 1.0;
  C(0, d - 1) = 1.0;
  return Series(StateSpace(A, B, C, Eigen::MatrixXd::Zero(1, 1), L.Ts), L);
}

int DelayMarginFromCrossovers(const StateSpace& L) {
  int cand = std::numeric_limits<int>::max();
  for (const GainCrossover& c : Margins(L).gain_crossovers) {
    const double theta = c.w * L.Ts;
    if (!(theta > 0) || c.phase_margin_deg < 0) continue;
    const double e = c.phase_margin_deg * kPi / 180.0 / theta;  // delay (samples) that reaches -1
    cand = std::min<double>(cand, std::ceil(e) - 1.0);
  }
  return cand;
}

int DelayMarginSamples(const StateSpace& L, int max_samples) {
  RequireSiso(L, "DelayMarginSamples");
  if (!(ClosedLoopSpectralRadius(L, 1.0) < 1.0)) return -1;
  // The poles decide: every delay up to the answer is stable, the next is not.
  for (int e = 1; e <= max_samples; ++e)
    if (!(ClosedLoopSpectralRadius(WithDelay(L, e), 1.0) < 1.0)) return e - 1;
  return max_samples;
}

}  // namespace hinfdob::lft
