// What an SDP solve returns: its status and the certified pair, if any.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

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

/// A point of the primal-dual iteration on the problem's blocks: x, the primal
/// slack X (positive definite; X(x) - X is the primal residual) and the dual Z
/// (positive definite; F_i . Z = c_i is not required). As a start: X and Z
/// both given, or both empty (the solver's start: from x if X(x) is positive
/// definite, else CSDP's).
struct SdpIterate {
  Eigen::VectorXd x;
  BlockMatrix X, Z;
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
  /// The primal-dual phase's last iterate (empty when the phase did not run):
  /// where a caller continues the phase (SdpSolverOptions::primal_dual_fallback
  /// = false), e.g. after a change of coordinates that maps X and Z by each
  /// block's congruence.
  SdpIterate iterate;
  /// The primal-dual phase ended at the caller's primal_dual_stop (a pause, to
  /// be continued from iterate), not by its own rules.
  bool primal_dual_paused = false;
  /// Infeasible: Z with F_i . Z = 0, trace(Z) = 1, F_0 . Z > 0 (Farkas certificate).
  /// Unbounded: a direction d with c^T d < 0 and sum d_i F_i PSD in `direction`.
  BlockMatrix infeasibility_certificate;
  Eigen::VectorXd direction;
};

}  // namespace hinfdob::lmi
