// Internal: the barrier's Newton quantities, shared by phase I and the path:
// the step and decrement, the Newton-corrected dual, the tangent predictor and
// the most central barrier parameter of a point.
#pragma once

#include <limits>

#include <Eigen/Dense>

#include "lmi/barrier_oracle.h"
#include "lmi/sdp_problem.h"

namespace hinfdob::lmi::internal {

// Newton quantities at the current point of a stage.
struct NewtonInfo {
  Eigen::VectorXd g;   // gradient of c^T x / mu - log det X
  Eigen::VectorXd dx;  // -H^-1 g
  double delta = std::numeric_limits<double>::infinity();  // sqrt(g^T H^-1 g)
  bool ok = false;
};

/// H^-1 v for the barrier Hessian at the oracle's point: Jacobi-scaled
/// Cholesky (LDL^T if it fails) with two steps of iterative refinement (control
/// LMIs give cond(H) ~ 1e12 and more, and the Newton step decides how well
/// F_i . Z = c_i holds). Empty on failure.
Eigen::VectorXd SolveHessian(BarrierOracle& o, const Eigen::VectorXd& v);

/// The Newton step and decrement of c^T x / mu - log det X at the oracle's point.
NewtonInfo Newton(BarrierOracle& o, const Eigen::VectorXd& c, double mu);

/// Damped Newton centering of c^T x / mu - log det X (self-concordant: the
/// step 1 / (1 + delta) keeps X positive definite and decreases the function
/// while delta > kDampedNewtonDelta, and the exact minimizer along the Newton
/// direction, found from the blocks' eigenvalues of X^-1/2 dX X^-1/2, is taken
/// where it is longer; below it full steps converge quadratically), from a
/// strictly feasible x0 until the Newton decrement is at most delta_stop, and
/// then one full step more where it lowers the decrement (the point ends at
/// about delta_stop^2, pinned along the barrier's flat directions). Not
/// centered (centered = false) after max_iterations, when
/// |x| passes divergence_bound (no center: the set is unbounded along c = 0
/// directions) or when the Hessian solve fails; x is then the last iterate.
/// The oracle is left at x.
struct NewtonCentering {
  Eigen::VectorXd x;
  int iterations = 0;
  bool centered = false;
  double delta = std::numeric_limits<double>::infinity();
};
NewtonCentering CenterByNewton(BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
                               double delta_stop, int max_iterations, double divergence_bound);
/// Above this Newton decrement the centering step is damped (Nesterov's
/// 1 / (1 + delta)); at or below it a full step at least squares delta.
inline constexpr double kDampedNewtonDelta = 0.25;

/// Z = mu (W - W dX W), dX = sum dx_i F_i: F_i . Z = c_i exactly, positive
/// definite when the Newton decrement is below 1.
BlockMatrix CorrectedDual(const SdpProblem& p, const BarrierOracle& o, const Eigen::VectorXd& dx, double mu);

/// From the center x(mu), a step along the central path's tangent to where
/// the path is at mu_next (see newton.cpp).
Eigen::VectorXd PredictAlongPath(BarrierOracle& o, const Eigen::VectorXd& c, const Eigen::VectorXd& x, double mu,
                                 double mu_next);

/// The most central barrier parameter for the oracle's point (see newton.cpp).
double InitialMu(const Eigen::VectorXd& c, BarrierOracle& o, int n_total);

}  // namespace hinfdob::lmi::internal
