#include "synth/synthesis_internal.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace hinfdob::synth::internal {

GammaBlocks MakeGammaBlocks(lmi::LmiProblem& lmi, std::optional<double> gamma_fixed, int nw, int nz,
                            lmi::Variable* gamma) {
  if (!gamma_fixed) {
    *gamma = lmi.Scalar("gamma");
    return {*gamma * MatrixXd::Identity(nw, nw), *gamma * MatrixXd::Identity(nz, nz)};
  }
  return {Expr(MatrixXd(*gamma_fixed * MatrixXd::Identity(nw, nw))),
          Expr(MatrixXd(*gamma_fixed * MatrixXd::Identity(nz, nz)))};
}

Expr ScaledIdentity(double r, int n) { return Expr(MatrixXd(r * MatrixXd::Identity(n, n))); }

void AddNormBound(lmi::LmiProblem& lmi, const Expr& G, double r, const std::string& name) {
  lmi.AddLmi(lmi::SymBlock({{ScaledIdentity(r, G.rows()), G}, {Expr(), ScaledIdentity(r, G.cols())}}), name);
}


PlantParts Split(const lft::StateSpace& P, const Channels& ch) {
  const int nw = ch.nw, nu = ch.nu, nz = ch.nz, ny = ch.ny;
  PlantParts s;
  s.A = P.A;
  s.B1 = P.B.leftCols(nw);
  s.B2 = P.B.middleCols(nw, nu);
  s.C1 = P.C.topRows(nz);
  s.C2 = P.C.middleRows(nz, ny);
  s.D11 = P.D.block(0, 0, nz, nw);
  s.D12 = P.D.block(0, nw, nz, nu);
  s.D21 = P.D.block(nz, 0, ny, nw);
  s.D22 = P.D.block(nz, nw, ny, nu);
  return s;
}

double Cond(const MatrixXd& m) {
  Eigen::JacobiSVD<MatrixXd> svd(m);
  const auto& s = svd.singularValues();
  return s(s.size() - 1) > 0 ? s(0) / s(s.size() - 1) : std::numeric_limits<double>::infinity();
}

lmi::SdpSolverOptions SolverOptions(const SynthesisOptions& o) {
  lmi::SdpSolverOptions so;
  // The long-step path for the barrier solves (the conditioning solve, the
  // change-of-variables form, the observer gamma path's fallback): its coordinate
  // changes are tuned to these stages, and on the DOB LMIs of high order the
  // predictor saves no Newton steps (docs/benchmarks.md, "The SDP path"). The
  // observer gamma solve sets kPrimalDual itself (ObserverPrimalDualPath).
  so.algorithm = lmi::SdpAlgorithm::kBarrierLongStep;
  so.gap_tol = 0.01 * o.tolerance;
  // On this problem the late stages' Newton systems are numerically broken
  // (cond(H) ~ 1e17..1e19) and gain almost nothing at great cost: stop once a
  // stage gains less than a tenth of the asked accuracy.
  so.objective_stall_tol = 0.1 * o.tolerance;
  // Ipopt iterations per centering stage (kStageIterations: the next stage, at
  // smaller mu, does better than more iterations at one that does not center).
  so.max_stage_iterations = kStageIterations;
  // One line per barrier stage on stderr (docs/design/synthesis.md, "Tracing the SDP solves").
  so.verbose = o.trace;
  so.max_iterations = o.max_iterations;
  so.memory_limit_bytes = o.memory_limit_mib * 1024.0 * 1024.0;
  so.time_limit_s = o.time_limit_s;
  // The LMI variables grow without bound as gamma approaches its infimum
  // (docs/design/problem.md); the bound is far above what a usable DOB needs.
  so.variable_bound = 1e9;
  so.divergence_bound = 1e14;
  return so;
}

