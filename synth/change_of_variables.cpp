#include "synth/synthesis_internal.h"

#include <limits>

#include "lft/analysis.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

using namespace internal;

SynthesisLmi BuildSynthesisLmi(const lft::StateSpace& P, const Channels& ch, std::optional<double> gamma_fixed,
                              bool bounded) {
  const int nw = ch.nw, nu = ch.nu, nz = ch.nz, ny = ch.ny;
  const PlantParts s = Split(P, ch);
  const int n = static_cast<int>(P.order());
  SynthesisLmi L;
  auto& lmi = L.problem;
  L.X = lmi.Symmetric(n, "X");
  L.Y = lmi.Symmetric(n, "Y");
  L.Ah = lmi.Full(n, n, "A_hat");
  L.Bh = lmi.Full(n, ny, "B_hat");
  L.Ch = lmi.Full(nu, n, "C_hat");
  L.Dh = lmi.Full(nu, ny, "D_hat");
  L.gamma_is_variable = !gamma_fixed;
  const MatrixXd In = MatrixXd::Identity(n, n);
  const Expr X(L.X), Y(L.Y), Ah(L.Ah), Bh(L.Bh), Ch(L.Ch), Dh(L.Dh);
  const Expr S = lmi::SymBlock({{Y, Expr(In)}, {Expr(), X}});
  const Expr AclT = lmi::Block({{s.A * Y + s.B2 * Ch, Expr(s.A) + s.B2 * Dh * s.C2}, {Ah, X * s.A + Bh * s.C2}});
  const Expr Bcl = lmi::Block({{Expr(s.B1) + s.B2 * Dh * s.D21}, {X * s.B1 + Bh * s.D21}});
  const Expr Ccl = lmi::Block({{s.C1 * Y + s.D12 * Ch, Expr(s.C1) + s.D12 * Dh * s.C2}});
  const Expr Dcl = Expr(s.D11) + s.D12 * Dh * s.D21;
  const GammaBlocks g = MakeGammaBlocks(lmi, gamma_fixed, nw, nz, &L.gamma);
  const Expr &gw = g.w, &gz = g.z;
  const Expr brl = lmi::SymBlock({{S, AclT, Bcl, Expr(MatrixXd::Zero(2 * n, nz))},
                                  {Expr(), S, Expr(MatrixXd::Zero(2 * n, nw)), Ccl.T()},
                                  {Expr(), Expr(), gw, Dcl.T()},
                                  {Expr(), Expr(), Expr(), gz}});
  L.main_lmi = lmi.AddLmi(brl, "bounded real (change of variables)");
  // Compact feasible set: X, Y <= R I and ||[A_hat B_hat; C_hat D_hat]|| <= R.
  // The infimum over unbounded variables is not attained (docs/design/problem.md):
  // without the bound the barrier path wanders off along the unbounded face and
  // its end point depends on rounding.
  const double R = kVariableNormBound;
  if (!bounded) {
    if (L.gamma_is_variable) lmi.Minimize(Expr(L.gamma));
    return L;
  }
  lmi.AddLmi(ScaledIdentity(R, n) - X, "X <= R I");
  lmi.AddLmi(ScaledIdentity(R, n) - Y, "Y <= R I");
  AddNormBound(lmi, lmi::Block({{Ah, Bh}, {Ch, Dh}}), R, "controller variables bounded");
  if (L.gamma_is_variable) lmi.Minimize(Expr(L.gamma));
  return L;
}

