#include "lmi/sdp_solver.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "lmi/barrier_oracle.h"
#include "lmi/barrier_path.h"
#include "lmi/ipopt_stage.h"
#include "lmi/newton.h"
#include "lmi/phase_one.h"
#include "lmi/primal_dual.h"
#include "lmi/sdp_trace.h"

namespace hinfdob::lmi {

std::string ToString(SdpStatus s) {
  switch (s) {
    case SdpStatus::kNotRun: return "not run";
    case SdpStatus::kOptimal: return "optimal";
    case SdpStatus::kInaccurate: return "inaccurate";
    case SdpStatus::kFeasible: return "feasible";
    case SdpStatus::kInfeasible: return "infeasible";
    case SdpStatus::kUnbounded: return "unbounded";
    case SdpStatus::kFailed: return "failed";
  }
  return "?";
}

std::string ToString(SdpAlgorithm a) {
  switch (a) {
    case SdpAlgorithm::kPrimalDual: return "primal-dual";
    case SdpAlgorithm::kBarrierPredictor: return "barrier-predictor";
    case SdpAlgorithm::kBarrierLongStep: return "barrier-long-step";
  }
  return "?";
}

void SdpSolverOptions::Validate() const {
  auto bad = [](const char* k, const char* why) { throw std::invalid_argument(std::string(k) + ": " + why); };
  if (!(gap_tol > 0 && gap_tol < 1)) bad("gap_tol", "must be in (0, 1)");
  if (!(dimacs_tol > 0 && dimacs_tol < 1)) bad("dimacs_tol", "must be in (0, 1)");
  if (!(inaccurate_gap_tol >= gap_tol && inaccurate_gap_tol < 1)) bad("inaccurate_gap_tol", "must be in [gap_tol, 1)");
  if (algorithm != SdpAlgorithm::kPrimalDual && algorithm != SdpAlgorithm::kBarrierPredictor &&
      algorithm != SdpAlgorithm::kBarrierLongStep)
    bad("algorithm", "not an SdpAlgorithm");
  if (!(centering_delta > 0 && centering_delta < 1)) bad("centering_delta", "must be in (0, 1)");
  if (!(divergence_bound > 1)) bad("divergence_bound", "must be > 1");
  if (!(variable_bound > 1 && (variable_bound < divergence_bound || variable_bound == kNoVariableBound)))
    bad("variable_bound", "must be in (1, divergence_bound) or kNoVariableBound");
  if (max_iterations < 1) bad("max_iterations", "must be >= 1");
  if (max_stage_iterations < 1) bad("max_stage_iterations", "must be >= 1");
  if (!(time_limit_s > 0)) bad("time_limit_s", "must be > 0");
  if (!(initial_mu >= 0 && std::isfinite(initial_mu))) bad("initial_mu", "must be >= 0 and finite");
  if (max_stages < -1) bad("max_stages", "must be >= -1");
  if (!(memory_limit_bytes > 0)) bad("memory_limit_bytes", "must be > 0");
  if (!(sigma_exponent_floor >= 1 && sigma_exponent_floor <= 3)) bad("sigma_exponent_floor", "must be in [1, 3]");
}

SdpResult SdpSolver::Solve(const SdpProblem& problem, const SdpSolverOptions& options,
                           const Eigen::VectorXd& x0) const {
  SdpIterate start;
  start.x = x0;
  return Solve(problem, options, start);
}

SdpResult SdpSolver::Solve(const SdpProblem& problem, const SdpSolverOptions& options, const SdpIterate& start) const {
  const Eigen::VectorXd& x0 = start.x;
  options.Validate();
  const double need = EstimateSolverBytes(problem);
  if (need > options.memory_limit_bytes) {
    SdpResult r;
    r.status = SdpStatus::kFailed;
    r.message = "problem too large: its dense storage needs about " + FormatBytes(need) + " (m = " +
                std::to_string(problem.num_vars()) + "), above the memory limit of " +
                FormatBytes(options.memory_limit_bytes);
    return r;
  }
  SdpProblem p = problem;
  p.Validate();
  if (x0.size() != 0 && x0.size() != p.num_vars())
    throw std::invalid_argument("SdpSolver::Solve: x0 has " + std::to_string(x0.size()) + " entries, m = " +
                                std::to_string(p.num_vars()));
  if (start.X.empty() != start.Z.empty())
    throw std::invalid_argument("SdpSolver::Solve: the start has one of X and Z (both or neither)");
  if (!start.Z.empty() && x0.size() != p.num_vars())
    throw std::invalid_argument("SdpSolver::Solve: the start has X and Z but no x");
  for (const BlockMatrix* A : {&start.X, &start.Z}) {
    if (A->empty()) continue;
    const char* name = A == &start.X ? "X" : "Z";
    if (static_cast<int>(A->size()) != p.num_blocks())
      throw std::invalid_argument(std::string("SdpSolver::Solve: the start's ") + name + " has " +
                                  std::to_string(A->size()) + " blocks, the problem " + std::to_string(p.num_blocks()));
    for (int b = 0; b < p.num_blocks(); ++b) {
      const int d = p.BlockDim(b);
      const auto& a = (*A)[b];
      if (!(a.rows() == d && a.cols() == (p.IsDiagonal(b) ? 1 : d)))
        throw std::invalid_argument(std::string("SdpSolver::Solve: the start's ") + name + " block " +
                                    std::to_string(b) + " does not have the block's size");
    }
  }
  return DoSolve(p, options, start);
}

using internal::Clock;

SdpResult IpoptSdpSolver::DoSolve(const SdpProblem& orig, const SdpSolverOptions& opt,
                                  const SdpIterate& from) const {
  const auto start = Clock::now();
  const Eigen::VectorXd& x0 = from.x;
  SdpResult r;
  const int m = orig.num_vars();
  const int nb0 = orig.num_blocks();
  const SdpProblem p = opt.variable_bound == kNoVariableBound ? orig : internal::WithBox(orig, opt.variable_bound);
  const int ntot = p.TotalDim();
  internal::PathRunner runner(opt, start);
  const internal::SdpTrace trace(opt.verbose);
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  char buf[512];

  Eigen::VectorXd x = x0.size() == m ? x0 : Eigen::VectorXd::Zero(m);
  internal::BarrierOracle oracle(p);

  // ---- The primal-dual phase: infeasible-start Nesterov-Todd steps from
  // CSDP's point, or from x0 with the most central dual when x0 is strictly
  // feasible. A certified pair within tolerance is the answer. Otherwise
  // phase I and the barrier path below start afresh (they certify
  // infeasibility and unboundedness, and reach what ill-conditioned problems
  // allow), and the better of the two pairs is reported. Feasibility problems
  // (c = 0) want the analytic center, and callers continuing a path
  // (max_stages, initial_mu) want the barrier path's stages: both skip it.
  // Without the fallback the phase's own result is the answer.
  const bool try_primal_dual = opt.algorithm == SdpAlgorithm::kPrimalDual && !p.c.isZero() && opt.max_stages < 0 && opt.initial_mu == 0.0;
  const bool pd_only = try_primal_dual && !opt.primal_dual_fallback;
  internal::PrimalDualOutcome pd;
  if (try_primal_dual) {
    internal::PrimalDualStart start = internal::CsdpStart(p, nb0);
    if (!from.Z.empty()) {
      // The caller's iterate on its blocks; the box block at X(x), where the
      // box is feasible, and the same complementarity: Z = mu X^-1 with
      // mu = X . Z / n over the caller's blocks.
      const double mu = Inner(orig, from.X, from.Z) / orig.TotalDim();
      const BlockMatrix Xx = EvaluateSlack(p, x0);
      start.x = x0;
      start.X = from.X;
      start.Z = from.Z;
      for (int b = nb0; b < p.num_blocks(); ++b) {
        start.X.push_back(Xx[b]);
        start.Z.push_back(p.IsDiagonal(b) ? Eigen::MatrixXd(mu * Xx[b].cwiseInverse())
                                          : Eigen::MatrixXd(mu * Xx[b].inverse()));
      }
    } else if (x0.size() == m && oracle.Evaluate(x0)) {
      const double mu0 = internal::InitialMu(p.c, oracle, ntot);
      start.x = x0;
      start.X = oracle.X();
      start.Z = oracle.W();
      for (auto& z : start.Z) z *= mu0;
    }
    internal::PrimalDualSettings ps;
    ps.gap_tol = opt.gap_tol;
    ps.dimacs_tol = opt.dimacs_tol;
    ps.max_iterations = opt.max_iterations;
    ps.sigma_exponent_floor = opt.sigma_exponent_floor;
    ps.remaining = [&] { return runner.Remaining(); };
    ps.trace = &trace;
    ps.stop_at = opt.primal_dual_stop;
    pd = internal::RunPrimalDual(oracle, orig, start, ps);
    r.iterations += pd.iterations;
    r.primal_dual_iterations = pd.iterations;
    r.primal_dual_paused = pd.paused;
    if (!pd.converged) trace.PrimalDualStopped(pd.stop);
    if (pd.final_x.size()) {
      r.iterate.x = pd.final_x;
      r.iterate.X.assign(pd.final_X.begin(), pd.final_X.begin() + nb0);
      r.iterate.Z.assign(pd.final_Z.begin(), pd.final_Z.begin() + nb0);
    }
    if (pd_only) r.stage_x = pd.feasible_x;
    if (pd.converged) {
      x = pd.best_x;
    } else if (pd_only && (pd.has_pair || pd.last_x.size())) {
      x = pd.has_pair ? pd.best_x : pd.last_x;
      if (pd.lowest_x.size()) r.x_lowest = pd.lowest_x;
    } else if ((r.iterations >= opt.max_iterations || runner.Remaining() <= 0) && pd.lowest_x.size()) {
      // The budget went to this phase: report what it has (its pair, or its
      // best strictly feasible point), not phase I's failure to start.
      x = pd.has_pair ? pd.best_x : pd.lowest_x;
      r.x_lowest = pd.lowest_x;
    }
  }

  if (pd_only && !pd.converged && !pd.has_pair && pd.last_x.size() == 0) {
    r.time_s = elapsed();
    r.reason = pd.stop;
    r.status = SdpStatus::kFailed;
    r.message = "failed: the primal-dual phase reached no strictly feasible point (" + pd.stop + ")";
    return r;
  }

  // ---- Phase I: a strictly feasible start.
  if (!oracle.Evaluate(x)) {
    const internal::PhaseOneOutcome p1 =
        internal::RunPhaseOne(orig, p, x, runner, opt, opt.max_iterations - r.iterations);
    r.iterations += p1.iterations;
    r.phase1_iterations += p1.iterations;
    bool found = p1.found;
    if (found) x = p1.x;
    // Phase I did not start the path, but the primal-dual phase had a strictly
    // feasible point: the path starts there (a feasible point is never dropped).
    if ((!found || !oracle.Evaluate(x)) && !p1.certified_infeasible && pd.lowest_x.size() &&
        oracle.Evaluate(pd.lowest_x)) {
      x = pd.lowest_x;
      found = true;
    }
    if (!found || !oracle.Evaluate(x)) {
      r.time_s = elapsed();
      if (p1.certified_infeasible) {
        r.status = SdpStatus::kInfeasible;
        r.infeasibility_certificate = p1.certificate;
        const Eigen::VectorXd res = ApplyAdjoint(orig, p1.certificate);
        std::snprintf(buf, sizeof buf,
                      "infeasible: Farkas certificate Y (trace 1, |F_i.Y| <= %.2g) with F_0.Y = %.3g > 0",
                      res.size() ? res.cwiseAbs().maxCoeff() : 0.0, p1.certificate_bound);
      } else if (p1.box_limited) {
        r.status = SdpStatus::kFailed;
        std::snprintf(buf, sizeof buf, "no feasible point with |x_i| <= %.3g (variable_bound)",
                      opt.variable_bound);
      } else {
        r.status = SdpStatus::kFailed;
        std::snprintf(buf, sizeof buf, "no strictly feasible point found (phase I: t = %.3g after %d iterations)",
                      p1.last_t, r.phase1_iterations);
      }
      r.message = buf;
      return r;
    }
  }

  // A result with a primal point and no certified pair.
  auto primal_only = [&](SdpStatus status, const std::string& message) {
    r.time_s = elapsed();
    r.status = status;
    r.x = x;
    r.X = EvaluateSlack(orig, x);
    r.primal_objective = orig.c.dot(x);
    r.gap = std::numeric_limits<double>::infinity();
    r.message = message;
    return r;
  };

  if (pd_only && !pd.converged && !pd.has_pair) {
    // The phase's last strictly feasible iterate (x, phase I skipped).
    std::snprintf(buf, sizeof buf, "feasible: objective %.10g after %d primal-dual iterations, no certified pair (",
                  orig.c.dot(x), r.primal_dual_iterations);
    r.reason = pd.stop;
    return primal_only(SdpStatus::kFeasible, buf + pd.stop + ")");
  }

  // ---- Phase II: the central path.
  // Its first mu costs a Hessian: only where the path runs or a caller continues it.
  const bool run_path = !pd.converged && !pd_only;
  if (run_path || opt.max_stages == 0) r.next_mu = opt.initial_mu > 0 ? opt.initial_mu : internal::InitialMu(p.c, oracle, ntot);
  if (opt.max_stages == 0)
    return primal_only(SdpStatus::kNotRun, "stopped before phase II (max_stages = 0): a strictly feasible point");
  internal::PathOutcome path;
  if (run_path) path = internal::RunBarrierPath(orig, p, oracle, runner, opt, trace, x, r.next_mu, r);
  if (pd_only && !pd.converged) path.stop_reason = pd.stop;
  if (path.stop_reason.empty() && r.iterations >= opt.max_iterations) path.stop_reason = "iteration limit";
  // The phase's pair replaces the path's where it is better, unless it is no
  // answer at all (above inaccurate_gap_tol) and the path has certified one:
  // then the path's x says more (an unbounded problem's path runs to the box).
  if (pd.has_pair && pd.best_merit < path.best_gap && (pd.best_merit <= opt.inaccurate_gap_tol || !path.certified)) {
    path.best_gap = pd.best_merit;
    path.bestZ = pd.best_Z;
    path.bestx = pd.best_x;
    path.certified = true;
    if (r.x_lowest.size() == 0 || p.c.dot(path.bestx) < p.c.dot(r.x_lowest)) r.x_lowest = path.bestx;
  }
  if (!path.certified) {
    // The lowest strictly feasible iterate (the phase I point when no stage centered).
    if (r.x_lowest.size()) x = r.x_lowest;
    if (!oracle.Evaluate(x))
      return primal_only(SdpStatus::kFailed, "no strictly feasible point kept (the path left the cone)");
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  "feasible: a strictly feasible point with objective %.10g, no path.certified dual (Newton decrement "
                  "never below 1)%s%s",
                  orig.c.dot(x), path.stop_reason.empty() ? "" : ": ", path.stop_reason.c_str());
    r.reason = path.stop_reason.empty() ? "no centered point reached" : path.stop_reason;
    return primal_only(SdpStatus::kFeasible, msg);
  }
  r.time_s = elapsed();
  // Back to the original problem: drop the box block.
  r.x = path.bestx;
  r.X = EvaluateSlack(orig, path.bestx);
  r.Z.assign(path.bestZ.begin(), path.bestZ.begin() + nb0);
  r.primal_objective = orig.c.dot(path.bestx);
  r.dual_objective = InnerWithF(orig, 0, r.Z);
  r.has_pair = true;
  r.gap = path.best_gap;
  r.dimacs = DimacsErrors(orig, path.bestx, r.X, r.Z);
  double worst = 0.0;
  for (double e : r.dimacs) worst = std::max(worst, std::abs(e));
  const double xmax = path.bestx.size() ? path.bestx.cwiseAbs().maxCoeff() : 0.0;
  const bool box_active = xmax > 0.1 * opt.variable_bound;
  if (box_active && p.c.dot(path.bestx) < -1e-3 * opt.variable_bound) {
    r.status = SdpStatus::kUnbounded;
    r.direction = path.bestx / path.bestx.norm();
    std::snprintf(buf, sizeof buf, "unbounded: the objective decreases to %.3g at the variable bound |x_i| = %.3g",
                  r.primal_objective, xmax);
    r.message = buf;
    return r;
  }
  if (path.centered_feasible) {
    // The dual pair of a feasibility problem certifies nothing asked for; what
    // is asked (a strictly feasible, centered x) holds.
    r.status = SdpStatus::kOptimal;
    std::snprintf(buf, sizeof buf,
                  "optimal: analytic center (no objective), Newton decrement %.3g, %d stages, %d Newton iterations",
                  path.centered_delta, r.stages, r.iterations);
    r.message = buf;
    return r;
  }
  if (worst <= opt.dimacs_tol) {
    r.status = SdpStatus::kOptimal;
  } else if (path.best_gap <= opt.inaccurate_gap_tol && worst <= opt.inaccurate_gap_tol) {
    r.status = SdpStatus::kInaccurate;
  } else {
    r.status = SdpStatus::kFeasible;  // x is strictly feasible: an upper bound with a (loose) certificate
  }
  if (path.stopped_on_objective)
    path.stop_reason = "stopped: the objective fell by less than objective_stall_tol in a stage";
  if (box_active) path.stop_reason = "variable bound active: the optimal face looks unbounded" +
                                (path.stop_reason.empty() ? std::string() : "; " + path.stop_reason);
  if (r.status != SdpStatus::kOptimal) r.reason = path.stop_reason.empty() ? "the accuracy did not improve further" : path.stop_reason;
  std::snprintf(buf, sizeof buf, "%s: objective %.10g, relative gap %.3g, max DIMACS error %.3g, %d stages, %d Newton iterations",
                ToString(r.status).c_str(), r.primal_objective, path.best_gap, worst, r.stages, r.iterations);
  if (try_primal_dual)
    std::snprintf(buf + std::strlen(buf), sizeof buf - std::strlen(buf), " (%d primal-dual)", r.primal_dual_iterations);
  r.message = buf;
  if (!r.reason.empty()) r.message += " (" + r.reason + ")";
  if (r.status != SdpStatus::kOptimal && try_primal_dual && !pd.converged)
    r.message += "; the primal-dual phase stopped after " + std::to_string(r.primal_dual_iterations) +
                 " iterations: " + pd.stop;
  if (r.reason.empty() && box_active) r.message += " (|x| near the variable bound: the optimal face may be unbounded)";
  return r;
}

}  // namespace hinfdob::lmi
