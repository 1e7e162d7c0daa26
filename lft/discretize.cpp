#include "lft/discretize.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lft/freq_response.h"
#include "lft/interconnect.h"
#include "lft/robustness.h"

namespace hinfdob::lft {

namespace {
using Eigen::MatrixXd;
constexpr double kPi = 3.14159265358979323846;

void RequireSiso(const ContinuousModel& c) {
  if (c.B.cols() != 1 || c.C.rows() != 1 || c.D.rows() != 1 || c.D.cols() != 1 || c.A.rows() != c.A.cols() ||
      c.B.rows() != c.A.rows() || c.C.cols() != c.A.rows())
    throw std::invalid_argument("discretize: the continuous model must be SISO with consistent shapes");
}

// top-right block of expm([[A, B], [0, 0]] h): int_0^h e^{A s} ds B; top-left: e^{A h}.
void HoldIntegral(const ContinuousModel& c, double h, MatrixXd* phi, MatrixXd* gamma) {
  const Eigen::Index n = c.A.rows();
  MatrixXd M = MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = c.A * h;
  M.topRightCorner(n, 1) = c.B * h;
  const MatrixXd E = M.exp();
  *phi = E.topLeftCorner(n, n);
  *gamma = E.topRightCorner(n, 1);
}
}  // namespace

Complex ContinuousResponse(const ContinuousModel& c, Complex s) {
  const Eigen::Index n = c.A.rows();
  if (n == 0) return c.D(0, 0);
  const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - c.A.cast<Complex>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(c.B.cast<Complex>());
  return (c.C.cast<Complex>() * x)(0, 0) + c.D(0, 0);
}

ContinuousModel ContinuousFromZpk(const Zpk& zpk_s) {
  Zpk z = zpk_s;
  z.Ts = 1.0;  // the realization's algebra does not depend on the variable's name
  const StateSpace s = ZpkToSs(z);
  return {s.A, s.B, s.C, s.D};
}

Zpk MakeWeight(double dc, double hf, double freq_hz, double mag) {
  if (!(dc >= 0 && hf >= 0 && freq_hz > 0 && mag > std::min(dc, hf) && mag < std::max(dc, hf)))
    throw std::invalid_argument("MakeWeight: needs dc, hf >= 0, freq_hz > 0 and mag strictly between dc and hf");
  const double w = 2 * kPi * freq_hz * std::sqrt((mag * mag - hf * hf) / (dc * dc - mag * mag));
  Zpk z;
  z.Ts = 1.0;
  z.poles = {Complex(-w, 0.0)};
  if (hf > 0) {
    z.gain = hf;
    z.zeros = {Complex(-dc * w / hf, 0.0)};
  } else {
    z.gain = dc * w;
  }
  return z;
}

StateSpace DiscretizeZoh(const ContinuousModel& c, double ts, double delay_s) {
  RequireSiso(c);
  if (!(ts > 0) || !(delay_s >= 0) || !std::isfinite(delay_s))
    throw std::invalid_argument("DiscretizeZoh: needs ts > 0 and a delay >= 0");
  const Eigen::Index n = c.A.rows();
  // delay = N ts + eps; an eps within rounding of a whole sample is that sample
  double whole = std::floor(delay_s / ts);
  double eps = delay_s - whole * ts;
  if (eps > ts * (1.0 - 1e-12)) whole += 1.0, eps = 0.0;
  if (eps < ts * 1e-12) eps = 0.0;
  const int N = static_cast<int>(whole);
  MatrixXd phi, gamma_full;
  HoldIntegral(c, ts, &phi, &gamma_full);
  StateSpace f;
  if (eps == 0.0) {
    f = StateSpace(phi, gamma_full, c.C, c.D, ts);
  } else {
    MatrixXd phi0, gamma0;
    HoldIntegral(c, ts - eps, &phi0, &gamma0);
    const MatrixXd gamma1 = gamma_full - gamma0;
    // states [x; w], w[k] = v[k-1]
    MatrixXd A = MatrixXd::Zero(n + 1, n + 1), B = MatrixXd::Zero(n + 1, 1), C = MatrixXd::Zero(1, n + 1);
    A.topLeftCorner(n, n) = phi;
    A.topRightCorner(n, 1) = gamma1;
    B.topRows(n) = gamma0;
    B(n, 0) = 1.0;
    C.leftCols(n) = c.C;
    C(0, n) = c.D(0, 0);  // y(k ts) sees the input held before the delayed edge
    f = StateSpace(A, B, C, MatrixXd::Zero(1, 1), ts);
  }
  return WithDelay(f, N);
}

StateSpace DiscretizeTustin(const ContinuousModel& c, double ts, double prewarp_hz) {
  RequireSiso(c);
  if (!(ts > 0)) throw std::invalid_argument("DiscretizeTustin: needs ts > 0");
  double alpha = 2.0 / ts;
  if (prewarp_hz > 0) {
    const double w = 2 * kPi * prewarp_hz;
    if (!(w * ts < kPi)) throw std::invalid_argument("DiscretizeTustin: prewarp frequency at or above Nyquist");
    alpha = w / std::tan(w * ts / 2);
  }
  const Eigen::Index n = c.A.rows();
  if (n == 0) return StateSpace::Gain(c.D, ts);
  const MatrixXd I = MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<MatrixXd> lu(alpha * I - c.A);
  const MatrixXd Ad = lu.solve(alpha * I + c.A);
  const MatrixXd R = lu.solve(c.B);                                        // (alpha I - A)^-1 B
  const MatrixXd L = (alpha * I - c.A).transpose().partialPivLu().solve(c.C.transpose()).transpose();  // C (alpha I - A)^-1
  const double k = std::sqrt(2 * alpha);
  return StateSpace(Ad, k * R, k * L, c.D + c.C * R, ts);
}

Zpk DiscretizeMatched(const Zpk& zpk_s, double ts) {
  if (!(ts > 0)) throw std::invalid_argument("DiscretizeMatched: needs ts > 0");
  Zpk d;
  d.Ts = ts;
  for (const Complex& p : zpk_s.poles) d.poles.push_back(std::exp(p * ts));
  for (const Complex& z : zpk_s.zeros) d.zeros.push_back(std::exp(z * ts));
  const size_t r = zpk_s.poles.size() - zpk_s.zeros.size();
  for (size_t i = 0; i + 1 < r; ++i) d.zeros.push_back(Complex(-1.0, 0.0));
  // exact conjugates after the map (exp of a pair is a pair to rounding)
  for (Roots* roots : {&d.poles, &d.zeros}) {
    for (Complex& v : *roots)
      if (std::abs(v.imag()) <= 1e-14 * std::abs(v)) v = Complex(v.real(), 0.0);
    SortRoots(*roots);
    for (size_t i = 0; i + 1 < roots->size(); ++i)
      if ((*roots)[i].imag() != 0.0) {
        (*roots)[i + 1] = std::conj((*roots)[i]);
        ++i;
      }
  }
  const double w0 = kMatchedGainTheta / ts;
  d.gain = 1.0;
  Zpk s = zpk_s;
  s.Ts = 1.0;
  const double hc = std::abs(Evaluate(s, Complex(0.0, w0)));
  const double hd = std::abs(Evaluate(d, std::polar(1.0, w0 * ts)));
  d.gain = (zpk_s.gain < 0 ? -1.0 : 1.0) * hc / hd;
  // the sign at that frequency: match the real part's sign of the response
  const Complex a = Evaluate(s, Complex(0.0, w0)), b = Evaluate(d, std::polar(1.0, w0 * ts));
  if (std::real(a * std::conj(b)) < 0) d.gain = -d.gain;
  return d;
}

double DiscretizationMismatch(const ContinuousModel& c, const StateSpace& d, double delay_s) {
  const FrequencyEvaluator ev(d);
  const double ts = d.Ts;
  const double l0 = std::log(kDiscretizationCheckThetaMin), l1 = std::log(kDiscretizationCheckTheta);
  std::vector<double> th(kDiscretizationCheckPoints);
  std::vector<Complex> hc(th.size()), hd(th.size());
  double peak = 0.0;
  for (size_t i = 0; i < th.size(); ++i) {
    th[i] = std::exp(l0 + (l1 - l0) * static_cast<double>(i) / (kDiscretizationCheckPoints - 1));
    const double w = th[i] / ts;
    hc[i] = ContinuousResponse(c, Complex(0.0, w)) * std::polar(1.0, -w * delay_s);
    hd[i] = ev(std::polar(1.0, th[i]))(0, 0);
    peak = std::max(peak, std::abs(hc[i]));
  }
  double worst = 0.0;
  for (size_t i = 0; i < th.size(); ++i) {
    // relative to the response there, floored where the model has a zero (its own peak times 1e-6)
    const double scale = std::max({std::abs(hc[i]), 1e-6 * peak, 1e-300});
    const double e = std::abs(hd[i] - hc[i]) / scale / (kDiscretizationTol * th[i]);
    worst = std::max(worst, std::isfinite(e) ? e : std::numeric_limits<double>::infinity());
  }
  return worst;
}

}  // namespace hinfdob::lft
