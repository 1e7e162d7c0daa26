#include "synth/synthesis_internal.h"

#include <cstdio>
#include <limits>
#include <memory>

#include "lft/analysis.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

using namespace internal;

ObserverLmi BuildObserverLmi(const lft::StateSpace& Pl, const Channels& ch, std::optional<double> gamma_fixed,
                             bool bounded, const Eigen::MatrixXd& T) {
  const int nw = ch.nw, nz = ch.nz, ny = ch.ny;
  const PlantParts s = Split(Pl, ch);
  const int n = static_cast<int>(Pl.order());
  ObserverLmi L;
  auto& lmi = L.problem;
  L.P = lmi.Symmetric(n, "P");
  L.W = lmi.Full(n, ny, "W");
  L.M = lmi.Full(nz, ny, "M");
  L.gamma_is_variable = !gamma_fixed;
  const Expr P(L.P), W(L.W), M(L.M);
  const GammaBlocks g = MakeGammaBlocks(lmi, gamma_fixed, nw, nz, &L.gamma);
  const Expr &gw = g.w, &gz = g.z;
  const Expr brl = lmi::SymBlock({{P, P * s.A - W * s.C2, P * s.B1 - W * s.D21, Expr(MatrixXd::Zero(n, nz))},
                                  {Expr(), P, Expr(MatrixXd::Zero(n, nw)), (Expr(s.C1) - M * s.C2).T()},
                                  {Expr(), Expr(), gw, (Expr(s.D11) - M * s.D21).T()},
                                  {Expr(), Expr(), Expr(), gz}});
  lmi.AddLmi(brl, "bounded real (observer form)");
  if (bounded) {
    const double R = kVariableNormBound;
    if (T.size() == 0) {
      lmi.AddLmi(ScaledIdentity(R, n) - P, "P <= R I");
      AddNormBound(lmi, lmi::Block({{W}, {M}}), R, "observer variables bounded");
    } else {
      // The same bounds on the variables of the original coordinates x = T x~:
      // P = T^-T P~ T^-1 <= R I and W = T^-T W~.
      lmi.AddLmi(Expr(MatrixXd(R * T.transpose() * T)) - P, "P <= R I");
      const MatrixXd Tit = T.transpose().inverse();
      AddNormBound(lmi, lmi::Block({{Tit * W}, {M}}), R, "observer variables bounded");
    }
    // LimitRS-style gain limit: L^T P L = W^T P^-1 W <= l2 I.
    lmi.AddLmi(lmi::SymBlock({{P, W}, {Expr(), ScaledIdentity(kObserverGainBound2, ny)}}),
               "observer gain bounded");
  }
  if (L.gamma_is_variable) lmi.Minimize(Expr(L.gamma));
  return L;
}

bool IsOutputEstimation(const lft::StateSpace& Pl, const Channels& ch, std::string* why) {
  const int nu = ch.nu, nz = ch.nz;
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (nz != nu) return fail("D12 is not square");
  const PlantParts s = Split(Pl, ch);
  if (!(1.0 / Cond(s.D12) > lft::kWellPosedRcond)) return fail("D12 is singular");
  const MatrixXd Ar = s.A - s.B2 * s.D12.inverse() * s.C1;
  Eigen::EigenSolver<MatrixXd> es(Ar, false);
  if (es.info() != Eigen::Success) return fail("the eigenvalues of A - B2 D12^-1 C1 did not converge");
  const double rho = Ar.rows() ? es.eigenvalues().cwiseAbs().maxCoeff() : 0.0;
  if (!(rho < 1.0)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "P12 has a zero outside the open unit disk (|z| = %.6g)", rho);
    return fail(buf);
  }
  return true;
}

