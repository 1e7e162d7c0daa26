// SDP solvers: a small interface, and IpoptSdpSolver. Its rooms: the options
// and algorithm (sdp_options.h), the result (sdp_result.h), sizing (sizing.h),
// the primal-dual method (primal_dual.h), phase I (phase_one.h), the barrier
// path (barrier_path.h) on the Ipopt stage (ipopt_stage.h) with its Newton
// quantities (newton.h), the trace printer (sdp_trace.h); DoSolve orchestrates.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lmi/sdp_options.h"
#include "lmi/sdp_problem.h"
#include "lmi/sdp_result.h"
#include "lmi/sizing.h"

namespace hinfdob::lmi {

/// The interface another backend could implement (Drake's solver_base idea).
class SdpSolver {
 public:
  virtual ~SdpSolver() = default;
  /// Validates the problem and options, then solves.
  /// x0 (optional, size m): a starting point; if strictly feasible phase I is
  /// skipped, otherwise phase I starts from it.
  SdpResult Solve(const SdpProblem& problem, const SdpSolverOptions& options = {},
                  const Eigen::VectorXd& x0 = Eigen::VectorXd()) const;
  /// The same from start.x, with start.Z (if not empty: one positive definite
  /// matrix per block of problem) as the primal-dual phase's first dual.
  SdpResult Solve(const SdpProblem& problem, const SdpSolverOptions& options, const SdpIterate& start) const;
  virtual std::string name() const = 0;

 protected:
  virtual SdpResult DoSolve(const SdpProblem& problem, const SdpSolverOptions& options,
                            const SdpIterate& start) const = 0;
};

/// The barrier (central) path: for mu_k -> 0, Ipopt minimizes
///   c^T x / mu_k - log det X(x)
/// (exact gradient and dense Hessian H_ij = tr(W F_i W F_j), W = X^-1, assembled
/// blockwise: from SdpProblem::structure where present, else sparse F_i as
/// rank-one sums), warm-started from the previous center.
/// Every stage yields a certified pair: x strictly feasible, and the
/// Newton-corrected dual Z = mu (W - W dX W), dX = sum dx_i F_i, which satisfies
/// F_i . Z = c_i exactly and is positive definite when the Newton decrement is < 1.
/// A phase I (minimize t s.t. X(x) + t I PSD, same machinery) finds a strictly
/// feasible start or a Farkas certificate of infeasibility.
class IpoptSdpSolver : public SdpSolver {
 public:
  std::string name() const override { return "ipopt-barrier"; }

 protected:
  SdpResult DoSolve(const SdpProblem& problem, const SdpSolverOptions& options,
                    const SdpIterate& start) const override;
};

}  // namespace hinfdob::lmi