namespace internal {

// Rebuilds (Ak, Bk, Ck, Dk) from the LMI variables and applies the loop shift.
Controller Reconstruct(const SynthesisLmi& L, const Eigen::VectorXd& x, const PlantParts& s, double ts) {
  Controller c;
  const MatrixXd X = L.problem.Value(L.X, x), Y = L.problem.Value(L.Y, x);
  const MatrixXd Ah = L.problem.Value(L.Ah, x), Bh = L.problem.Value(L.Bh, x);
  const MatrixXd Ch = L.problem.Value(L.Ch, x), Dh = L.problem.Value(L.Dh, x);
  const int n = static_cast<int>(X.rows());
  const MatrixXd IXY = MatrixXd::Identity(n, n) - X * Y;
  c.cond.cond_X = Cond(X);
  c.cond.cond_Y = Cond(Y);
  c.cond.cond_I_minus_XY = Cond(IXY);
  c.cond.norm_X = X.norm();
  c.cond.norm_Y = Y.norm();
  c.cond.cond_P = c.cond.norm_L = c.cond.norm_M = std::numeric_limits<double>::quiet_NaN();
  // I - XY = N M^T with balanced factors N = U S^1/2, M = V S^1/2.
  Eigen::JacobiSVD<MatrixXd> svd(IXY, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sq = svd.singularValues().cwiseSqrt();
  if (sq.minCoeff() <= 0.0) {
    c.why = "I - XY is singular";
    return c;
  }
  const MatrixXd N = svd.matrixU() * sq.asDiagonal();
  const MatrixXd Ninv = sq.cwiseInverse().asDiagonal() * svd.matrixU().transpose();
  const MatrixXd MT = sq.asDiagonal() * svd.matrixV().transpose();          // M^T
  const MatrixXd MinvT = svd.matrixV() * sq.cwiseInverse().asDiagonal();    // M^-T
  const MatrixXd Dk = Dh;
  const MatrixXd Ck = (Ch - Dk * s.C2 * Y) * MinvT;
  const MatrixXd Bk = Ninv * (Bh - X * s.B2 * Dk);
  const MatrixXd Ak = Ninv * (Ah - X * (s.A + s.B2 * Dk * s.C2) * Y - X * s.B2 * Ck * MT - N * Bk * s.C2 * Y) * MinvT;
  // Loop shift: the LMI controller Kt sees y~ = y - D22 u; K = Kt (I + D22 Kt)^-1.
  const int nu = static_cast<int>(Dk.rows());
  const MatrixXd Iu = MatrixXd::Identity(nu, nu) + Dk * s.D22;
  c.shift_rcond = 1.0 / Cond(Iu);
  if (!(c.shift_rcond > lft::kWellPosedRcond)) {
    c.why = "loop shift ill-posed: I + D_K D22 is singular";
    return c;
  }
  const MatrixXd Mi = Iu.inverse();
  const MatrixXd A = Ak - Bk * s.D22 * Mi * Ck;
  const MatrixXd B = Bk - Bk * s.D22 * Mi * Dk;
  const MatrixXd C = Mi * Ck;
  const MatrixXd D = Mi * Dk;
  c.K = lft::Balance(lft::StateSpace(A, B, C, D, ts));
  c.ok = A.allFinite() && B.allFinite() && C.allFinite() && D.allFinite();
  if (!c.ok) c.why = "controller reconstruction produced non-finite matrices";
  return c;
}

FormulationSolver ChangeOfVariablesFormulation(const lft::StateSpace& P, const PlantParts& s,
                                         const lmi::IpoptSdpSolver& solver, const lmi::SdpSolverOptions& so) {
  FormulationSolver f;
  auto L0 = std::make_shared<SynthesisLmi>(BuildSynthesisLmi(P, kDobChannels));
  f.gamma_offset = L0->gamma.offset;
  f.solve_gamma = [L0, &solver, so](lmi::SdpProblem* sdp) {
    *sdp = L0->problem.ToSdp();
    return solver.Solve(*sdp, so);
  };
  f.condition = [&P, s, &solver, so](double g, const Eigen::VectorXd& x1, lmi::SdpResult* solve) {
    Controller ctl;
    for (double kappa : kKappas) {
      SynthesisLmi L = BuildSynthesisLmi(P, kDobChannels, g);
      auto& lmi = L.problem;
      const int n = static_cast<int>(P.order());
      const MatrixXd In = MatrixXd::Identity(n, n);
      if (kappa > 1.0)
        lmi.AddLmi(lmi::SymBlock({{Expr(L.Y), Expr(MatrixXd(kappa * In))}, {Expr(), Expr(L.X)}}), "kappa");
      // No objective: the solve ends at the analytic center of {LMI at g, kappa,
      // the variable bounds}: a centering solve converges where minimizing a norm
      // of the variables stalls, and its DOB depends less on the realization.
      const lmi::SdpProblem sdp1 = lmi.ToSdp();
      *solve = solver.Solve(sdp1, so, x1);
      if (!PrimalUsable(sdp1, *solve)) {
        ctl.why = "conditioning solve: " + Describe(*solve);
        continue;
      }
      ctl = Reconstruct(L, solve->x, s, P.Ts);
      ctl.cond.kappa = kappa;
      if (ctl.ok) break;
    }
    return ctl;
  };
  f.at_min = [L0, s, ts = P.Ts](const Eigen::VectorXd& x) { return Reconstruct(*L0, x, s, ts); };
  return f;
}

}  // namespace internal
}  // namespace hinfdob::synth
