// Internals shared by the synthesis' translation units (hinf_synthesis.cpp, the
// driver; change_of_variables.cpp and observer_lmi.cpp, one formulation each;
// gamma_path.cpp, the observer forms' coordinate-changing gamma solve;
// synthesis_common.cpp, the helpers all of them use). Not part of the API.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include <Eigen/Dense>

#include "lmi/lmi_model.h"
#include "lmi/sdp_solver.h"
#include "synth/generalized_plant.h"
#include "synth/change_of_variables.h"
#include "synth/hinf_synthesis.h"
#include "synth/observer_lmi.h"
#include "synth/options.h"

namespace hinfdob::synth::internal {

using Eigen::MatrixXd;
using lmi::Expr;

/// kappa values of the change of variables' conditioning step,
/// [Y, kappa I; kappa I, X] >= 0: it keeps |eig(I - XY)| >= kappa^2 - 1, so the
/// factors N, M of I - XY stay invertible. Tried from the most conditioning
/// down to none (kappa = 1 is implied by the main LMI and always feasible).
inline constexpr double kKappas[] = {1.1, 1.01, 1.001, 1.0};
/// Norm bound R on the LMI variables in the balanced coordinates of P. The
/// infimum is approached as the variables grow (docs/design/problem.md), so
/// gamma_min(R) decreases towards it as R grows; too small a bound cuts off the
/// Wd mode at 0.9996 (it needs X ~ 1e5..1e6), too large a one lets the barrier
/// path wander along the unbounded face. 1e7 sits between (docs/benchmarks.md,
/// "Synthesis constants").
inline constexpr double kVariableNormBound = 1e7;
/// The observer LMIs bound the observer gain in P's norm, L^T P L <= this * I
/// (MATLAB's LimitRS idea, as an LMI): without it the gain grows to ~1e3 and
/// D1 gets a zero outside the unit circle (Gn^-1 unstable); it also cuts the
/// recession directions of P (states the DOB knows exactly), which shortens
/// both solves (docs/benchmarks.md).
inline constexpr double kObserverGainBound2 = 1e6;
/// Ipopt iterations per barrier stage of the synthesis solves: the late stages
/// of this problem do not center (cond(H) ~ 1e17), and the next stage at
/// smaller mu gains more than further iterations at this one.
inline constexpr int kStageIterations = 30;
/// Retries of the verification with 10x the backoff before giving up.
inline constexpr int kMaxRetries = 3;
/// The observer forms' gamma solve (ObserverGammaPath) runs on the primal-dual
/// method from CSDP's start and changes state coordinates to P = I whenever P's
/// condition number in the current ones passes kRecoordinateCond, while the
/// certified gap is above kRecoordinateGap; from there it runs to kPathEndGapTol
/// in the last coordinates. In the balanced coordinates the late Newton systems
/// are rounding noise (cond(P) ~ 1e11, the Schur complement's ~ 1e20 at order 44).
inline constexpr double kRecoordinateGap = 1e-3;
inline constexpr double kRecoordinateCond = 1e2;
/// At most this many changes of coordinates (pieces of the path) per solve.
inline constexpr int kMaxPrimalDualPieces = 30;
/// The pieces' floor on Mehrotra's centering exponent
/// (SdpSolverOptions::sigma_exponent_floor). On the observer LMIs the predictor
/// often stops well short of the boundary while the corrector then takes full
/// steps; with SDPT3's floor 1 sigma stays near mu_aff / mu there and mu falls
/// slowly. 1.8 lies inside the range of floors where the random specs need the
/// fewest iterations without stalls (docs/benchmarks.md, "Mehrotra's exponent").
inline constexpr double kSigmaExponentFloor = 1.8;
/// The barrier path (ObserverBarrierPath, where the primal-dual one ends short)
/// changes coordinates at most this many times.
inline constexpr int kMaxRecoordinations = 12;
/// The gap to which the path's end runs: its pair then certifies gamma_min to a
/// few 1e-9 (docs/benchmarks.md, "The path's end on the primal-dual path").
inline constexpr double kPathEndGapTol = 3e-9;
/// The observer LMI's slack mapped by its block congruences agrees with the new
/// coordinates' to rounding (cond(Tr) <= ~1e1 between two changes).
inline constexpr double kCongruenceCheckTol = 1e-7;
/// The conditioning solve's Newton decrement: the analytic center to ~delta^2/2
/// in barrier value, so that the DOB it gives depends on gamma_min and not on
/// the start point (the solver's default 0.5 leaves 1e-8 relative in gamma).
inline constexpr double kConditioningDelta = 1e-4;

// The gamma I blocks of a bounded-real LMI: gamma a new variable (no gamma_fixed) or the constant.
struct GammaBlocks {
  Expr w, z;
};
GammaBlocks MakeGammaBlocks(lmi::LmiProblem& lmi, std::optional<double> gamma_fixed, int nw, int nz,
                            lmi::Variable* gamma);
Expr ScaledIdentity(double r, int n);
/// ||G|| <= r as [r I, G; G^T, r I] >= 0.
void AddNormBound(lmi::LmiProblem& lmi, const Expr& G, double r, const std::string& name);

struct PlantParts {
  MatrixXd A, B1, B2, C1, C2, D11, D12, D21, D22;
};
PlantParts Split(const lft::StateSpace& P, const Channels& ch);
/// sigma_max / sigma_min (+inf for a singular matrix).
double Cond(const MatrixXd& m);

struct Controller {
  lft::StateSpace K;  // loop-shifted: inputs y (with D22), output u
  Conditioning cond;
  double shift_rcond = 1.0;
  bool ok = false;
  std::string why;
};

/// The synthesis solves' options from the user's (tolerances, budgets, bounds, tracing).
lmi::SdpSolverOptions SolverOptions(const SynthesisOptions& o);
/// "SDP <status> (<message>; max DIMACS error e, k iterations)".
std::string Describe(const lmi::SdpResult& r);
/// A strictly feasible primal point (the LMIs hold with margin) is usable whatever
/// the dual side reached; infeasible, unbounded and point-less outcomes are not.
bool PrimalUsable(const lmi::SdpProblem& p, const lmi::SdpResult& r);

// Signal scaling of the measurements and the control (free: the DOB absorbs it):
// y_i <- y_i / ||row i of [C2 D21 D22]||, u <- u / ||[B2; D12]||; it makes the
// result far less dependent on the plant's realization.
struct ScaledPlant {
  GeneralizedPlant gp;
  Eigen::VectorXd sy;
  double su = 1.0;
};
ScaledPlant ScaleSignals(const GeneralizedPlant& in);
/// u = su K~ (Sy y): the DOB of the original plant from that of the scaled one.
void Unscale(const ScaledPlant& sc, lft::StateSpace& K);

// The plant an observer-form LMI is built on, its channel layout, and the input
// the observer takes besides y without estimating it (the estimator form's u_e;
// none for P).
struct ObserverPlant {
  lft::StateSpace P;
  Channels ch;
  MatrixXd known_input;
};
/// kEstimator: GeneralizedPlant::estimation without its u_e column (layout
/// nw = 2, nu = 1, nz = 1, ny = 1); otherwise P itself.
ObserverPlant ObserverPlantOf(const GeneralizedPlant& gp, Formulation formulation);

// What SynthesizeScaled needs of a formulation: the gamma-minimizing SDP, and a
// controller from the SDP at a fixed gamma (analytic center: the conditioning
// step) or from the gamma_min point.
struct FormulationSolver {
  // The gamma solve; sets *sdp to the problem its result's points belong to.
  std::function<lmi::SdpResult(lmi::SdpProblem* sdp)> solve_gamma;
  int gamma_offset = 0;
  // Conditioning solves at gamma_used from x_start; sets *solve; ok controller or why not.
  std::function<Controller(double gamma_used, const Eigen::VectorXd& x_start, lmi::SdpResult* solve)> condition;
  std::function<Controller(const Eigen::VectorXd& x_min)> at_min;
};

/// Rebuilds (Ak, Bk, Ck, Dk) of the change of variables from the LMI variables
/// and applies the loop shift.
Controller Reconstruct(const SynthesisLmi& L, const Eigen::VectorXd& x, const PlantParts& s, double ts);
/// The observer controller (BuildObserverLmi) from the LMI's P, W, M: no loop
/// shift (it is built for the plant with D22), but (D12 - M D22) must be
/// invertible. T (optional): the plant is in coordinates x = T x~; cond(P) and
/// |L| are reported in the original ones (P = T^-T P~ T^-1, L = T L~), the DOB is the same.
Controller ReconstructObserver(const ObserverLmi& L, const Eigen::VectorXd& x, const PlantParts& s, double ts,
                               const MatrixXd& known_input = MatrixXd(), const MatrixXd& T = MatrixXd());

// An ObserverPlant in state coordinates x = T x~ (A~ = T^-1 A T, B~ = T^-1 B,
// C~ = C T), and its LMI with the variable bounds kept on the original
// coordinates' P and W (BuildObserverLmi's T): a congruence of every block, so
// the same problem, the same central path and the same analytic centers; only
// the numbers differ.
struct Coordinates {
  ObserverPlant plant;
  MatrixXd T;
};
Coordinates Recoordinate(const Coordinates& c, const MatrixXd& Tr, const MatrixXd& Tr_inv);
ObserverLmi CoordinateLmi(const Coordinates& c, std::optional<double> gamma_fixed = std::nullopt);

/// The gamma solve of an observer form on a path that changes state coordinates
/// (kRecoordinateCond, kRecoordinateGap): the primal-dual path, and where it ends
/// short of optimal the barrier path afresh (the better result); a caller
/// counting stages (so.max_stages >= 0) gets the barrier path. Result points
/// (x, stage_x: the path's strictly feasible iterates) are in the coordinates
/// *final_coords, whose LMI is *final_sdp.
lmi::SdpResult ObserverGammaPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                 const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                 lmi::SdpProblem* final_sdp);
/// The primal-dual path alone: Nesterov-Todd iterations (no solver box: the LMI
/// bounds P, W and M), the iterate (x, X, Z) mapped at each change of coordinates.
lmi::SdpResult ObserverPrimalDualPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                      const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                      lmi::SdpProblem* final_sdp);
/// The barrier path alone: phase I, long-step barrier stages with a change of
/// coordinates at each center while the gap is above kRecoordinateGap, and its
/// end on the primal-dual method from the last center.
lmi::SdpResult ObserverBarrierPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                   const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                   lmi::SdpProblem* final_sdp);
/// An iterate of the observer LMI `from` (coordinates T) mapped to the same
/// LMI in coordinates T Tr (`to`, x_to the mapped x) by each block's congruence;
/// false when the layout is not BuildObserverLmi's (bounded).
bool MapObserverIterate(const lmi::SdpProblem& from, const lmi::SdpIterate& it, const lmi::SdpProblem& to,
                        const Eigen::VectorXd& x_to, const MatrixXd& Tr, const MatrixXd& Tr_inv, const Channels& ch,
                        lmi::SdpIterate* out);
/// x of an observer LMI mapped to coordinates T Tr (P~ = Tr^T P Tr, W~ = Tr^T W).
Eigen::VectorXd MapObserverPoint(const ObserverLmi& L, const Eigen::VectorXd& x, const MatrixXd& Tr);

/// The observer forms ("estimator", "observer") and the change of variables, as
/// SynthesizeScaled uses them.
FormulationSolver ObserverFormulation(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                const lmi::SdpSolverOptions& so);
FormulationSolver ChangeOfVariablesFormulation(const lft::StateSpace& P, const PlantParts& s,
                                         const lmi::IpoptSdpSolver& solver, const lmi::SdpSolverOptions& so);

}  // namespace hinfdob::synth::internal
