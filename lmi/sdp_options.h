// The options of an SDP solve, and the algorithm it runs.
#pragma once

#include <functional>
#include <limits>
#include <string>

#include <Eigen/Dense>

namespace hinfdob::lmi {

/// How IpoptSdpSolver reaches the optimum (docs/design/sdp_solver.md):
///  - kPrimalDual (the default): infeasible-start Nesterov-Todd steps with
///    Mehrotra's corrector (lmi/primal_dual.h), one Schur complement per
///    iteration; where they stop short of a pair within gap_tol or dimacs_tol,
///    phase I and the predictor barrier path run afresh and the better pair is
///    reported. Feasibility problems (c = 0) and continued paths (initial_mu or
///    max_stages set) run the predictor barrier path instead.
///  - kBarrierPredictor: phase I, then the barrier path whose stages start from
///    the previous center moved along the central path's tangent to the new mu
///    (PredictAlongPath), Ipopt's centering being the corrector; mu shrinks by
///    0.3 per stage.
///  - kBarrierLongStep: phase I, then the long-step barrier path: each stage
///    starts from the previous center, mu shrinks by 0.02 per stage (0.1 leaves
///    SDPLIB's control2 and hinf1 above DIMACS 1e-7). synth's gamma path: its
///    coordinate changes are tuned to these stages (docs/benchmarks.md).
enum class SdpAlgorithm { kPrimalDual, kBarrierPredictor, kBarrierLongStep };
/// "primal-dual", "barrier-predictor", "barrier-long-step".
std::string ToString(SdpAlgorithm a);

/// The best certified pair of a primal-dual phase so far, as
/// SdpSolverOptions::primal_dual_stop sees it: the values a result ended there
/// reports (SdpResult::gap, primal_objective, dual_objective).
struct PrimalDualBestPair {
  bool has_pair = false;
  double gap = std::numeric_limits<double>::infinity();
  double primal_objective = 0.0, dual_objective = 0.0;
};

/// SdpSolverOptions::variable_bound for "no box block".
inline constexpr double kNoVariableBound = std::numeric_limits<double>::infinity();

struct SdpSolverOptions {
  SdpAlgorithm algorithm = SdpAlgorithm::kPrimalDual;
  /// Target relative duality gap (DIMACS err5) of a certified primal-dual pair.
  double gap_tol = 1e-8;
  /// Reported as "optimal" when every DIMACS error is at most this; a certified
  /// pair above it but with gap below inaccurate_gap_tol is "inaccurate".
  double dimacs_tol = 1e-7;
  double inaccurate_gap_tol = 1e-4;
  /// A stage is centered when the Newton decrement delta = sqrt(g^T H^-1 g) is
  /// below this; delta < 1 makes the Newton-corrected dual matrix positive definite.
  double centering_delta = 0.5;
  /// |x|_inf beyond which iterates count as diverging (unboundedness test).
  double divergence_bound = 1e12;
  /// The solver adds |x_i| <= variable_bound (see WithBox in lmi/phase_one.h);
  /// results with some |x_i| above a tenth of it are flagged. kNoVariableBound:
  /// no box, for problems whose own constraints bound what the objective
  /// needs (a caller continuing the primal-dual phase across changes of
  /// variables, where the box would not follow the map).
  double variable_bound = 1e6;
  /// > 0: stop the path when a stage lowers the objective by less than this,
  /// relative to 1 + |c^T x| (for callers that need the primal value only to
  /// that accuracy; the result's status still reflects the best certified pair).
  double objective_stall_tol = 0.0;
  /// > 0: phase II's first barrier parameter (continuing a path from a center
  /// of an equivalent problem, e.g. after a change of coordinates); 0: the most
  /// central mu for the start point (InitialMu).
  double initial_mu = 0.0;
  /// kPrimalDual, where the phase stops short of gap_tol: true runs phase I
  /// and the barrier path afresh; false reports the phase's own result (its best
  /// certified pair, graded as below, or its last strictly feasible iterate
  /// as "feasible"), with SdpResult::iterate to continue from. The phase needs
  /// a strictly feasible start for that (x0, else status "failed").
  bool primal_dual_fallback = true;
  /// kPrimalDual: called with every iterate x whose X(x) is positive definite,
  /// before its Newton system is formed (a pause costs no Schur complement),
  /// and the phase's best certified pair so far (x itself is not yet
  /// certified: a phase continued from x certifies it in its first
  /// iteration); true ends the phase there, as its iteration limit would
  /// (Ipopt's intermediate callback). Empty: never.
  std::function<bool(const Eigen::VectorXd& x, const PrimalDualBestPair& best)> primal_dual_stop;
  /// kPrimalDual: the corrector's centering is sigma = (mu_aff / mu)^e with
  /// e = max(sigma_exponent_floor, 3 min(alpha_p, alpha_d)^2) from the
  /// predictor's steps; 1 is SDPT3's rule. A higher floor centers less after a
  /// short predictor (synth's gamma path uses 1.8; docs/benchmarks.md). In [1, 3].
  double sigma_exponent_floor = 1.0;
  /// >= 0: stop after this many phase-II stages (0: return the strictly
  /// feasible point of phase I, status "not run"); -1: no limit. The result's
  /// next_mu is where the path would go on.
  int max_stages = -1;
  /// MUMPS's own scaling of the Newton matrix (ICNTL(8), recomputed at every
  /// factorization), on top of the Jacobi scaling of the variables. Off saves
  /// time where the problem is well scaled (synth's LMIs in path coordinates)
  /// and costs accuracy where it is not (SDPLIB's control2).
  bool mumps_scaling = true;
  int max_iterations = 500;      ///< total Newton iterations over all stages
  int max_stage_iterations = 80; ///< Newton iterations in one centering problem
  double time_limit_s = 300.0;
  int ipopt_print_level = 0;
  /// Solve refuses (status "failed", nothing allocated) a problem whose
  /// EstimateSolverBytes is above this: 2 GiB, what one solve may take on a
  /// shared 2-core build machine or a laptop.
  double memory_limit_bytes = 2.0 * 1024 * 1024 * 1024;
  bool verbose = false;  ///< one line per iteration or stage on stderr (lmi/sdp_trace.h)

  /// The barrier path's reduction mu <- MuFactor() * mu per stage (the algorithm's).
  double MuFactor() const { return algorithm == SdpAlgorithm::kBarrierLongStep ? 0.02 : 0.3; }
  /// Whether a barrier stage starts from the tangent predictor.
  bool Predictor() const { return algorithm != SdpAlgorithm::kBarrierLongStep; }
  /// Throws std::invalid_argument("<field>: <reason>").
  void Validate() const;
};

}  // namespace hinfdob::lmi
