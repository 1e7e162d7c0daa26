// Internal: phase II of IpoptSdpSolver, the barrier (central) path. For
// mu_k -> 0 each stage centers c^T x / mu_k - log det X(x) (lmi/ipopt_stage.h)
// from the previous center (moved along the path's tangent with the
// predictor) and certifies a pair: x strictly feasible and the Newton-corrected
// dual Z = mu (W - W dX W), positive definite when the Newton decrement is below 1.
#pragma once

#include <limits>
#include <string>

#include <Eigen/Dense>

#include "lmi/ipopt_stage.h"
#include "lmi/sdp_options.h"
#include "lmi/sdp_result.h"
#include "lmi/sdp_trace.h"

namespace hinfdob::lmi::internal {

struct PathOutcome {
  bool certified = false;             ///< (bestx, bestZ) is a certified pair
  bool centered_feasible = false;     ///< c = 0: bestx is the analytic center
  bool stopped_on_objective = false;  ///< ended by objective_stall_tol
  Eigen::VectorXd bestx;
  BlockMatrix bestZ;
  double best_gap = std::numeric_limits<double>::infinity();  ///< Merit of the pair on orig
  double centered_delta = 0.0;  ///< the analytic center's Newton decrement
  std::string stop_reason;      ///< why it stopped before gap_tol ("" otherwise)
};

/// The path from the strictly feasible x (left at the last stage's point) at
/// barrier parameter mu, on p = WithBox(orig, ...); counts its iterations and
/// stages, and keeps its stage points and lowest iterate, in r.
PathOutcome RunBarrierPath(const SdpProblem& orig, const SdpProblem& p, BarrierOracle& oracle, PathRunner& runner,
                           const SdpSolverOptions& opt, const SdpTrace& trace, Eigen::VectorXd& x, double mu,
                           SdpResult& r);

}  // namespace hinfdob::lmi::internal
