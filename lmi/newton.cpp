#include "lmi/newton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "lmi/dense_lapack.h"

namespace hinfdob::lmi::internal {

// H^-1 v for the barrier Hessian at the oracle's point: Jacobi-scaled LDLT with
// two steps of iterative refinement (control LMIs give cond(H) ~ 1e12 and more,
// and the Newton step decides how well F_i . Z = c_i holds). Empty on failure.
Eigen::VectorXd SolveHessian(BarrierOracle& o, const Eigen::VectorXd& v) {
  const Eigen::MatrixXd& H = o.Hessian();
  const Eigen::VectorXd d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hs = d.asDiagonal() * H * d.asDiagonal();
  // Blocked Cholesky first (H is positive definite unless rounding says
  // otherwise; Eigen's LDLT is unblocked, 5-10x slower at m ~ 1000), LDLT if it fails.
  auto refine = [&](const auto& f) -> Eigen::VectorXd {
    Eigen::VectorXd y = d.cwiseProduct(f.solve(d.cwiseProduct(v)));
    for (int k = 0; k < 2; ++k) y += d.cwiseProduct(f.solve(d.cwiseProduct(v - H * y)));
    if (!y.allFinite()) return {};
    return y;
  };
  struct Factor {  // LAPACK's Cholesky, behind the solve() that refine() calls
    Eigen::MatrixXd L;
    Eigen::VectorXd solve(const Eigen::VectorXd& r) const { return CholeskySolve(L, r); }
  } chol{Hs};
  if (CholeskyInPlace(chol.L)) return refine(chol);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(Hs);
  if (ldlt.info() != Eigen::Success) return {};
  return refine(ldlt);
}

NewtonInfo Newton(BarrierOracle& o, const Eigen::VectorXd& c, double mu) {
  NewtonInfo n;
  n.g = c / mu + o.grad();
  const Eigen::VectorXd y = SolveHessian(o, n.g);
  if (y.size() == 0) return n;
  n.dx = -y;
  n.delta = std::sqrt(std::max(0.0, n.g.dot(y)));
  n.ok = true;
  return n;
}

namespace {

// The minimizer over t of f(x + t dx) = t c.dx / mu - sum_b log det(X_b + t dX_b)
// (the centering function along the Newton direction), from the eigenvalues
// lambda of X_b^-1/2 dX_b X_b^-1/2: f'(t) = c.dx / mu - sum lambda / (1 + t lambda),
// increasing in t; safeguarded Newton on f' over [0, t_max). 0 when the
// eigenvalues are not at hand or f does not decrease along dx.
constexpr int kLineSearchIterations = 50;
constexpr double kLineSearchTol = 1e-10;  // relative change of t that ends the scalar Newton iteration
double ExactStep(const BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& dx) {
  const SdpProblem& p = o.problem();
  const BlockMatrix dX = LinearPart(p, dx);
  std::vector<double> lam;
  for (int b = 0; b < p.num_blocks(); ++b) {
    const Eigen::MatrixXd& X = o.X()[b];
    if (p.IsDiagonal(b)) {
      for (Eigen::Index i = 0; i < X.rows(); ++i) lam.push_back(dX[b](i, 0) / X(i, 0));
      continue;
    }
    const Eigen::LLT<Eigen::MatrixXd> L(X);
    if (L.info() != Eigen::Success) return 0.0;
    Eigen::MatrixXd T = L.matrixL().solve(dX[b]);
    T = L.matrixL().solve(T.transpose().eval());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (T + T.transpose()), Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) return 0.0;
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) lam.push_back(es.eigenvalues()(i));
  }
  const double s = c.dot(dx) / mu;
  double lmin = 0.0;
  for (double l : lam) lmin = std::min(lmin, l);
  const double tmax = lmin < 0.0 ? -1.0 / lmin : std::numeric_limits<double>::infinity();
  auto d1 = [&](double t) {
    double v = s;
    for (double l : lam) v -= l / (1.0 + t * l);
    return v;
  };
  auto d2 = [&](double t) {
    double v = 0.0;
    for (double l : lam) v += (l / (1.0 + t * l)) * (l / (1.0 + t * l));
    return v;
  };
  if (!(d1(0.0) < 0.0) || !std::isfinite(tmax)) return 0.0;  // no descent, or no boundary along dx
  double lo = 0.0, hi = tmax, t = std::min(1.0, 0.5 * tmax);
  for (int k = 0; k < kLineSearchIterations; ++k) {
    const double g = d1(t);
    (g < 0.0 ? lo : hi) = t;
    double tn = t - g / d2(t);
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    const bool done = std::abs(tn - t) <= kLineSearchTol * t;
    t = tn;
    if (done) break;
  }
  return t;
}

}  // namespace

