#include "lmi/barrier_path.h"

#include <cmath>

#include "lmi/newton.h"
#include "lmi/primal_dual.h"

namespace hinfdob::lmi::internal {

namespace {
// Newton decrement of the final polishing centering.
constexpr double kPolishDelta = 1e-3;
// Stages without a better certified pair after which the path stops: below
// mu ~ 1e-10 the dual residual of ill-conditioned problems stops improving.
constexpr int kStallStages = 3;
// See objective_stall_tol: the predicted gap n mu may exceed the stall
// tolerance by this factor (the stage that still gains has n mu about 5x its
// gain; the ones after it gain orders of magnitude less; docs/benchmarks.md).
constexpr double kStallGapFactor = 10.0;
// Damped Newton iterations an analytic centering gets before Ipopt takes over
// (the conditioning solves center in 8-12).
constexpr int kNewtonCenteringIterations = 50;
}  // namespace

PathOutcome RunBarrierPath(const SdpProblem& orig, const SdpProblem& p, BarrierOracle& oracle, PathRunner& runner,
                           const SdpSolverOptions& opt, const SdpTrace& trace, Eigen::VectorXd& x, double mu,
                           SdpResult& r) {
  PathOutcome out;
  const int ntot = p.TotalDim();
  // No objective (c = 0): a feasibility problem whose answer is the analytic
  // center. mu does not change the centering problem then, so the first
  // centered stage is the answer: later stages would re-center the same
  // function at ever smaller mu.
  const bool feasibility = p.c.isZero();
  int stalled = 0;
  // A centering at mu. The analytic center (c = 0) is the minimizer of the
  // same barrier whichever method finds it: damped Newton costs one Cholesky
  // of H per iteration instead of Ipopt's factorization and line search, and
  // Ipopt takes over where it does not center in kNewtonCenteringIterations.
  auto center = [&](const Eigen::VectorXd& from, double delta) {
    if (feasibility) {
      const NewtonCentering nc = CenterByNewton(oracle, p.c, mu, from, delta,
                                                std::min(kNewtonCenteringIterations, opt.max_iterations - r.iterations),
                                                opt.divergence_bound);
      if (nc.centered) {
        StageOutcome so;
        so.x = nc.x;
        so.iterations = nc.iterations;
        return so;
      }
      StageOutcome so = runner.Center(oracle, p.c, mu, from, delta);
      so.iterations += nc.iterations;
      return so;
    }
    return runner.Center(oracle, p.c, mu, from, delta);
  };
  // The current center, centered once more to kPolishDelta at the current mu,
  // and its Newton quantities (ok: the polished point is strictly feasible).
  struct Polished {
    bool ok = false;
    Eigen::VectorXd x;
    NewtonInfo newton;
  };
  auto polish = [&]() {
    Polished pol;
    const StageOutcome po = center(x, kPolishDelta);
    r.iterations += po.iterations;
    pol.x = po.x;
    pol.ok = oracle.Evaluate(po.x);
    if (pol.ok) pol.newton = Newton(oracle, p.c, mu);
    return pol;
  };
  for (int stage = 0; r.iterations < opt.max_iterations; ++stage) {
    r.stages = stage + 1;
    const StageOutcome so = center(x, opt.centering_delta);
    r.iterations += so.iterations;
    x = so.x;
    if (!oracle.Evaluate(x)) break;
    r.stage_x.push_back(x);
    const double obj_before = r.x_lowest.size() ? p.c.dot(r.x_lowest) : std::numeric_limits<double>::infinity();
    if (r.x_lowest.size() == 0 || p.c.dot(x) < obj_before) r.x_lowest = x;
    // A stage that gains less than objective_stall_tol counts as the end of the
    // path only where the path itself says little is left: at a centered point
    // the gap is ~ n mu, so n mu must be within kStallGapFactor of the
    // tolerance (a stage that failed to move early on is not convergence).
    const double stall_scale = opt.objective_stall_tol * (1.0 + std::abs(obj_before));
    const bool objective_stalled = opt.objective_stall_tol > 0 && !p.c.isZero() && std::isfinite(obj_before) &&
                                   obj_before - p.c.dot(r.x_lowest) < stall_scale &&
                                   ntot * mu < kStallGapFactor * stall_scale;
    const NewtonInfo ni = Newton(oracle, p.c, mu);
    if (ni.ok && ni.delta < 1.0) {
      BlockMatrix Z = CorrectedDual(p, oracle, ni.dx, mu);
      const double pobj = p.c.dot(x), dobj = InnerWithF(p, 0, Z);
      const double gap = (pobj - dobj) / (1.0 + std::abs(pobj) + std::abs(dobj));
      if (trace.on()) {
        // H is symmetric: its eigenvalues, far cheaper than a Jacobi SVD.
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(oracle.Hessian(), Eigen::EigenvaluesOnly)
                                       .eigenvalues()
                                       .cwiseAbs();
        trace.Stage(stage, so.iterations, pobj, mu, ni.delta, gap, (ApplyAdjoint(p, Z) - p.c).norm(),
                    ev.maxCoeff() / ev.minCoeff(), x.cwiseAbs().maxCoeff(), MinEigenvalue(p, Z));
      }
      // Merit of a pair: the worse of |relative gap| and the relative dual
      // residual (rounding in Z shows as a residual and a negative gap).
      // Measured on the original problem (without the box block), as reported.
      const double merit = internal::Merit(orig, x, Z);
      if (feasibility) {
        out.best_gap = merit;
        out.bestZ = Z;
        out.bestx = x;
        out.certified = out.centered_feasible = true;
        out.centered_delta = ni.delta;
        // Center tightly once (the point is what the caller wants; delta < 1/2
        // can leave it far along flat directions of an ill-conditioned barrier),
        // unless the stage already centered that tightly.
        const Polished po = ni.delta > kPolishDelta ? polish() : Polished{};
        if (po.ok) {
          out.bestx = po.x;
          if (po.newton.ok) {
            out.centered_delta = po.newton.delta;
            if (po.newton.delta < 1.0) out.bestZ = CorrectedDual(p, oracle, po.newton.dx, mu);
          }
        }
        break;
      }
      if (merit < out.best_gap) {
        out.best_gap = merit;
        out.bestZ = Z;
        out.bestx = x;
        out.certified = true;
        stalled = 0;
      } else if (++stalled >= kStallStages) {
        // the residual floor of this problem's conditioning is reached
        out.stop_reason = "no better pair in " + std::to_string(kStallStages) + " stages (the conditioning's residual floor)";
        break;
      }
      if (merit <= opt.gap_tol) {
        // Polish: center tightly at this mu; a smaller Newton step leaves less
        // rounding in Z (its dual residual is what limits DIMACS err1 here).
        const Polished po = polish();
        if (po.ok && po.newton.ok && po.newton.delta < 1.0) {
          BlockMatrix Zp = CorrectedDual(p, oracle, po.newton.dx, mu);
          const double pm = internal::Merit(orig, po.x, Zp);
          if (pm < out.best_gap) {
            out.bestZ = Zp;
            out.bestx = po.x;
            out.best_gap = pm;
          }
        }
        break;
      }
      // next mu from the measured gap (at the center gap = mu * n)
      // (a rounding-polluted pair can show pobj <= dobj: then just reduce mu)
      const double measured = (pobj - dobj) / ntot;
      const double mu_next = (measured > 0 ? std::min(mu, measured) : mu) * opt.MuFactor();
      if (opt.Predictor()) x = PredictAlongPath(oracle, p.c, x, mu, mu_next);
      mu = mu_next;
    } else {
      trace.StageNotCentered(stage, so.iterations, p.c.dot(x), mu, ni.ok ? ni.delta : -1.0);
      if (out.certified && ++stalled >= kStallStages) {
        out.stop_reason = "no centered point in " + std::to_string(kStallStages) + " stages";
        break;
      }
      mu *= std::sqrt(opt.MuFactor());  // not centered: reduce gently
    }
    r.next_mu = mu;
    if (opt.max_stages > 0 && r.stages >= opt.max_stages) break;
    if (runner.Remaining() <= 0) {
      out.stop_reason = "time limit";
      break;
    }
    if (objective_stalled && out.certified) {
      out.stopped_on_objective = true;
      break;
    }
  }
  return out;
}

}  // namespace hinfdob::lmi::internal