namespace internal {

// The observer controller (BuildObserverLmi) from the LMI's P, W, M: no loop
// shift (it is built for the plant with D22), but (D12 - M D22) must be invertible.
// T (optional): the plant is in coordinates x = T x~; cond(P) and |L| are
// reported in the original ones (P = T^-T P~ T^-1, L = T L~), the DOB is the same.
Controller ReconstructObserver(const ObserverLmi& L, const Eigen::VectorXd& x, const PlantParts& s, double ts,
                               const MatrixXd& known_input, const MatrixXd& T) {
  Controller c;
  const MatrixXd P = L.problem.Value(L.P, x), W = L.problem.Value(L.W, x), M = L.problem.Value(L.M, x);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.cond.cond_X = c.cond.cond_Y = c.cond.cond_I_minus_XY = c.cond.norm_X = c.cond.norm_Y = nan;
  Eigen::LLT<MatrixXd> llt(P);
  if (llt.info() != Eigen::Success) {
    c.why = "P is not positive definite";
    return c;
  }
  const MatrixXd Lg = llt.solve(W);
  if (T.size()) {
    const MatrixXd Ti = T.inverse();
    c.cond.cond_P = Cond(MatrixXd(Ti.transpose() * P * Ti));
    c.cond.norm_L = (T * Lg).norm();
  } else {
    c.cond.cond_P = Cond(P);
    c.cond.norm_L = Lg.norm();
  }
  c.cond.norm_M = M.norm();
  const MatrixXd E = s.D12 - M * s.D22;
  c.shift_rcond = 1.0 / Cond(E);
  if (!(c.shift_rcond > lft::kWellPosedRcond)) {
    c.why = "ill-posed: D12 - M D22 is singular";
    return c;
  }
  const MatrixXd Ei = E.inverse();
  const MatrixXd Ck = -Ei * (s.C1 - M * s.C2);
  const MatrixXd Dk = -Ei * M;
  const MatrixXd Bu = s.B2 - Lg * s.D22;
  const MatrixXd Ak = s.A - Lg * s.C2 + Bu * Ck;
  MatrixXd Bk = Lg + Bu * Dk;
  MatrixXd Dkf = Dk;
  if (known_input.cols() > 0) {
    // The estimator form: the plant input the DOB measures (u_e) drives the
    // observer's copy of the plant directly, ahead of the measurement y_m.
    const int nk = static_cast<int>(known_input.cols());
    Bk = (MatrixXd(Ak.rows(), nk + Bk.cols()) << known_input, Bk).finished();
    Dkf = (MatrixXd(Dk.rows(), nk + Dk.cols()) << MatrixXd::Zero(Dk.rows(), nk), Dk).finished();
  }
  c.K = lft::Balance(lft::StateSpace(Ak, Bk, Ck, Dkf, ts));
  c.ok = Ak.allFinite() && Bk.allFinite() && Ck.allFinite() && Dkf.allFinite();
  if (!c.ok) c.why = "controller reconstruction produced non-finite matrices";
  return c;
}

// The observer forms ("estimator", "observer"): the gamma solve, the
// conditioning solve and the reconstruction, all on the ObserverPlant.
FormulationSolver ObserverFormulation(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                const lmi::SdpSolverOptions& so_in) {
  FormulationSolver f;
  // Both solves work in coordinates where P = I at a center (ObserverGammaPath):
  // well scaled, so MUMPS's own scaling is only cost.
  lmi::SdpSolverOptions so = so_in;
  so.mumps_scaling = false;
  // The coordinates the gamma solve ended in: the conditioning solve and the
  // reconstruction work there too.
  auto coords = std::make_shared<Coordinates>(Coordinates{plant, MatrixXd::Identity(plant.P.order(), plant.P.order())});
  f.gamma_offset = CoordinateLmi(*coords).gamma.offset;
  f.solve_gamma = [coords, plant, &solver, so](lmi::SdpProblem* sdp) {
    return ObserverGammaPath(plant, solver, so, coords.get(), sdp);
  };
  f.condition = [coords, &solver, so](double g, const Eigen::VectorXd& x1, lmi::SdpResult* solve) {
    // No objective: the analytic center of {observer LMI at g, P <= R I, [W; M]
    // bounded, the observer gain bounded}.
    const ObserverPlant& op = coords->plant;
    const ObserverLmi L = CoordinateLmi(*coords, g);
    const lmi::SdpProblem sdp = L.problem.ToSdp();
    lmi::SdpSolverOptions sc = so;
    sc.centering_delta = kConditioningDelta;
    *solve = solver.Solve(sdp, sc, x1);
    Controller c;
    if (!PrimalUsable(sdp, *solve)) {
      c.why = "conditioning solve: " + Describe(*solve);
      return c;
    }
    return ReconstructObserver(L, solve->x, Split(op.P, op.ch), op.P.Ts, op.known_input,
                               coords->T);
  };
  f.at_min = [coords](const Eigen::VectorXd& x) {
    const ObserverPlant& op = coords->plant;
    const ObserverLmi L = CoordinateLmi(*coords);
    return ReconstructObserver(L, x, Split(op.P, op.ch), op.P.Ts, op.known_input, coords->T);
  };
  return f;
}

}  // namespace internal
}  // namespace hinfdob::synth
