#include "lft/margins.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "lft/polynomial.h"
#include "lft/transfer_function.h"

namespace hinfdob::lft {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Pencil eigenvalues / polynomial roots within this of the unit circle are
/// candidates: generous, since a spurious one costs a few evaluations and a
/// double crossing splits off the circle by ~sqrt(eps).
constexpr double kCandidateCircleTol = 1e-4;
/// Two refined roots closer than this (relative, in theta) are one crossing.
constexpr double kSameRootTol = 1e-9;

using Fn = std::function<double(double)>;

// Brent's method (Brent 1973, "zero") on [a, b] with f(a) f(b) <= 0.
double Brent(const Fn& f, double a, double b, double fa, double fb) {
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < 200; ++it) {
    if (fb * fc > 0) {
      c = a, fc = fa, d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b, b = c, c = a;
      fa = fb, fb = fc, fc = fa;
    }
    const double tol = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 1e-300;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) return b;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        q = fa / fc, r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m, e = m;
      }
    } else {
      d = m, e = m;
    }
    a = b, fa = fb;
    b += std::abs(d) > tol ? d : (m > 0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

// Roots of f in (lo, hi] from grid brackets and candidate points; each refined
// by Brent and kept if |f| <= kCrossingTol. Sorted, merged.
std::vector<double> FindRoots(const Fn& f, double lo, double hi, const std::vector<double>& candidates) {
  std::vector<double> roots;
  auto refine = [&](double a, double b, double fa, double fb) {
    if (!(fa * fb <= 0.0) || !std::isfinite(fa) || !std::isfinite(fb)) return;
    const double r = fa == 0.0 ? a : fb == 0.0 ? b : Brent(f, a, b, fa, fb);
    if (std::abs(f(r)) <= kCrossingTol) roots.push_back(r);
  };
  const double ratio = std::pow(hi / lo, 1.0 / (kMarginGridPoints - 1));
  double a = lo, fa = f(a);
  for (int i = 1; i < kMarginGridPoints; ++i) {
    const double b = i == kMarginGridPoints - 1 ? hi : lo * std::pow(ratio, i);
    const double fb = f(b);
    refine(a, b, fa, fb);
    a = b, fa = fb;
  }
  for (double c : candidates) {
    if (!(c > lo && c <= hi)) continue;
    // widen a bracket around the candidate until f changes sign
    for (double d = 1e-10; d < 1e-2; d *= 4.0) {
      const double a2 = std::max(lo, c * (1.0 - d)), b2 = std::min(hi, c * (1.0 + d));
      const double f1 = f(a2), f2 = f(b2);
      if (f1 * f2 <= 0.0) {
        refine(a2, b2, f1, f2);
        break;
      }
    }
  }
  std::sort(roots.begin(), roots.end());
  std::vector<double> out;
  for (double r : roots)
    if (out.empty() || r - out.back() > kSameRootTol * std::max(1.0, r)) out.push_back(r);
  return out;
}

void RequireSiso(const StateSpace& s, const char* what) {
  if (s.inputs() != 1 || s.outputs() != 1) throw std::invalid_argument(std::string(what) + ": model is not SISO");
}

// theta of the unit-circle roots of N D~ - N~ D (Im L = 0 on the circle).
std::vector<double> PhaseCandidates(const StateSpace& L) {
  std::vector<double> th;
  Tf tf;
  try {
    tf = SsToTf(L);
  } catch (const std::exception&) {
    return th;
  }
  const Eigen::Index d = std::max(tf.num.size(), tf.den.size()) - 1;
  Eigen::VectorXd N = Eigen::VectorXd::Zero(d + 1), D = Eigen::VectorXd::Zero(d + 1);
  N.tail(tf.num.size()) = tf.num;
  D.tail(tf.den.size()) = tf.den;
  const Eigen::VectorXd Nr = N.reverse(), Dr = D.reverse();
  Eigen::VectorXd p = PolyMul(N, Dr) - PolyMul(Nr, D);
  Eigen::Index first = 0;
  while (first < p.size() && std::abs(p[first]) <= 1e-14 * p.cwiseAbs().maxCoeff()) ++first;
  if (first >= p.size() - 1) return th;
  p = p.tail(p.size() - first).eval();
  for (const Complex& r : PolyRoots(p))
    if (std::abs(std::abs(r) - 1.0) <= kCandidateCircleTol) th.push_back(std::abs(std::arg(r)));
  return th;
}

double WrapDeg(double deg) {
  double w = std::fmod(deg + 180.0, 360.0);
  if (w <= 0) w += 360.0;
  return w - 180.0;
}
}  // namespace

