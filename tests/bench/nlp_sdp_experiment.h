// An SDP handed to Ipopt as a smooth convex NLP, so that Ipopt's own
// primal-dual interior-point method (its barrier, multipliers and mu strategy)
// drives the path instead of IpoptSdpSolver's outer loop of fixed-mu stages:
//
//   minimize c^T x  subject to  g_b(x) = det(X_b(x))^(1/n_b) >= 0  (dense blocks),
//                               X_jj(x) >= 0                       (diagonal blocks),
//
// g_b is the geometric mean of X_b's eigenvalues: concave on the PD cone, so
// the Lagrangian's Hessian sum_b lambda_b g_b / n_b (H_b - v_b v_b^T / n_b)
// (H_b the log-det barrier's Hessian, v_b = tr(W_b F_i)) is positive
// semidefinite, and Ipopt's barrier -mu log g_b is (mu / n_b) times the block's
// log-det barrier. Ipopt cannot see the cone: at an X_b that is not positive
// definite g_b reports an evaluation error and Ipopt cuts its step.
// The dual is read from the multipliers: Z_b = (lambda_b g_b / n_b) W_b.
// An experiment of the benchmarks, not part of the library: `make bench` runs
// it beside IpoptSdpSolver (docs/benchmarks.md, "The SDP path on Ipopt's
// primal-dual machinery", has what it gives).
#pragma once

#include "lmi/sdp_solver.h"

namespace hinfdob::lmi {

class IpoptNlpSdpSolver : public SdpSolver {
 public:
  std::string name() const override { return "ipopt-nlp"; }
  /// Ipopt's mu strategy: "adaptive" (Mehrotra probing) or "monotone".
  std::string mu_strategy = "adaptive";

 protected:
  SdpResult DoSolve(const SdpProblem& problem, const SdpSolverOptions& options,
                    const SdpIterate& start) const override;
};

}  // namespace hinfdob::lmi
