// Internal: the primal-dual phase of IpoptSdpSolver, an infeasible-start
// Nesterov-Todd predictor-corrector (Mehrotra).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lmi/barrier_oracle.h"
#include "lmi/sdp_options.h"
#include "lmi/sdp_problem.h"
#include "lmi/sdp_trace.h"

namespace hinfdob::lmi::internal {

/// max(|relative gap|, relative dual residual) of (x, Z) for problem p, where Z
/// may carry extra trailing blocks (the solver's box) that p does not have.
double Merit(const SdpProblem& p, const Eigen::VectorXd& x, const BlockMatrix& Zfull);

struct PrimalDualSettings {
  double gap_tol = 1e-8;     ///< stop when a certified pair's Merit is at most this
  /// A phase that stops short of gap_tol still counts as converged when its
  /// best pair's DIMACS errors are all at most this (what "optimal" requires).
  double dimacs_tol = 1e-7;
  int max_iterations = 100;  ///< Newton iterations (one Schur complement each)
  double sigma_exponent_floor = 1.0;  ///< SdpSolverOptions::sigma_exponent_floor
  /// Seconds left for this phase (the solve's time limit minus what is spent).
  std::function<double()> remaining;
  const SdpTrace* trace = nullptr;  ///< verbose lines (none when null)
  /// Called with every iterate x whose X(x) is positive definite, before its
  /// Newton system is formed, and the best certified pair so far (gap: its
  /// merit; x itself is not yet certified); true ends the phase there (stop
  /// "stopped by the caller").
  std::function<bool(const Eigen::VectorXd& x, const PrimalDualBestPair& best)> stop_at;
};

struct PrimalDualOutcome {
  bool converged = false;   ///< best_merit <= gap_tol, or stopped with a pair within dimacs_tol
  bool has_pair = false;    ///< best_x / best_Z are a certified pair
  Eigen::VectorXd best_x;   ///< strictly feasible
  BlockMatrix best_Z;       ///< positive definite with F_i . Z = c_i (projected)
  double best_merit = 0.0;  ///< max(Merit(orig, best_x, best_Z), DIMACS err6 on orig)
  Eigen::VectorXd last_x;   ///< the last iterate with X(x) positive definite (empty if none)
  /// The last iterate (x, X, Z) the phase evaluated, feasible or not.
  Eigen::VectorXd final_x;
  BlockMatrix final_X, final_Z;
  Eigen::VectorXd lowest_x; ///< the one of those with the smallest objective
  std::vector<Eigen::VectorXd> feasible_x;  ///< every iterate with X(x) positive definite, in order
  double last_mu = 0.0;     ///< X . Z / n at the last iterate
  int iterations = 0;
  std::string stop;         ///< why it stopped short of gap_tol (empty when converged)
  bool paused = false;      ///< stopped by settings.stop_at
};

/// A start (x, X, Z) for RunPrimalDual: X and Z positive definite; X need
/// not equal X(x) (the primal residual X(x) - X is removed by the steps).
struct PrimalDualStart {
  Eigen::VectorXd x;
  BlockMatrix X, Z;
};

/// CSDP's scaled identities (x = 0), with the solver's box block (index
/// box_block, -1 for none) started at X(0).
PrimalDualStart CsdpStart(const SdpProblem& p, int box_block);

/// Whether every block of A is positive definite (a Cholesky factor exists).
bool PositiveDefinite(const SdpProblem& p, const BlockMatrix& A);

/// Infeasible-start Nesterov-Todd steps with Mehrotra's corrector on
///   X(x) = sum x_i F_i - F_0 = X,  F_i . Z = c_i,  X Z = sigma mu I,
/// for p = oracle.problem() (the Schur complement M_ij = tr(V F_i V F_j) is the
/// oracle's assembly with the scaling V, V X V = Z; each dual step is corrected
/// once along V dX(w) V so that A(dZ) = r_d holds to what M resolves). Wherever
/// X(x) itself is positive definite, the dual residual is removed along
/// V dX(u) V (M u = the residual) and the pair, if Z stays positive definite,
/// is certified.
/// orig is p without the solver's box block (the merit is measured on it).
PrimalDualOutcome RunPrimalDual(const BarrierOracle& oracle, const SdpProblem& orig, const PrimalDualStart& start,
                                const PrimalDualSettings& s);

}  // namespace hinfdob::lmi::internal