NewtonCentering CenterByNewton(BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
                               double delta_stop, int max_iterations, double divergence_bound) {
  // Halvings of a step that rounding takes out of the cone (the damped step
  // stays inside in exact arithmetic).
  constexpr int kMaxHalvings = 30;
  NewtonCentering out;
  out.x = x0;
  if (!o.Evaluate(out.x)) return out;
  while (true) {
    const NewtonInfo ni = Newton(o, c, mu);
    if (!ni.ok) return out;
    out.delta = ni.delta;
    if (ni.delta <= delta_stop) {
      // One full step more: the decrement falls to about delta^2, so the
      // point is pinned to the center well inside delta_stop along the
      // barrier's flat directions (where delta_stop alone leaves it to where
      // the iteration came from). Kept where rounding lets the decrement fall.
      const Eigen::VectorXd xn = out.x + ni.dx;
      bool kept = false;
      if (o.Evaluate(xn)) {
        const NewtonInfo n2 = Newton(o, c, mu);
        if (n2.ok && n2.delta < ni.delta) {
          out.x = xn;
          out.delta = n2.delta;
          ++out.iterations;
          kept = true;
        }
      }
      if (!kept) o.Evaluate(out.x);
      out.centered = true;
      return out;
    }
    if (out.iterations >= max_iterations) return out;
    double t = ni.delta > kDampedNewtonDelta ? 1.0 / (1.0 + ni.delta) : 1.0;
    // Damped: the exact minimizer along dx where it is longer (it decreases
    // the function at least as much as the damped step does).
    if (ni.delta > kDampedNewtonDelta) t = std::max(t, ExactStep(o, c, mu, ni.dx));
    bool moved = false;
    for (int h = 0; h < kMaxHalvings && !moved; ++h, t *= 0.5) {
      const Eigen::VectorXd xn = out.x + t * ni.dx;
      if (o.Evaluate(xn)) {
        out.x = xn;
        moved = true;
      }
    }
    ++out.iterations;
    if (!moved) {
      o.Evaluate(out.x);
      return out;
    }
    if (!(out.x.cwiseAbs().maxCoeff() < divergence_bound)) return out;
  }
}

// Z = mu (W - W dX W), dX = sum dx_i F_i.
BlockMatrix CorrectedDual(const SdpProblem& p, const BarrierOracle& o, const Eigen::VectorXd& dx,
                          double mu) {
  const BlockMatrix dX = LinearPart(p, dx);
  BlockMatrix Z(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    const Eigen::MatrixXd& W = o.W()[b];
    if (p.IsDiagonal(b)) {
      Z[b] = mu * (W - W.cwiseProduct(dX[b]).cwiseProduct(W));
    } else {
      Eigen::MatrixXd z = mu * (W - W * dX[b] * W);
      Z[b] = 0.5 * (z + z.transpose());
    }
  }
  return Z;
}

// The predictor: from the center x(mu), a step along the central path's
// tangent x'(mu) = H^-1 c / mu^2 (from c / mu + grad phi(x(mu)) = 0) to where
// the path is at mu_next, shortened by halves until X stays positive definite
// and then to kPredictorFraction of that, so the corrector (Ipopt's centering
// at mu_next) starts near its center instead of at the old one.
constexpr double kPredictorFraction = 0.9;
Eigen::VectorXd PredictAlongPath(BarrierOracle& o, const Eigen::VectorXd& c, const Eigen::VectorXd& x,
                                 double mu, double mu_next) {
  if (!o.Evaluate(x)) return x;
  const Eigen::VectorXd hc = SolveHessian(o, c);
  if (hc.size() == 0 || !hc.allFinite()) return x;
  const Eigen::VectorXd dx = ((mu_next - mu) / (mu * mu)) * hc;
  double alpha = 1.0;
  for (int k = 0; k < 30; ++k, alpha *= 0.5)
    if (o.Evaluate(x + alpha * dx)) break;
  if (alpha < 1.0) alpha *= kPredictorFraction;
  const Eigen::VectorXd y = x + alpha * dx;
  if (!o.Evaluate(y)) {
    o.Evaluate(x);
    return x;
  }
  return y;
}

// The most central barrier parameter for a given x: mu minimizing the Newton
// decrement ||c/mu + grad phi||_{H^-1}, i.e. 1/mu = -(c' H^-1 grad phi)/(c' H^-1 c).
// When the barrier gradient points along c (the minimizer is at mu < 0), any
// large mu is central enough: fall back to balancing the gradient norms.
double InitialMu(const Eigen::VectorXd& c, BarrierOracle& o, int n_total) {
  const double cn = c.norm();
  if (cn == 0.0) return 1.0;
  const Eigen::VectorXd hc = SolveHessian(o, c);
  if (hc.size()) {
    const double cc = c.dot(hc), cg = o.grad().dot(hc);
    if (cc > 0 && cg < 0 && std::isfinite(cc / -cg)) return cc / -cg;
  }
  const double gb = o.grad().norm();
  return gb > 0 ? cn / gb : cn / std::max(1, n_total);
}

}  // namespace hinfdob::lmi::internal