std::vector<double> MagnitudeCrossings(const StateSpace& G, double level) {
  RequireSiso(G, "MagnitudeCrossings");
  if (!(level > 0)) throw std::invalid_argument("MagnitudeCrossings: level must be positive");
  const FrequencyEvaluator ev(G);
  const Fn f = [&](double th) { return std::log(std::abs(ev(std::polar(1.0, th))(0, 0)) / level); };
  std::vector<double> cand;
  if (std::abs(G.D(0, 0)) < level && G.order() > 0) cand = SingularValueCrossings(G, level, kCandidateCircleTol);
  std::vector<double> th = FindRoots(f, 1e-6 * kPi, kPi, cand);
  for (double& t : th) t /= G.Ts;
  return th;
}

std::vector<double> RealAxisCrossings(const StateSpace& L) {
  RequireSiso(L, "RealAxisCrossings");
  const FrequencyEvaluator ev(L);
  const Fn f = [&](double th) {
    const Complex l = ev(std::polar(1.0, th))(0, 0);
    return l.imag() / std::abs(l);
  };
  return FindRoots(f, 1e-6 * kPi, kPi, PhaseCandidates(L));
}

LoopMargins Margins(const StateSpace& L) {
  RequireSiso(L, "Margins");
  LoopMargins m;
  const FrequencyEvaluator ev(L);
  auto Lof = [&](double th) { return ev(std::polar(1.0, th))(0, 0); };
  const double ts = L.Ts;

  // closed loop 1/(1 + L) and the disk margin
  const StateSpace one = StateSpace::Gain(Eigen::MatrixXd::Identity(1, 1), ts);
  const StateSpace S = Feedback(one, L, -1);  // u = r - L u
  m.closed_loop_spectral_radius = SpectralRadius(S);
  m.closed_loop_stable = m.closed_loop_spectral_radius < 1.0;
  if (m.closed_loop_stable) {
    StateSpace Sh = S;
    Sh.D.array() -= 0.5;
    const HinfNormResult h = HinfNorm(Sh);
    m.disk.alpha = 1.0 / h.value;
    m.disk.w = h.peak_w;
    m.disk.gain_margin_db = m.disk.alpha >= 2.0 ? kInf : 20.0 * std::log10((2.0 + m.disk.alpha) / (2.0 - m.disk.alpha));
    m.disk.phase_margin_deg = 2.0 * std::atan(m.disk.alpha / 2.0) * 180.0 / kPi;
  }

  // gain crossovers
  for (double w : MagnitudeCrossings(L, 1.0)) {
    GainCrossover g;
    g.w = w;
    g.phase_margin_deg = WrapDeg(180.0 + std::arg(Lof(w * ts)) * 180.0 / kPi);
    g.delay_margin_s = g.phase_margin_deg * kPi / 180.0 / w;
    m.gain_crossovers.push_back(g);
  }
  // phase crossovers: sin(angle L) = 0 with Re L < 0; theta = pi (and 0) are
  // crossings whenever L is real negative there.
  std::vector<double> th = RealAxisCrossings(L);
  const Complex l_pi = Lof(kPi);
  if (std::isfinite(l_pi.real()) && l_pi.real() < 0 && (th.empty() || th.back() < kPi * (1 - kSameRootTol)))
    th.push_back(kPi);
  // DC counts only without a pole at z = 1 (an integrator's "-180 at 0" is no crossing)
  bool pole_at_one = false;
  for (const Complex& p : Poles(L)) pole_at_one |= std::abs(p - 1.0) <= kIntegratorPoleTol;
  const Complex l_0 = Lof(0.0);
  if (!pole_at_one && std::isfinite(l_0.real()) && l_0.real() < 0) th.insert(th.begin(), 0.0);
  for (double t : th) {
    const Complex l = Lof(t);
    if (!(l.real() < 0) || !std::isfinite(l.real())) continue;
    m.phase_crossovers.push_back({t / ts, -20.0 * std::log10(std::abs(l))});
  }

  m.gain_margin_db = kInf, m.gain_margin_w = std::nan("");
  for (const auto& p : m.phase_crossovers)
    if (std::abs(p.gain_margin_db) < std::abs(m.gain_margin_db)) m.gain_margin_db = p.gain_margin_db, m.gain_margin_w = p.w;
  m.phase_margin_deg = kInf, m.phase_margin_w = std::nan("");
  m.delay_margin_s = kInf;
  for (const auto& g : m.gain_crossovers) {
    if (g.phase_margin_deg < m.phase_margin_deg) m.phase_margin_deg = g.phase_margin_deg, m.phase_margin_w = g.w;
    if (g.delay_margin_s >= 0 && g.delay_margin_s < m.delay_margin_s) m.delay_margin_s = g.delay_margin_s;
  }
  m.delay_margin_samples = m.delay_margin_s / ts;
  return m;
}

}  // namespace hinfdob::lft
