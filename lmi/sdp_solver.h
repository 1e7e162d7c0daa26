// SDP solvers: a small interface, and the Ipopt-based barrier-path solver.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lmi/sdp_problem.h"

namespace hinfdob::lmi {

/// What a solve ends with (docs/design/sdp_solver.md, "Statuses"):
///  - kOptimal: a certified primal-dual pair, every DIMACS error <= dimacs_tol;
///  - kInaccurate: a certified pair (x strictly feasible, Z positive definite
///    with F_i . Z = c_i) whose gap and DIMACS errors are at most
///    inaccurate_gap_tol: the objective is right to about that, as for
///    Clarabel's AlmostSolved; the message gives the reason it stopped short;
///  - kFeasible: a strictly feasible x and its objective, with no certified
///    pair that close (the best gap, if any pair, in the message): an upper
///    bound on the optimum, not an optimum;
///  - kInfeasible / kUnbounded: with a certificate (Farkas matrix, direction);
///  - kFailed: no strictly feasible point to report;
///  - kNotRun: stopped before phase II on request (max_stages = 0).
enum class SdpStatus { kNotRun, kOptimal, kInaccurate, kFeasible, kInfeasible, kUnbounded, kFailed };
/// "not run", "optimal", "inaccurate", "feasible", "infeasible", "unbounded", "failed".
std::string ToString(SdpStatus s);

struct SdpSolverOptions {
  /// Target relative duality gap (DIMACS err5) of a certified primal-dual pair.
  double gap_tol = 1e-8;
  /// Reported as "optimal" when every DIMACS error is at most this; a certified
  /// pair above it but with gap below inaccurate_gap_tol is "inaccurate".
  double dimacs_tol = 1e-7;
  double inaccurate_gap_tol = 1e-4;
  /// Predictor-corrector: each stage starts from the previous center moved
  /// along the central path's tangent to the new mu (PredictAlongPath), and
  /// Ipopt's centering is the corrector: the predicted point is near the new
  /// center, so a stage needs few Newton steps where the long-step path (no
  /// predictor, mu_factor 0.02) starts from the old center (docs/benchmarks.md,
  /// "The SDP path").
  bool predictor = true;
  /// Primal-dual phase first: infeasible-start Nesterov-Todd steps with
  /// Mehrotra's corrector (RunPrimalDual in lmi/primal_dual.h), one Schur
  /// complement per iteration; where they stop short of a pair within
  /// gap_tol or dimacs_tol, phase I and the barrier path below run afresh and
  /// the better pair is reported (docs/design/sdp_solver.md, "The primal-dual
  /// phase"). Not used for c = 0 or with initial_mu / max_stages set.
  bool primal_dual = true;
  /// Barrier reduction mu <- mu_factor * mu per stage. 0.3 with the predictor;
  /// the long-step path wants 0.02 (0.1 leaves SDPLIB's control2 and hinf1
  /// above DIMACS 1e-7). synth uses the long-step path (SolverOptions).
  double mu_factor = 0.3;
  /// A stage is centered when the Newton decrement delta = sqrt(g^T H^-1 g) is
  /// below this; delta < 1 makes the Newton-corrected dual matrix positive definite.
  double centering_delta = 0.5;
  /// |x|_inf beyond which iterates count as diverging (unboundedness test).
  double divergence_bound = 1e12;
  /// The solver adds |x_i| <= variable_bound (see WithBox in sdp_solver.cpp);
  /// results with some |x_i| above a tenth of it are flagged.
  double variable_bound = 1e6;
  /// > 0: stop the path when a stage lowers the objective by less than this,
  /// relative to 1 + |c^T x| (for callers that need the primal value only to
  /// that accuracy; the result's status still reflects the best certified pair).
  double objective_stall_tol = 0.0;
  /// > 0: phase II's first barrier parameter (continuing a path from a center
  /// of an equivalent problem, e.g. after a change of coordinates); 0: the most
  /// central mu for the start point (InitialMu).
  double initial_mu = 0.0;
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
  bool verbose = false;  ///< one line per barrier stage on stderr
  /// Throws std::invalid_argument("<field>: <reason>").
  void Validate() const;
};

struct SdpResult {
  SdpStatus status = SdpStatus::kNotRun;
  std::string message;           ///< what happened, with numbers
  Eigen::VectorXd x;             ///< primal variables
  BlockMatrix X;                 ///< primal slack sum x_i F_i - F_0 (PSD)
  BlockMatrix Z;                 ///< dual matrix Y (F_i . Z = c_i, PSD)
  double primal_objective = 0.0; ///< c^T x
  double dual_objective = 0.0;   ///< F_0 . Z: a certified lower bound when Z is dual feasible
  bool has_pair = false;         ///< Z is a certified dual (optimal, inaccurate, some feasible)
  /// The pair's relative gap (c'x - F_0.Z) / (1 + |c'x| + |F_0.Z|), worsened by
  /// its relative dual residual where that is larger; infinity without a pair.
  double gap = 0.0;
  /// Why the path stopped where it did (empty when optimal): "variable bound
  /// active: the optimal face looks unbounded", "iteration limit", ...
  std::string reason;
  std::vector<double> dimacs;    ///< six DIMACS errors (see DimacsErrors)
  int iterations = 0;            ///< Newton iterations: primal-dual, phase I and barrier (Ipopt) ones
  int phase1_iterations = 0;
  int primal_dual_iterations = 0;  ///< of iterations, those of the primal-dual phase
  int stages = 0;
  double time_s = 0.0;
  /// The barrier parameter the next stage would center at (see max_stages).
  double next_mu = 0.0;
  /// Phase II's centered iterates, one per stage (strictly feasible, each the
  /// barrier minimizer for its mu to the stage's Newton decrement), and the
  /// strictly feasible iterate with the smallest objective seen (which can be
  /// below x when the path stalls after its best certified pair).
  std::vector<Eigen::VectorXd> stage_x;
  Eigen::VectorXd x_lowest;
  /// Infeasible: Z with F_i . Z = 0, trace(Z) = 1, F_0 . Z > 0 (Farkas certificate).
  /// Unbounded: a direction d with c^T d < 0 and sum d_i F_i PSD in `direction`.
  BlockMatrix infeasibility_certificate;
  Eigen::VectorXd direction;
};

/// An upper estimate of the bytes IpoptSdpSolver allocates for p: the dense
/// Newton matrix of the m variables in its copies (ours, the scaled one, the
/// Cholesky and LDL^T factors, Ipopt's triplets and MUMPS's factor), ten dense
/// copies of each block (slack, inverse, step, dual and work matrices) and the
/// sparse entries. Exact for no input; it is what decides before any
/// allocation whether a problem is refused (docs/design/sdp_solver.md).
double EstimateSolverBytes(const SdpProblem& p);
/// The same for a problem known by its shape only: m variables, the block
/// sizes (SDPA's sign convention) and the number of sparse entries.
double EstimateSolverBytes(double m, const std::vector<int>& block_sizes, double entries);
/// "1.3 GiB", "96.5 MiB": for messages.
std::string FormatBytes(double bytes);

/// The interface another backend could implement (Drake's solver_base idea).
class SdpSolver {
 public:
  virtual ~SdpSolver() = default;
  /// Validates the problem and options, then solves.
  /// x0 (optional, size m): a starting point; if strictly feasible phase I is
  /// skipped, otherwise phase I starts from it.
  SdpResult Solve(const SdpProblem& problem, const SdpSolverOptions& options = {},
                  const Eigen::VectorXd& x0 = Eigen::VectorXd()) const;
  virtual std::string name() const = 0;

 protected:
  virtual SdpResult DoSolve(const SdpProblem& problem, const SdpSolverOptions& options,
                            const Eigen::VectorXd& x0) const = 0;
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
                    const Eigen::VectorXd& x0) const override;
};

}  // namespace hinfdob::lmi
