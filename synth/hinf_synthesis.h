// Discrete-time H-infinity synthesis of the full-order DOB by LMI: the choice of
// formulation (the estimator and observer forms, observer_lmi.h; the change of
// variables, change_of_variables.h), the gamma solve, a conditioning step,
// controller reconstruction and independent verification, and its result.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lft/state_space.h"
#include "lmi/sdp_solver.h"
#include "synth/generalized_plant.h"
#include "synth/lower_bound.h"
#include "synth/options.h"

namespace hinfdob::synth {

/// True when GeneralizedPlant::estimation is usable (d_hat moves no state, u_e
/// reaches no output directly); `why` otherwise.
bool IsEstimationForm(const GeneralizedPlant& gp, std::string* why = nullptr);

/// The formulation SynthesizeDob solves for this plant: kEstimator, kObserver
/// or kChangeOfVariables (kAuto picks the first that applies: IsEstimationForm,
/// then IsOutputEstimation). std::nullopt, with `why`, when the one asked for
/// does not apply.
std::optional<Formulation> ChooseFormulation(const GeneralizedPlant& gp, const SynthesisOptions& options,
                                             std::string* why = nullptr);

/// Condition numbers of the solution the controller came from. NaN where the
/// formulation has no such matrix (X, Y for the observer form; P, L, M for the
/// change of variables).
struct Conditioning {
  double cond_X = 0.0, cond_Y = 0.0, cond_I_minus_XY = 0.0;
  double norm_X = 0.0, norm_Y = 0.0;
  double cond_P = 0.0, norm_L = 0.0, norm_M = 0.0;  ///< observer form: P, L = P^-1 W, M
  double kappa = 1.0;    ///< [Y, kappa I; kappa I, X] >= 0 was imposed (1 = none)
  double backoff = 0.0;  ///< relative backoff from gamma_min actually used
};

/// How a synthesis ended; only kVerified carries a usable DOB.
enum class SynthesisStatus {
  kNotRun,                  ///< SynthesizeDob was not called
  kVerified,                ///< the DOB's closed loop is stable and its norm within verify_tolerance of the LMI's gamma
  kFormulationInapplicable, ///< the formulation asked for does not apply to this plant
  kGammaSolveFailed,        ///< the gamma minimization gave no usable point
  kReconstructionFailed,    ///< no controller could be rebuilt from the LMI's point
  kClosedLoopUnstable,      ///< the rebuilt DOB destabilizes the loop (after every retry)
  kVerificationFailed,      ///< its verified norm exceeds the LMI's gamma (after every retry)
  kTooLarge,                ///< the SDP would need more than memory_limit_mib: nothing was solved
};
/// "not_run", "verified", ...: for reports.
const char* ToString(SynthesisStatus s);

/// Bytes the SDP solver would allocate for the gamma solve of gp in the
/// formulation the options choose (lmi::EstimateSolverBytes of its shape,
/// computed from the dimensions without building the LMI), or nullopt when no
/// formulation applies.
std::optional<double> EstimateSynthesisBytes(const GeneralizedPlant& gp, const SynthesisOptions& options);

struct SynthesisResult {
  SynthesisStatus status = SynthesisStatus::kNotRun;
  bool ok() const { return status == SynthesisStatus::kVerified; }
  Formulation formulation = Formulation::kAuto;  ///< the one solved (never kAuto once run)
  std::string message;             ///< what failed, with solver status and residuals
  lft::StateSpace dob;             ///< D = [D1 D2]: inputs [u_e, y_m], output d_hat (loop-shifted)
  double gamma = 0.0;              ///< verified closed-loop H-inf norm of `dob`
  double gamma_peak_w = 0.0;       ///< rad/s where it peaks
  double gamma_lmi = 0.0;          ///< the LMI's gamma at the point the controller came from
  double gamma_min_lmi = 0.0;      ///< the gamma-minimizing solve's objective
  bool gamma_min_certified = false;  ///< its pair met the SDP solver's (inaccurate) accuracy
  std::optional<double> gamma_lower_bound;  ///< a certified (positive) lower bound on gamma_opt, when one was found
  /// "finite_horizon_zero_output" (lower_bound.h), or "pointwise_parrott"
  /// (PointwiseLowerBound) when that fails
  std::string gamma_lower_bound_method;
  ZeroOutputBound lower_bound;     ///< the certificate (ok = false: why it failed)
  double closed_loop_spectral_radius = 0.0;
  bool closed_loop_stable = false;
  double loop_shift_rcond = 1.0;   ///< 1/cond(I + D22 D_K)
  Conditioning conditioning;
  lmi::SdpResult gamma_solve, conditioning_solve;
  int retries = 0;
  double time_solve_s = 0.0, time_verify_s = 0.0;
};

/// Synthesizes the DOB for the generalized plant (GeneralizedPlant::P).
/// Never returns ok for a DOB whose verified norm exceeds gamma_lmi by more
/// than options.verify_tolerance (it retries with 10x the backoff first).
SynthesisResult SynthesizeDob(const GeneralizedPlant& gp, const SynthesisOptions& options);

/// The gamma-minimizing SDP exactly as SynthesizeDob solves it (for export-sdpa)
/// in `formulation` ("auto": ChooseFormulation with default options), and the
/// index of gamma among its variables (0-based). Throws std::invalid_argument
/// for "observer" on a plant it does not apply to.
lmi::SdpProblem GammaSdp(const GeneralizedPlant& gp, Formulation formulation, int* gamma_index,
                         bool bounded = true);

/// A DOB from a point x of GammaSdp(gp, formulation, ..., false) with formulation
/// "observer" or "estimator" (another solver's
/// solution, e.g. CSDP's on the exported file), verified as SynthesizeDob
/// verifies its own: reconstruction, closed loop with gp.P, spectral radius and
/// H-inf norm. For comparing solvers on the same LMI.
struct PointVerification {
  bool ok = false;
  std::string why;
  lft::StateSpace dob;
  double gamma_lmi = 0.0, gamma = 0.0, spectral_radius = 0.0;
  Conditioning conditioning;
};
PointVerification VerifyObserverPoint(const GeneralizedPlant& gp, const Eigen::VectorXd& x,
                                      Formulation formulation = Formulation::kObserver);


}  // namespace hinfdob::synth
