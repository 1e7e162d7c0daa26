#include "lmi/newton.h"

#include <algorithm>
#include <cmath>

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
      out.centered = true;
      return out;
    }
    if (out.iterations >= max_iterations) return out;
    double t = ni.delta > kDampedNewtonDelta ? 1.0 / (1.0 + ni.delta) : 1.0;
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
