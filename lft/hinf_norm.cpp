#include "lft/hinf_norm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <limits>
#include <vector>

#include "lft/analysis.h"
#include "lft/freq_response.h"

namespace hinfdob::lft {

namespace {
using Eigen::MatrixXd;
constexpr double kPi = 3.14159265358979323846;
// QZ sweeps allowed per row of the pencil: LAPACK's dhgeqz allows 30 per
// eigenvalue; Eigen's default (40 per row) is raised so a slow pencil converges
// rather than falls back.
constexpr Eigen::Index kQzIterationsPerRow = 60;
// Shift of the fallback's shift-and-invert: |sigma| = 1.53, away from the unit
// circle (the crossings) and from the real axis (the pencil's reciprocal pairs).
constexpr double kShiftRe = 0.9, kShiftIm = 1.237;
std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

std::vector<double> SingularValueCrossings(const StateSpace& s, double gamma, double uc_tol, CrossingMethod method) {
  const auto n = s.order(), m = s.inputs();
  const MatrixXd R = gamma * gamma * MatrixXd::Identity(m, m) - s.D.transpose() * s.D;
  Eigen::LLT<MatrixXd> llt(R);
  if (llt.info() != Eigen::Success)
    throw std::domain_error("SingularValueCrossings: gamma " + Num(gamma) + " is not above sigma_max(D)");
  const MatrixXd RiDtC = llt.solve(s.D.transpose() * s.C);
  const MatrixXd RiBt = llt.solve(s.B.transpose());
  const MatrixXd Ah = s.A + s.B * RiDtC;
  MatrixXd E = MatrixXd::Zero(2 * n, 2 * n), F = MatrixXd::Zero(2 * n, 2 * n);
  E.topLeftCorner(n, n).setIdentity();
  E.bottomLeftCorner(n, n) = -s.C.transpose() * s.C - s.C.transpose() * s.D * RiDtC;
  E.bottomRightCorner(n, n) = -Ah.transpose();
  F.topLeftCorner(n, n) = Ah;
  F.topRightCorner(n, n) = s.B * RiBt;
  F.bottomRightCorner(n, n) = -MatrixXd::Identity(n, n);
  if (!F.allFinite() || !E.allFinite())
    throw std::domain_error("SingularValueCrossings: the level-set pencil is not finite at gamma " + Num(gamma));
  std::vector<double> th;
  auto keep = [&](Complex lam) {
    if (std::abs(std::abs(lam) - 1.0) <= uc_tol) th.push_back(std::abs(std::arg(lam)));
  };
  // F v = lambda E v, by QZ. RealQZ itself, not GeneralizedEigenSolver: the
  // latter's info() asserts (Debug builds) when QZ did not converge, so its
  // failure could not be checked. The eigenvalues come from the generalized
  // Schur form S, T as GeneralizedEigenSolver takes them: 1x1 blocks S_ii / T_ii,
  // 2x2 blocks (with T's block diagonal) a conjugate pair.
  Eigen::RealQZ<MatrixXd> qz(F.rows());
  bool qz_ok = false;
  if (method == CrossingMethod::kQz) {
    qz.setMaxIterations(kQzIterationsPerRow * static_cast<Eigen::Index>(2 * n));
    qz.compute(F, E, false);
    qz_ok = qz.info() == Eigen::Success;
  }
  if (qz_ok) {
    const MatrixXd& S = qz.matrixS();
    const MatrixXd& T = qz.matrixT();
    const Eigen::Index N = S.rows();
    for (Eigen::Index i = 0; i < N;) {
      if (i == N - 1 || S(i + 1, i) == 0.0) {
        if (T(i, i) != 0.0) keep(Complex(S(i, i) / T(i, i), 0.0));  // T_ii = 0: an eigenvalue at infinity
        ++i;
        continue;
      }
      const double a = T(i, i), b = T(i + 1, i + 1), beta = a * b;
      Eigen::Matrix2d S2 = S.block<2, 2>(i, i) * Eigen::Vector2d(b, a).asDiagonal();
      const double p = 0.5 * (S2(0, 0) - S2(1, 1));
      const double z = std::sqrt(std::abs(p * p + S2(1, 0) * S2(0, 1)));
      const Complex alpha(S2(1, 1) + p, beta > 0 ? z : -z);
      if (beta != 0.0) {
        keep(alpha / beta);
        keep(std::conj(alpha) / beta);
      }
      i += 2;
    }
  } else {
    // QZ did not converge: the same eigenvalues by a shift-and-invert
    // standard problem, (F - sigma E)^-1 E v = mu v with lambda = sigma + 1/mu
    // (Francis QR on a different matrix). sigma is off the unit circle and
    // off the real axis, where no crossing lies; the pencil is regular, so
    // F - sigma E is invertible for all but 2n values of sigma.
    const Complex sigma(kShiftRe, kShiftIm);
    const Eigen::MatrixXcd Fs = F.cast<Complex>() - sigma * E.cast<Complex>();
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(Fs);
    const Eigen::MatrixXcd S = lu.solve(E.cast<Complex>());
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(S, false);
    if (ces.info() != Eigen::Success || !S.allFinite())
      throw std::runtime_error("SingularValueCrossings: neither QZ nor the shifted QR converged at gamma " + Num(gamma));
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      const Complex mu = ces.eigenvalues()[i];
      if (std::abs(mu) > 0.0) keep(sigma + 1.0 / mu);  // mu = 0: lambda at infinity
    }
  }
  std::sort(th.begin(), th.end());
  return th;
}

HinfNormResult HinfNorm(const StateSpace& sys, const HinfNormOptions& options) {
  HinfNormResult res;
  const StateSpace s = Balance(sys);
  const double ts = sys.Ts;
  const FrequencyEvaluator G(s);
  auto sigma = [&](double th) { return G.MaxSingularValue(th); };

  const Roots poles = Poles(s);
  double rho = 0.0;
  for (const auto& p : poles) rho = std::max(rho, std::abs(p));
  res.stable = rho < 1.0;
  // A pole on the unit circle (to rounding) makes the norm infinite.
  for (const auto& p : poles) {
    if (std::abs(std::abs(p) - 1.0) <= 1e-14) {
      const double th = std::abs(std::arg(p));
      const double v = sigma(th);
      if (!std::isfinite(v) || v > 1e15) {
        res.finite = false;
        res.value = res.upper_bound = std::numeric_limits<double>::infinity();
        res.peak_theta = th;
        res.peak_w = th / ts;
        return res;
      }
    }
  }

  // Initial lower bound: D, theta = 0, pi, and the frequency of the pole closest
  // to the unit circle relative to its distance (Bruinsma-Steinbuch's choice).
  std::vector<double> cand{0.0, kPi};
  double best_ratio = -1.0, th_pole = 0.0;
  for (const auto& p : poles) {
    const double r = std::abs(p);
    if (p.imag() == 0.0 && p.real() >= 0.0) continue;
    const double ratio = std::abs(p.imag() / p.real()) / std::max(1e-300, std::abs(1.0 - r));
    if (ratio > best_ratio) {
      best_ratio = ratio;
      th_pole = std::abs(std::arg(p));
    }
  }
  cand.push_back(th_pole);
  // Also the peaks of lightly damped modes.
  for (const auto& p : poles)
    if (p.imag() > 0.0) cand.push_back(std::arg(p));
  double lb = MaxSingularValue(s.D.cast<Complex>());
  double th_lb = 0.0;
  for (double th : cand) {
    const double v = sigma(th);
    if (v > lb) {
      lb = v;
      th_lb = th;
    }
  }
  if (s.order() == 0 || lb == 0.0) {
    res.value = res.upper_bound = lb;
    return res;
  }

  double lo_bracket = 0.0, hi_bracket = kPi;
  double gamma = lb * (1.0 + 2.0 * options.rel_tol);
  for (int it = 0; it < options.max_iterations; ++it) {
    res.iterations = it + 1;
    gamma = lb * (1.0 + 2.0 * options.rel_tol);
    std::vector<double> th = SingularValueCrossings(s, gamma, options.unit_circle_tol);
    if (th.empty()) break;
    std::vector<double> pts{0.0};
    pts.insert(pts.end(), th.begin(), th.end());
    pts.push_back(kPi);
    double new_lb = lb, new_th = th_lb;
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      const double mid = 0.5 * (pts[i] + pts[i + 1]);
      const double v = sigma(mid);
      if (v > new_lb) {
        new_lb = v;
        new_th = mid;
        lo_bracket = pts[i];
        hi_bracket = pts[i + 1];
      }
    }
    for (double t : {0.0, kPi}) {
      const double v = sigma(t);
      if (v > new_lb) {
        new_lb = v;
        new_th = t;
        lo_bracket = std::max(0.0, t - 1e-3);
        hi_bracket = std::min(kPi, t + 1e-3);
      }
    }
    if (new_lb <= gamma) break;  // crossings were spurious: no level above gamma
    lb = new_lb;
    th_lb = new_th;
  }
  // Golden-section polish of the peak inside the last bracket that raised the bound.
  if (hi_bracket - lo_bracket > 0.0 && th_lb >= lo_bracket && th_lb <= hi_bracket) {
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = lo_bracket, b = hi_bracket;
    double c = b - gr * (b - a), d = a + gr * (b - a);
    double fc = sigma(c), fd = sigma(d);
    for (int k = 0; k < 80 && (b - a) > 1e-13; ++k) {
      if (fc > fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - gr * (b - a);
        fc = sigma(c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + gr * (b - a);
        fd = sigma(d);
      }
    }
    const double tm = fc > fd ? c : d;
    const double fm = std::max(fc, fd);
    if (fm > lb) {
      lb = fm;
      th_lb = tm;
    }
  }
  res.value = lb;
  res.upper_bound = std::max(gamma, lb);
  res.peak_theta = th_lb;
  res.peak_w = th_lb / ts;
  return res;
}

}  // namespace hinfdob::lft