std::string Describe(const lmi::SdpResult& r) {
  char buf[512];
  double e = r.dimacs.empty() ? -1.0 : 0.0;
  for (double d : r.dimacs) e = std::max(e, std::abs(d));  // err5/err6 can be negative
  std::snprintf(buf, sizeof buf, "SDP %s (%s; max DIMACS error %.2g, %d iterations)", lmi::ToString(r.status).c_str(),
                r.message.c_str(), e, r.iterations);
  return buf;
}

// A strictly feasible primal point (the LMIs hold with margin) is usable whatever
// the dual side reached; infeasible, unbounded and point-less outcomes are not.
bool PrimalUsable(const lmi::SdpProblem& p, const lmi::SdpResult& r) {
  if (r.status == lmi::SdpStatus::kInfeasible || r.status == lmi::SdpStatus::kUnbounded) return false;
  if (r.x.size() != p.num_vars() || !r.x.allFinite()) return false;
  // Feasible to rounding (the verification of the DOB is independent anyway).
  return lmi::MinEigenvalue(p, lmi::EvaluateSlack(p, r.x)) > -1e-9 * (1.0 + lmi::MaxAbsF0(p));
}


ScaledPlant ScaleSignals(const GeneralizedPlant& in) {
  using Ch = PlantChannels;
  ScaledPlant s{in, Eigen::VectorXd::Ones(Ch::ny), 1.0};
  auto& P = s.gp.P;
  for (int i = 0; i < Ch::ny; ++i) {
    const double r = std::sqrt(P.C.row(Ch::nz + i).squaredNorm() + P.D.row(Ch::nz + i).squaredNorm());
    s.sy[i] = r > 0 ? 1.0 / r : 1.0;
    P.C.row(Ch::nz + i) *= s.sy[i];
    P.D.row(Ch::nz + i) *= s.sy[i];
  }
  const double cu = std::sqrt(P.B.col(Ch::nw).squaredNorm() + P.D.col(Ch::nw).squaredNorm());
  s.su = cu > 0 ? 1.0 / cu : 1.0;
  P.B.col(Ch::nw) *= s.su;
  P.D.col(Ch::nw) *= s.su;
  // The same scaling in the estimation plant ([z, y_m] <- [n', d', d_hat, u_e]):
  // its DOB takes the scaled u_e, y_m and returns the scaled d_hat.
  auto& E = s.gp.estimation;
  if (E.order() > 0) {
    const int ym = Ch::kYm - Ch::nz, ue = Ch::kUe - Ch::nz;
    E.C.row(1) *= s.sy[ym];
    E.D.row(1) *= s.sy[ym];
    E.B.col(Ch::kDhat) *= s.su;
    E.D.col(Ch::kDhat) *= s.su;
    E.B.col(GeneralizedPlant::kUeKnown) /= s.sy[ue];
    E.D.col(GeneralizedPlant::kUeKnown) /= s.sy[ue];
  }
  return s;
}


// u = su K~ (Sy y): the DOB of the original plant from that of the scaled one.
void Unscale(const ScaledPlant& sc, lft::StateSpace& K) {
  if (!K.D.size()) return;
  K.B = K.B * sc.sy.asDiagonal();
  K.D = sc.su * K.D * sc.sy.asDiagonal();
  K.C *= sc.su;
}

// kEstimator: GeneralizedPlant::estimation without its u_e column (layout
// nw = 2, nu = 1, nz = 1, ny = 1); otherwise P itself.
ObserverPlant ObserverPlantOf(const GeneralizedPlant& gp, Formulation formulation) {
  if (formulation == Formulation::kEstimator) {
    const auto& E = gp.estimation;
    return {lft::StateSpace(E.A, E.B.leftCols(3), E.C, E.D.leftCols(3), E.Ts), {2, 1, 1, 1},
            E.B.col(GeneralizedPlant::kUeKnown)};
  }
  return {gp.P, kDobChannels, MatrixXd()};
}

}  // namespace hinfdob::synth::internal
