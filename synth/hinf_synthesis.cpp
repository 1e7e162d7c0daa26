#include "synth/hinf_synthesis.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <future>
#include <memory>
#include <limits>
#include <stdexcept>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

namespace {
using Eigen::MatrixXd;
using lmi::Expr;
using Clock = std::chrono::steady_clock;

// kappa values tried in the conditioning step, [Y, kappa I; kappa I, X] >= 0:
// it keeps |eig(I - XY)| >= kappa^2 - 1, so the factors N, M of I - XY stay
// invertible. Tried from the most conditioning down to none (kappa = 1 is
// implied by the main LMI and always feasible).
constexpr double kKappas[] = {1.1, 1.01, 1.001, 1.0};
// Norm bound on the LMI variables in the balanced coordinates of P (see
// BuildSynthesisLmi). gamma_min(R) decreases towards the infimum as R grows.
// Measured on the example (backoff 1e-4): R = 1e5 infeasible for any useful
// gamma (the Wd mode at 0.9996 needs X ~ 1e5..1e6), 1e6 gives 0.95224,
// 1e7 gives 0.95229 with more margin from that edge; larger R let the path
// wander again (1e12: 173).
constexpr double kVariableNormBound = 1e7;
// The observer LMI (both solves) bounds the observer gain in P's norm,
// L^T P L <= kObserverGainBound2 I (MATLAB's LimitRS idea, as an LMI).
// Measured on the example (backoff 1e-3, verified gamma 0.95275..0.95285 for
// every value tried): without it |L| = 1.7e3 and D1 has zeros at -20.7 and
// 1.17 (Gn^-1 unstable); 1e6: |L| 10.4, Gn^-1 stable; 1e2: a zero at 1.04
// again; 1: infeasible. In the gamma solve it also cuts the recession
// directions of P (states the DOB knows exactly, u_e being noise-free): at
// order 24 the gamma solve takes 91 instead of 161 Newton iterations and the
// conditioning solve 12 instead of 125 (no phase I), 1.6 s instead of 6.0 s.
constexpr double kObserverGainBound2 = 1e6;
// Ipopt iterations per barrier stage of the synthesis solves (SolverOptions).
constexpr int kStageIterations = 30;
// Retries of the verification with 10x the backoff before giving up.
constexpr int kMaxRetries = 3;
// The observer forms' gamma solve changes state coordinates to P = I after
// phase I and at every center while the path's relative gap is above
// kRecoordinateGap (at most kMaxRecoordinations times), then runs to the end in
// the last coordinates (ObserverGammaPath). Measured at order 44 against the
// balanced coordinates throughout: gamma solve 102 instead of 125 Newton
// iterations, and its late stages center (5-6 iterations each, instead of
// stopping on decrements that were rounding noise at cond(H) ~1e20); gamma_min
// 0.9760178 instead of 0.9760233 (the certified lower bound is 0.9760178), a
// certified relative gap of 1.5e-7 instead of 2.6e-4; the conditioning solve 7
// instead of 26 iterations.
constexpr double kRecoordinateGap = 1e-3;
constexpr int kMaxRecoordinations = 12;

// The gamma I blocks of a bounded-real LMI: gamma a new variable (gamma_fixed < 0) or the constant.
struct GammaBlocks {
  Expr w, z;
};
GammaBlocks MakeGammaBlocks(lmi::LmiProblem& lmi, double gamma_fixed, int nw, int nz, lmi::Variable* gamma) {
  if (gamma_fixed < 0) {
    *gamma = lmi.Scalar("gamma");
    return {*gamma * MatrixXd::Identity(nw, nw), *gamma * MatrixXd::Identity(nz, nz)};
  }
  return {Expr(MatrixXd(gamma_fixed * MatrixXd::Identity(nw, nw))),
          Expr(MatrixXd(gamma_fixed * MatrixXd::Identity(nz, nz)))};
}

Expr ScaledIdentity(double r, int n) { return Expr(MatrixXd(r * MatrixXd::Identity(n, n))); }

// ||G|| <= r as [r I, G; G^T, r I] >= 0.
void AddNormBound(lmi::LmiProblem& lmi, const Expr& G, double r, const std::string& name) {
  lmi.AddLmi(lmi::SymBlock({{ScaledIdentity(r, G.rows()), G}, {Expr(), ScaledIdentity(r, G.cols())}}), name);
}

struct PlantParts {
  MatrixXd A, B1, B2, C1, C2, D11, D12, D21, D22;
};

PlantParts Split(const lft::StateSpace& P, int nw, int nu, int nz, int ny) {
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

struct Controller {
  lft::StateSpace K;  // loop-shifted: inputs y (with D22), output u
  Conditioning cond;
  double shift_rcond = 1.0;
  bool ok = false;
  std::string why;
};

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

lmi::SdpSolverOptions SolverOptions(const SynthesisOptions& o) {
  lmi::SdpSolverOptions so;
  so.gap_tol = 0.01 * o.tolerance;
  // On this problem the late stages' Newton systems are numerically broken
  // (cond(H) ~ 1e17..1e19) and lower gamma by ~1e-9 at great cost (order 34:
  // stages 7-9 took 111 of 236 iterations for a relative 6e-7): stop once a
  // stage gains less than a tenth of the asked accuracy.
  so.objective_stall_tol = 0.1 * o.tolerance;
  // Ipopt iterations per centering stage. The late stages of this problem do
  // not center (cond(H) ~ 1e17) and used to run to the default 80 while gaining
  // less and less; measured with 30 (and 20) against 80: the same gamma at
  // orders 9-34, order 44 in 23.5 s instead of 52 s with gamma_min 0.976050
  // instead of 0.976064 (the next stage, at smaller mu, does better than more
  // iterations at this one). 20 lost 3e-5 at order 34.
  so.max_stage_iterations = kStageIterations;
  // One line per barrier stage on stderr (README: "Tracing the SDP solves").
  const char* trace = std::getenv("HINFDOB_SDP_TRACE");
  so.verbose = trace != nullptr && std::string(trace) == "1";
  so.max_iterations = o.max_iterations;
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

// Signal scaling of the measurements and the control (free: the DOB absorbs it):
// y_i <- y_i / ||row i of [C2 D21 D22]||, u <- u / ||[B2; D12]||. Measured on the
// example: the verified gamma then varies 1.1e-5 over four realizations of the
// plant instead of 2.3e-4.
struct ScaledPlant {
  GeneralizedPlant gp;
  Eigen::VectorXd sy;
  double su = 1.0;
};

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

}  // namespace

SynthesisResult SynthesizeScaled(const GeneralizedPlant& gp, const SynthesisOptions& options);

SynthesisLmi BuildSynthesisLmi(const lft::StateSpace& P, int nw, int nu, int nz, int ny, double gamma_fixed,
                              bool bounded) {
  const PlantParts s = Split(P, nw, nu, nz, ny);
  const int n = static_cast<int>(P.order());
  SynthesisLmi L;
  auto& lmi = L.problem;
  L.X = lmi.Symmetric(n, "X");
  L.Y = lmi.Symmetric(n, "Y");
  L.Ah = lmi.Full(n, n, "A_hat");
  L.Bh = lmi.Full(n, ny, "B_hat");
  L.Ch = lmi.Full(nu, n, "C_hat");
  L.Dh = lmi.Full(nu, ny, "D_hat");
  L.gamma_is_variable = gamma_fixed < 0;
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
  // its end point depends on rounding (4.79 instead of 0.953 for one basis).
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

bool IsEstimationForm(const GeneralizedPlant& gp, std::string* why) {
  using Ch = PlantChannels;
  const auto& E = gp.estimation;
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (E.order() == 0 || E.inputs() != 4 || E.outputs() != 2) return fail("no estimation plant");
  const double scale = std::max(1.0, std::max(E.B.norm(), E.D.norm()));
  if (E.B.col(Ch::kDhat).norm() > kRankRelTol * scale) return fail("d_hat moves a state of the estimation plant");
  if (E.D.col(GeneralizedPlant::kUeKnown).norm() > kRankRelTol * scale)
    return fail("u_e reaches z or y_m directly (the plant is not strictly proper)");
  return true;
}

std::string ChooseFormulation(const GeneralizedPlant& gp, const SynthesisOptions& options, std::string* why) {
  using Ch = PlantChannels;
  std::string w;
  if (options.formulation == "change_of_variables") return "change_of_variables";
  if (options.formulation == "estimator" || options.formulation == "auto") {
    if (IsEstimationForm(gp, &w)) return "estimator";
    if (options.formulation == "estimator") {
      if (why) *why = w;
      return "";
    }
  }
  const bool oe = IsOutputEstimation(gp.P, Ch::nw, Ch::nu, Ch::nz, Ch::ny, &w);
  if (why) *why = w;
  if (options.formulation == "observer") return oe ? "observer" : "";
  return oe ? "observer" : "change_of_variables";
}

namespace {
// The plant an observer-form LMI is built on, its channel layout, and the input
// the observer takes besides y without estimating it (the estimator form's u_e;
// none for P).
struct ObserverPlant {
  lft::StateSpace P;
  int nw = 0, nu = 0, nz = 0, ny = 0;
  MatrixXd known_input;
};

// "estimator": GeneralizedPlant::estimation without its u_e column (layout
// nw = 2, nu = 1, nz = 1, ny = 1); otherwise P itself.
ObserverPlant ObserverPlantOf(const GeneralizedPlant& gp, const std::string& formulation) {
  using Ch = PlantChannels;
  if (formulation == "estimator") {
    const auto& E = gp.estimation;
    return {lft::StateSpace(E.A, E.B.leftCols(3), E.C, E.D.leftCols(3), E.Ts), 2, 1, 1, 1,
            E.B.col(GeneralizedPlant::kUeKnown)};
  }
  return {gp.P, Ch::nw, Ch::nu, Ch::nz, Ch::ny, MatrixXd()};
}
}  // namespace

lmi::SdpProblem GammaSdp(const GeneralizedPlant& gp, const std::string& formulation, int* gamma_index, bool bounded) {
  using Ch = PlantChannels;
  SynthesisOptions o;
  o.formulation = formulation;
  std::string why;
  const std::string f = ChooseFormulation(gp, o, &why);
  if (f.empty()) throw std::invalid_argument("formulation \"" + formulation + "\" does not apply: " + why);
  const ScaledPlant sc = ScaleSignals(gp);
  const lft::StateSpace& P = sc.gp.P;
  if (f == "estimator" || f == "observer") {
    const ObserverPlant op = ObserverPlantOf(sc.gp, f);
    ObserverLmi L = BuildObserverLmi(op.P, op.nw, op.nu, op.nz, op.ny, -1.0, bounded);
    if (gamma_index) *gamma_index = L.gamma.offset;
    return L.problem.ToSdp();
  }
  SynthesisLmi L = BuildSynthesisLmi(P, Ch::nw, Ch::nu, Ch::nz, Ch::ny, -1.0, bounded);
  if (gamma_index) *gamma_index = L.gamma.offset;
  return L.problem.ToSdp();
}

lmi::SdpProblem FilteringSdp(const lft::StateSpace& P, int nw, int nu, int nz, int ny, int* gamma_index) {
  const PlantParts s = Split(P, nw, nu, nz, ny);
  const int n = static_cast<int>(P.order());
  MatrixXd CD(ny, n + nw);
  CD << s.C2, s.D21;
  for (int i = 0; i < ny; ++i)
    if (CD.row(i).norm() > 0) CD.row(i) /= CD.row(i).norm();
  // orthonormal basis of null([C2 D21]) from the SVD
  Eigen::JacobiSVD<MatrixXd> svd(CD, Eigen::ComputeFullV);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i) rank += svd.singularValues()[i] > kRankRelTol;
  const MatrixXd N = svd.matrixV().rightCols(n + nw - rank);
  MatrixXd AB(n, n + nw), E0 = MatrixXd::Zero(n, n + nw), CDz(nz, n + nw), J = MatrixXd::Zero(n + nw, n + nw);
  AB << s.A, s.B1;
  E0.leftCols(n).setIdentity();
  CDz << s.C1, s.D11;
  J.bottomRightCorner(nw, nw).setIdentity();
  lmi::LmiProblem lmi;
  const lmi::Variable S = lmi.Symmetric(n, "S");
  const lmi::Variable g = lmi.Scalar("gamma");
  const Expr Se(S);
  const Expr M11 = MatrixXd(N.transpose() * AB.transpose()) * Se * MatrixXd(AB * N) -
                   MatrixXd(N.transpose() * E0.transpose()) * Se * MatrixXd(E0 * N) -
                   g * MatrixXd(N.transpose() * J * N);
  const Expr M = lmi::SymBlock({{M11, Expr(MatrixXd(N.transpose() * CDz.transpose()))},
                                {Expr(), -(g * MatrixXd::Identity(nz, nz))}});
  lmi.AddLmi(-M, "filtering (projection) LMI");
  lmi.AddLmi(Se, "S >= 0");
  lmi.Minimize(Expr(g));
  if (gamma_index) *gamma_index = g.offset;
  return lmi.ToSdp();
}

ObserverLmi BuildObserverLmi(const lft::StateSpace& Pl, int nw, int nu, int nz, int ny, double gamma_fixed,
                             bool bounded, const Eigen::MatrixXd& T) {
  const PlantParts s = Split(Pl, nw, nu, nz, ny);
  const int n = static_cast<int>(Pl.order());
  ObserverLmi L;
  auto& lmi = L.problem;
  L.P = lmi.Symmetric(n, "P");
  L.W = lmi.Full(n, ny, "W");
  L.M = lmi.Full(nz, ny, "M");
  L.gamma_is_variable = gamma_fixed < 0;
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

bool IsOutputEstimation(const lft::StateSpace& Pl, int nw, int nu, int nz, int ny, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (nz != nu) return fail("D12 is not square");
  const PlantParts s = Split(Pl, nw, nu, nz, ny);
  if (!(1.0 / Cond(s.D12) > lft::kWellPosedRcond)) return fail("D12 is singular");
  const MatrixXd Ar = s.A - s.B2 * s.D12.inverse() * s.C1;
  const double rho = Ar.eigenvalues().cwiseAbs().maxCoeff();
  if (!(rho < 1.0)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "P12 has a zero outside the open unit disk (|z| = %.6g)", rho);
    return fail(buf);
  }
  return true;
}

namespace {
// Singular values above kNullRankTol * sigma_max.
int NumericalRank(const Eigen::VectorXd& sg) {
  const double tol = kNullRankTol * (sg.size() ? sg[0] : 0.0);
  int rank = 0;
  for (int i = 0; i < sg.size(); ++i) rank += sg[i] > tol;
  return rank;
}
}  // namespace

double PointwiseLowerBound(const lft::StateSpace& P, int nw, int nu, int nz, int ny, int points, double* peak_w) {
  const lft::FrequencyEvaluator ev(P);
  const double nyquist = M_PI / P.Ts;
  double best = 0.0, best_w = 0.0;
  for (double w : lft::LogGrid(nyquist * 1e-6, nyquist, points)) {
    const Eigen::MatrixXcd H = ev.AtFrequency(w);
    if (!H.allFinite()) continue;
    const Eigen::MatrixXcd P11 = H.topLeftCorner(nz, nw);
    double v = 0.0;
    {  // directions xi with P21 xi = 0
      Eigen::JacobiSVD<Eigen::MatrixXcd> sv(H.bottomLeftCorner(ny, nw), Eigen::ComputeFullV);
      const int rank = NumericalRank(sv.singularValues());
      if (rank < nw) v = std::max(v, lft::MaxSingularValue(Eigen::MatrixXcd(P11 * sv.matrixV().rightCols(nw - rank))));
    }
    {  // directions eta with eta^* P12 = 0
      Eigen::JacobiSVD<Eigen::MatrixXcd> sv(H.topRightCorner(nz, nu), Eigen::ComputeFullU);
      const int rank = NumericalRank(sv.singularValues());
      if (rank < nz)
        v = std::max(v, lft::MaxSingularValue(Eigen::MatrixXcd(sv.matrixU().rightCols(nz - rank).adjoint() * P11)));
    }
    if (v > best) best = v, best_w = w;
  }
  if (peak_w) *peak_w = best_w;
  return best;
}

namespace {
// u = su K~ (Sy y): the DOB of the original plant from that of the scaled one.
void Unscale(const ScaledPlant& sc, lft::StateSpace& K) {
  if (!K.D.size()) return;
  K.B = K.B * sc.sy.asDiagonal();
  K.D = sc.su * K.D * sc.sy.asDiagonal();
  K.C *= sc.su;
}
}  // namespace

SynthesisResult SynthesizeDob(const GeneralizedPlant& gp_in, const SynthesisOptions& options) {
  const ScaledPlant sc = ScaleSignals(gp_in);
  SynthesisResult res = SynthesizeScaled(sc.gp, options);
  Unscale(sc, res.dob);
  return res;
}


namespace {

// The observer controller (BuildObserverLmi) from the LMI's P, W, M: no loop
// shift (it is built for the plant with D22), but (D12 - M D22) must be invertible.
// T (optional): the plant is in coordinates x = T x~; cond(P) and |L| are
// reported in the original ones (P = T^-T P~ T^-1, L = T L~), the DOB is the same.
Controller ReconstructObserver(const ObserverLmi& L, const Eigen::VectorXd& x, const PlantParts& s, double ts,
                               const MatrixXd& known_input = MatrixXd(), const MatrixXd& T = MatrixXd()) {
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

// What SynthesizeScaled needs of a formulation: the gamma-minimizing SDP, and a
// controller from the SDP at a fixed gamma (analytic center: the conditioning
// step) or from the gamma_min point.
struct Formulation {
  // The gamma solve; sets *sdp to the problem its result's points belong to.
  std::function<lmi::SdpResult(lmi::SdpProblem* sdp)> solve_gamma;
  int gamma_offset = 0;
  // Conditioning solves at gamma_used from x_start; sets *solve; ok controller or why not.
  std::function<Controller(double gamma_used, const Eigen::VectorXd& x_start, lmi::SdpResult* solve)> condition;
  std::function<Controller(const Eigen::VectorXd& x_min)> at_min;
};

// An ObserverPlant in state coordinates x = T x~ (A~ = T^-1 A T, B~ = T^-1 B,
// C~ = C T), and its LMI with the variable bounds kept on the original
// coordinates' P and W (BuildObserverLmi's T): a congruence of every block, so
// the same problem, the same central path and the same analytic centers; only
// the numbers differ.
struct Coordinates {
  ObserverPlant plant;
  MatrixXd T;
};

Coordinates Recoordinate(const Coordinates& c, const MatrixXd& Tr, const MatrixXd& Tr_inv) {
  Coordinates d = c;
  d.plant.P.A = Tr_inv * c.plant.P.A * Tr;
  d.plant.P.B = Tr_inv * c.plant.P.B;
  d.plant.P.C = c.plant.P.C * Tr;
  if (c.plant.known_input.size()) d.plant.known_input = Tr_inv * c.plant.known_input;
  d.T = c.T * Tr;
  return d;
}

ObserverLmi CoordinateLmi(const Coordinates& c, double gamma_fixed = -1.0) {
  const ObserverPlant& op = c.plant;
  return BuildObserverLmi(op.P, op.nw, op.nu, op.nz, op.ny, gamma_fixed, true, c.T);
}

// x of an observer LMI in coordinates T, mapped to coordinates T Tr (same layout):
// P~ = Tr^T P Tr, W~ = Tr^T W; M and gamma unchanged.
Eigen::VectorXd MapObserverPoint(const ObserverLmi& L, const Eigen::VectorXd& x, const MatrixXd& Tr) {
  Eigen::VectorXd y = x;
  L.problem.SetValue(L.P, Tr.transpose() * L.problem.Value(L.P, x) * Tr, &y);
  L.problem.SetValue(L.W, Tr.transpose() * L.problem.Value(L.W, x), &y);
  return y;
}

void AddSolveCounts(lmi::SdpResult* total, const lmi::SdpResult& part) {
  total->iterations += part.iterations;
  total->phase1_iterations += part.phase1_iterations;
  total->stages += part.stages;
  total->time_s += part.time_s;
}

// The gamma solve of an observer form on a path that changes state coordinates:
// P has cond ~1e11 at the optimum in the balanced coordinates, the barrier
// Hessian (W (x) W terms) ~1e20, and Newton steps there are noise. After phase I
// and after every stage while the gap is large, the coordinates change to those
// where the center's P is I (Tr = chol(P)^-T) and the path goes on at the same
// mu (it is the same path). Result points are in the coordinates *final.
lmi::SdpResult ObserverGammaPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                 const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                 lmi::SdpProblem* final_sdp) {
  Coordinates c{plant, MatrixXd::Identity(plant.P.order(), plant.P.order())};
  ObserverLmi L = CoordinateLmi(c);
  lmi::SdpProblem sdp = L.problem.ToSdp();
  lmi::SdpSolverOptions so1 = so;
  so1.max_stages = 0;  // phase I only
  lmi::SdpResult total;
  lmi::SdpResult r = solver.Solve(sdp, so1);
  AddSolveCounts(&total, r);
  std::vector<Eigen::VectorXd> centers;  // in the current coordinates
  bool path_ended = false;  // the last solve ran (not cut short by the iteration or time budget)
  for (int k = 0; k <= kMaxRecoordinations; ++k) {
    if (total.iterations >= so.max_iterations || total.time_s >= so.time_limit_s) break;
    const bool strictly_feasible = r.x.size() == sdp.num_vars() && lmi::MinEigenvalue(sdp, lmi::EvaluateSlack(sdp, r.x)) > 0;
    if (!strictly_feasible) break;
    Eigen::LLT<MatrixXd> llt(L.problem.Value(L.P, r.x));
    if (llt.info() != Eigen::Success) break;
    const MatrixXd Lc = llt.matrixL();
    const MatrixXd Tr = Lc.transpose().triangularView<Eigen::Upper>().solve(MatrixXd::Identity(Lc.rows(), Lc.cols()));
    const Eigen::VectorXd x = MapObserverPoint(L, r.x, Tr);
    for (auto& xc : centers) xc = MapObserverPoint(L, xc, Tr);
    c = Recoordinate(c, Tr, Lc.transpose());
    L = CoordinateLmi(c);
    sdp = L.problem.ToSdp();
    if (k == 0) {
      // The first center: at mu with N mu = the start's gamma (>= the gap to
      // gamma_opt >= 0, N the barrier's dimension with the solver's box), not
      // the "most central" mu of the start (order 44: 688, whose center has
      // gamma 47058 and takes two stages, 53 Newton iterations, to leave).
      so1.initial_mu = x[L.gamma.offset] / (sdp.TotalDim() + 2.0 * sdp.num_vars());
    } else if (r.dimacs.size() == 6) {
      so1.initial_mu = r.next_mu;  // centered: on along the path
    }  // else not centered yet: the same mu in the new coordinates
    const bool last = k == kMaxRecoordinations ||
                      (r.dimacs.size() == 6 && std::abs(r.dimacs[4]) < kRecoordinateGap);
    so1.max_stages = last ? so.max_stages : 1;
    so1.max_iterations = so.max_iterations - total.iterations;
    so1.time_limit_s = so.time_limit_s - total.time_s;
    r = solver.Solve(sdp, so1, x);
    AddSolveCounts(&total, r);
    if (!last && r.stage_x.size()) centers.push_back(r.stage_x.back());
    path_ended = last;
    if (last || r.status == lmi::SdpStatus::kInfeasible) break;
  }
  // The last solve's result with the whole path's counts and centers.
  lmi::SdpResult out = r;
  if (!path_ended && r.status != lmi::SdpStatus::kInfeasible) {
    // Budget spent before the path's end: its points are feasible but not a
    // gamma_min (SynthesizeScaled refuses a result without DIMACS errors).
    char buf[160];
    std::snprintf(buf, sizeof buf, "failed: the iteration or time limit ended the path after %d Newton iterations, %.3g s",
                  total.iterations, total.time_s);
    out.status = lmi::SdpStatus::kFailed;
    out.message = buf;
    out.dimacs.clear();
  }
  out.iterations = total.iterations;
  out.phase1_iterations = total.phase1_iterations;
  out.stages = total.stages;
  out.time_s = total.time_s;
  centers.insert(centers.end(), r.stage_x.begin(), r.stage_x.end());
  out.stage_x = centers;
  *final_coords = c;
  *final_sdp = sdp;
  return out;
}

// The observer forms ("estimator", "observer"): the gamma solve, the
// conditioning solve and the reconstruction, all on the ObserverPlant.
Formulation ObserverFormulation(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                const lmi::SdpSolverOptions& so_in) {
  Formulation f;
  // Both solves work in coordinates where P = I at a center (ObserverGammaPath):
  // well scaled, MUMPS's scaling is not needed. Measured at order 44: gamma
  // solve 8.0-8.5 s instead of 8.8-9.0 s, 103 vs 102 iterations, same gamma_min.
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
    *solve = solver.Solve(sdp, so, x1);
    Controller c;
    if (!PrimalUsable(sdp, *solve)) {
      c.why = "conditioning solve: " + Describe(*solve);
      return c;
    }
    return ReconstructObserver(L, solve->x, Split(op.P, op.nw, op.nu, op.nz, op.ny), op.P.Ts, op.known_input,
                               coords->T);
  };
  f.at_min = [coords](const Eigen::VectorXd& x) {
    const ObserverPlant& op = coords->plant;
    const ObserverLmi L = CoordinateLmi(*coords);
    return ReconstructObserver(L, x, Split(op.P, op.nw, op.nu, op.nz, op.ny), op.P.Ts, op.known_input, coords->T);
  };
  return f;
}

Formulation ChangeOfVariablesFormulation(const lft::StateSpace& P, const PlantParts& s,
                                         const lmi::IpoptSdpSolver& solver, const lmi::SdpSolverOptions& so) {
  using Ch = PlantChannels;
  Formulation f;
  auto L0 = std::make_shared<SynthesisLmi>(BuildSynthesisLmi(P, Ch::nw, Ch::nu, Ch::nz, Ch::ny));
  f.gamma_offset = L0->gamma.offset;
  f.solve_gamma = [L0, &solver, so](lmi::SdpProblem* sdp) {
    *sdp = L0->problem.ToSdp();
    return solver.Solve(*sdp, so);
  };
  f.condition = [&P, s, &solver, so](double g, const Eigen::VectorXd& x1, lmi::SdpResult* solve) {
    Controller ctl;
    for (double kappa : kKappas) {
      SynthesisLmi L = BuildSynthesisLmi(P, Ch::nw, Ch::nu, Ch::nz, Ch::ny, g);
      auto& lmi = L.problem;
      const int n = static_cast<int>(P.order());
      const MatrixXd In = MatrixXd::Identity(n, n);
      if (kappa > 1.0)
        lmi.AddLmi(lmi::SymBlock({{Expr(L.Y), Expr(MatrixXd(kappa * In))}, {Expr(), Expr(L.X)}}), "kappa");
      // No objective: the solve ends at the analytic center of {LMI at g, kappa,
      // the variable bounds}. Measured on the example against minimizing
      // tr X + tr Y + ||[A^ B^; C^ D^]||: the centering solve converges
      // ("optimal" instead of a stalled path), and the verified gamma varies
      // 2.3e-4 instead of 7e-4 across realizations of the plant.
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

}  // namespace

SynthesisResult SynthesizeScaled(const GeneralizedPlant& gp, const SynthesisOptions& options) {
  using Ch = PlantChannels;
  SynthesisResult res;
  const auto t0 = Clock::now();
  const PlantParts s = Split(gp.P, Ch::nw, Ch::nu, Ch::nz, Ch::ny);
  const lmi::IpoptSdpSolver solver;
  const lmi::SdpSolverOptions so = SolverOptions(options);
  const lft::StateSpace& P = gp.P;
  std::string why;
  res.formulation = ChooseFormulation(gp, options, &why);
  if (res.formulation.empty()) {
    res.message = "formulation \"" + options.formulation + "\" does not apply: " + why;
    return res;
  }
  const Formulation f = res.formulation == "change_of_variables"
                            ? ChangeOfVariablesFormulation(P, s, solver, so)
                            : ObserverFormulation(ObserverPlantOf(gp, res.formulation), solver, so);

  // Lower bound, valid for every causal DOB: the finite-horizon zero-output
  // disturbance (lower_bound.h). Only y_m is nulled: u_e = -C y_m then vanishes
  // with it (d_hat = 0), which the certificate's simulation checks. The duals
  // of the LMIs of P have no interior (P21 has normal rank 1) and certify
  // nothing; the estimator LMI's dual is not used. The pointwise bound is the
  // fallback. It needs nothing from the solves, so it runs on a second thread
  // while they do (dense Eigen only: no BLAS or Ipopt state shared with them;
  // the same numbers whatever the timing). Measured: the order-14 synthesis
  // 0.36 s -> 0.25 s, order 24 1.07 s -> 0.75 s.
  struct LowerBound {
    ZeroOutputBound certificate;
    double gamma = -1.0;
    std::string method;
  };
  std::future<LowerBound> lower_bound;
  if (options.lower_bound_max_horizon == 0) {
    res.lower_bound.why = "not asked for (synthesis.lower_bound_max_horizon = 0)";  // gamma_lower_bound stays < 0
  } else {
    ZeroOutputOptions lbo;
    lbo.max_horizon = options.lower_bound_max_horizon;
    lbo.initial_horizon = std::min(lbo.initial_horizon, lbo.max_horizon);
    lower_bound = std::async(std::launch::async, [&P, lbo] {
      LowerBound b;
      b.certificate = ZeroOutputLowerBound(P, Ch::nw, Ch::nu, Ch::nz, Ch::ny, {Ch::kYm - Ch::nz}, lbo);
      if (b.certificate.ok) {
        b.gamma = b.certificate.gamma;
        b.method = "finite_horizon_zero_output";
      } else {
        b.gamma = PointwiseLowerBound(P, Ch::nw, Ch::nu, Ch::nz, Ch::ny);
        b.method = "pointwise_parrott";
      }
      return b;
    });
  }

  // 1. gamma_min.
  lmi::SdpProblem gamma_sdp;
  res.gamma_solve = f.solve_gamma(&gamma_sdp);
  // gamma_min must come from the end of the barrier path (a centered primal-dual
  // pair, dimacs filled in); a solve that never centered (iteration or time
  // limit) gives a feasible but far-from-optimal gamma and is refused. Whether
  // the pair met the solver's accuracy is reported as gamma_min_certified.
  const auto st0 = res.gamma_solve.status;
  res.gamma_min_certified = st0 == lmi::SdpStatus::kOptimal || st0 == lmi::SdpStatus::kInaccurate;
  if (res.gamma_solve.dimacs.size() != 6 || !PrimalUsable(gamma_sdp, res.gamma_solve)) {
    res.message = "gamma minimization failed: " + Describe(res.gamma_solve);
    return res;
  }
  // The lowest strictly feasible gamma the path reached (a stalled path can end
  // below its best certified pair; any feasible point is an upper bound, and the
  // verification below is independent).
  Eigen::VectorXd xg = res.gamma_solve.x;
  const Eigen::VectorXd& xl = res.gamma_solve.x_lowest;
  if (xl.size() == xg.size() && xl[f.gamma_offset] < xg[f.gamma_offset]) {
    lmi::SdpResult probe;
    probe.x = xl;
    if (PrimalUsable(gamma_sdp, probe)) xg = xl;
  }
  res.gamma_min_lmi = xg[f.gamma_offset];
  // The lower bound (started above, on its own thread) is collected at the end.

  // 2. Conditioning at gamma = (1 + backoff) gamma_min, then 3. reconstruction and verification.
  double backoff = options.backoff;
  for (int attempt = 0; attempt <= kMaxRetries; ++attempt, backoff = std::max(10.0 * backoff, 1e-4)) {
    res.retries = attempt;
    Controller ctl;
    double gamma_used = res.gamma_min_lmi;
    if (backoff > 0.0) {
      gamma_used = res.gamma_min_lmi * (1.0 + backoff);
      // Start from the first point of the gamma path with gamma below gamma_min +
      // backoff / 2: strictly feasible at gamma_used with margin and a center of
      // the path rather than its end. Not what made the conditioning solve cheap:
      // measured at order 24 before the observer-gain bound, 125 Newton iterations
      // from this point against 109 from the gamma_min point; the bound (no phase
      // I) took it to 12.
      Eigen::VectorXd x1 = xg;
      for (const auto& xs : res.gamma_solve.stage_x)
        if (xs[f.gamma_offset] <= res.gamma_min_lmi * (1.0 + 0.5 * backoff)) {
          x1 = xs;
          break;
        }
      ctl = f.condition(gamma_used, x1.head(f.gamma_offset), &res.conditioning_solve);
    }
    if (!ctl.ok) {
      // backoff 0, or every conditioning solve failed: the gamma_min point itself.
      ctl = f.at_min(xg);
      gamma_used = res.gamma_min_lmi;
    }
    ctl.cond.backoff = gamma_used / res.gamma_min_lmi - 1.0;
    if (!ctl.ok) {
      res.message = "controller reconstruction failed: " + ctl.why;
      continue;
    }
    const auto tv = Clock::now();
    const lft::StateSpace cl = lft::LftLower(P, ctl.K);
    const double rho = lft::SpectralRadius(cl);
    const lft::HinfNormResult hn = lft::HinfNorm(cl);
    res.time_verify_s += std::chrono::duration<double>(Clock::now() - tv).count();
    res.dob = ctl.K;
    res.conditioning = ctl.cond;
    res.loop_shift_rcond = ctl.shift_rcond;
    res.gamma_lmi = gamma_used;
    res.gamma = hn.value;
    res.gamma_peak_w = hn.peak_w;
    res.closed_loop_spectral_radius = rho;
    res.closed_loop_stable = rho < 1.0;
    char buf[256];
    if (!res.closed_loop_stable) {
      std::snprintf(buf, sizeof buf, "closed loop unstable (spectral radius %.6g) at backoff %.3g", rho,
                    ctl.cond.backoff);
      res.message = buf;
      continue;
    }
    if (hn.value > gamma_used * (1.0 + options.verify_tolerance)) {
      std::snprintf(buf, sizeof buf, "verified norm %.8g exceeds the LMI's gamma %.8g (backoff %.3g)", hn.value,
                    gamma_used, ctl.cond.backoff);
      res.message = buf;
      continue;
    }
    res.ok = true;
    res.message = "verified";
    break;
  }
  // The solve time is the wall time without verification and without waiting for the lower bound.
  res.time_solve_s = std::chrono::duration<double>(Clock::now() - t0).count() - res.time_verify_s;
  if (lower_bound.valid()) {
    LowerBound b = lower_bound.get();
    res.lower_bound = std::move(b.certificate);
    res.gamma_lower_bound = b.gamma;
    res.gamma_lower_bound_method = b.method;
  }
  return res;
}

PointVerification VerifyObserverPoint(const GeneralizedPlant& gp, const Eigen::VectorXd& x,
                                      const std::string& formulation) {
  PointVerification v;
  const ScaledPlant sc = ScaleSignals(gp);
  const ObserverPlant op = ObserverPlantOf(sc.gp, formulation);
  const ObserverLmi L = BuildObserverLmi(op.P, op.nw, op.nu, op.nz, op.ny, -1.0, false);
  if (x.size() != L.problem.num_scalars()) {
    v.why = "point has " + std::to_string(x.size()) + " entries, the LMI " + std::to_string(L.problem.num_scalars());
    return v;
  }
  Controller c = ReconstructObserver(L, x, Split(op.P, op.nw, op.nu, op.nz, op.ny), gp.P.Ts, op.known_input);
  v.gamma_lmi = x[L.gamma.offset];
  v.conditioning = c.cond;
  if (!c.ok) {
    v.why = c.why;
    return v;
  }
  Unscale(sc, c.K);
  v.dob = c.K;
  const lft::StateSpace cl = lft::LftLower(gp.P, v.dob);
  v.spectral_radius = lft::SpectralRadius(cl);
  v.gamma = lft::HinfNorm(cl).value;
  v.ok = v.spectral_radius < 1.0;
  if (!v.ok) v.why = "closed loop unstable";
  return v;
}

}  // namespace hinfdob::synth
