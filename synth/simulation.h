// The paper's hover-in-wind experiment in simulation (section IV, Tables I-II):
// position P loop -> velocity setpoint -> baseline velocity PID -> (DOB) -> G,
// position the integral of velocity, wind as a force at the plant input, white
// noise on the velocity measurement. Three controllers: the baseline alone, the
// conventional DOB of Lee et al. [18] as the paper re-implemented it, and the
// H-inf DOB.
//
//   x[k+1] = x[k] + Ts v[k],  v = G (u_e + d),  y_m = v + n,
//   u = C (-Kp x - y_m),  u_e = u - d_hat,  d_hat = D1 u_e + D2 y_m
//
// The loop is stepped block by block (G, C, the DOB, the position integrator),
// the algebraic loop through the DOB's feedthrough solved at each sample:
// d_hat = (C_D x_D + D1(inf) u + D2(inf) y_m) / (1 + D1(inf)).
#pragma once

#include <string>
#include <vector>

#include "lft/margins.h"
#include "lft/state_space.h"
#include "synth/generalized_plant.h"
#include "synth/options.h"
#include "synth/robustness.h"

namespace hinfdob::synth {

/// Deterministic standard normal samples on every platform: SplitMix64 for the
/// bits (std::normal_distribution differs between standard libraries), Box-Muller.
class GaussianNoise {
 public:
  explicit GaussianNoise(unsigned long long seed) : state_(seed) {}
  double Next();

 private:
  unsigned long long state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// C_eff = C (1 + Kp Ts/(z - 1)): the controller from -y_m to u once the position
/// loop is closed (x = Ts/(z-1) v and the measured v are the same signal up to noise).
lft::StateSpace HoverController(const DobModels& m, double position_gain);

/// The hover loop as one state-space model (lft::Connect): inputs [d, n], outputs
/// [x, d_hat, u_e, y_m]. dob == nullptr: the baseline alone.
lft::StateSpace HoverLoop(const DobModels& m, const lft::StateSpace* dob, double position_gain);

/// The RMS of u_e that white measurement noise of unit standard deviation puts
/// into the hover loop in steady state: ||n -> u_e||_2 (lft::H2Norm); +inf
/// when the hover loop is unstable. dob == nullptr: the baseline alone.
double NoiseActuatorGain(const DobModels& m, const lft::StateSpace* dob, double position_gain);

/// What the conventional DOB's tau is raised until (SimulationOptions::conventional_tuning).
struct ConventionalRequirement {
  ConventionalTuning rule = ConventionalTuning::kDiskMargin;
  double min_disk_alpha = 0.0;    ///< kDiskMargin: the hover loop's disk margin at least this
  Uncertainty family;             ///< kPaper: NewInstabilities on this family must be empty
  LoopRobustness baseline_hover;  ///< kPaper: the baseline's hover loop on `family`
  double max_noise_gain = 0.0;    ///< kPaper: NoiseActuatorGain at most this (the H-inf DOB's)
  static ConventionalRequirement DiskMargin(double alpha);
};
/// The requirement `o` asks for, the H-inf DOB `hinf` the reference.
ConventionalRequirement RequiredConventional(const DobModels& m, const SimulationOptions& o, const lft::StateSpace& hinf,
                                             const Uncertainty& family);

/// The conventional DOB of [18] on this plant: a simplified, invertible nominal
/// model Gn(s) = k / (s (T s + 1)) (k the integrator gain of G, T its DC group
/// delay plus Ts/2 for the sampling) or k / (T s + 1) without integrator,
/// Q(s) = 1 / ((tau s)^2 + 2 tau s + 1), both discretized by Tustin; D1 = -Q,
/// D2 = Q Gn^-1. tau starts at Ts and grows by kTauStep until the hover loop is
/// stable and the requirement holds (o.conventional_tau_s > 0: that tau, as given).
inline constexpr double kTauStep = 1.1;
inline constexpr double kTauMax = 20.0;  ///< seconds: beyond it the design is reported as failed
struct ConventionalDob {
  bool ok = false;
  std::string message;
  ConventionalTuning rule = ConventionalTuning::kDiskMargin;
  double k = 0.0, T = 0.0, tau = 0.0;
  bool integrator = true;
  int tau_steps = 0;
  lft::StateSpace dob;  ///< inputs [u_e, y_m], output d_hat
  lft::LoopMargins margins;
  double noise_gain = 0.0;  ///< NoiseActuatorGain on the hover loop
  /// kPaper: what the DOB destabilizes at the accepted tau (empty) or, when no
  /// tau works, at the last one tried.
  std::vector<std::string> new_instabilities;
  /// kPaper: the first tau of the scan at which each criterion alone held
  /// (0: none up to where the scan stopped): stable wherever the baseline is
  /// on the family, and noise gain at most the H-inf DOB's.
  double tau_family = 0.0, tau_quiet = 0.0;
};
ConventionalDob DesignConventionalDob(const DobModels& m, const SimulationOptions& o, const ConventionalRequirement& req);
/// The kDiskMargin rule with this disk margin.
ConventionalDob DesignConventionalDob(const DobModels& m, const SimulationOptions& o, double min_disk_alpha);
/// The disk margin the conventional DOB is tuned to: conventional_min_disk_alpha
/// when set, else the H-inf DOB's on the hover loop (hinf_hover: its margins).
double RequiredDiskAlpha(const SimulationOptions& o, const lft::LoopMargins& hinf_hover);

/// One controller's run through one scenario.
struct Trace {
  std::vector<double> x, v, y_m, u, d_hat, u_e;
};

/// Runs the loop for d (one value per sample) and noise n (same length).
/// actuator_limit > 0: u_e = sat(u - d_hat) reaches the plant and the DOB's
/// state is updated with that applied u_e (the header's _output/_update form);
/// the trace's u_e is the applied command.
Trace SimulateHover(const DobModels& m, const lft::StateSpace* dob, double position_gain,
                    const std::vector<double>& d, const std::vector<double>& n, double actuator_limit = 0.0);

struct StageMetrics {
  /// false: the loop was not simulated (not_run says why: an unstable loop, a
  /// controller not found); the numbers below are then meaningless.
  bool simulated = false;
  std::string not_run;
  double start_s = 0.0, end_s = 0.0;  ///< wind on .. settled (|x| < band for hold) after the last wind-off
  bool settled = false;               ///< false: the run ended first (end_s = its last sample)
  double mean_abs_error = 0.0, max_neg_error = 0.0, max_pos_error = 0.0;  ///< m
  /// RMS of u_e before the wind (t < wind on): the actuator activity the
  /// measurement noise causes (what makes an aircraft "vibrate").
  double quiet_u_e_rms = 0.0;
};
/// Metrics of x over the stage that starts at wind_on_s and ends when |x| stays
/// below o.settle_band_m for o.settle_hold_s after wind_off_s.
StageMetrics Stage(const Trace& tr, double ts, double wind_on_s, double wind_off_s, const SimulationOptions& o);

struct Scenario {
  std::string name;  ///< "constant" or "periodic"
  std::vector<double> t, d, n;
  double wind_on_s = 0.0, wind_off_s = 0.0;
  Trace baseline, conventional, hinf;
  StageMetrics m_baseline, m_conventional, m_hinf;
};

/// The experiment's two wind inputs (constant, periodic) at sample time ts:
/// name, t, d, n (seeded by o.seed) and the wind times; no traces yet.
std::vector<Scenario> WindScenarios(const SimulationOptions& o, double ts);

/// The two wind scenarios of the experiment (constant, periodic) on truth.plant
/// (the plant simulated) for the baseline, `conventional` and `hinf`. A loop
/// whose hover loop is unstable is not simulated (its metrics say "unstable"),
/// nor is a conventional DOB that was not found (conventional == nullptr).
std::vector<Scenario> RunScenarios(const DobModels& truth, const lft::StateSpace* conventional,
                                   const lft::StateSpace& hinf, const SimulationOptions& o,
                                   const std::string& conventional_missing = "not found");

/// The wind amplitude of the experiment: o.wind_amplitude when set; the paper's
/// with reference "paper"; else the wind that moves the baseline's hover loop
/// kDefaultWindPeakErrorM at worst in the noise-free constant stage (the loop
/// is linear, so one run at unit wind gives it; the actuator limit is left out
/// of that run), negative as in the paper. `how` says which, for the output.
double ResolveWindAmplitude(const DobModels& m, const SimulationOptions& o, std::string* how);

struct SimulationResult {
  double wind_amplitude = 0.0;  ///< the amplitude simulated (ResolveWindAmplitude)
  std::string wind_source;      ///< where it came from, in words
  ConventionalDob conventional;
  ConventionalRequirement requirement;  ///< what the conventional DOB was tuned to
  bool on_true_plant = false;           ///< simulated on a plant other than the design plant
  /// NoiseActuatorGain of the three controllers on the simulated plant.
  double baseline_noise_gain = 0.0, conventional_noise_gain = 0.0, hinf_noise_gain = 0.0;
  lft::LoopMargins hinf_hover_margins, baseline_hover_margins;  ///< at the plant input, position loop closed
  bool hinf_hover_stable = false, baseline_hover_stable = false;
  double hinf_hover_spectral_radius = 0.0, baseline_hover_spectral_radius = 0.0;
  double conventional_hover_spectral_radius = 0.0;
  std::vector<Scenario> scenarios;  ///< constant, periodic
};

/// The whole experiment for the H-inf DOB `hinf` (inputs [u_e, y_m]), designed
/// (as the conventional DOB is tuned) for m.plant, with `family` the plant
/// family of the kPaper rule. true_plant: the plant simulated (and whose
/// margins are reported) instead of m.plant. A conventional DOB that cannot be
/// tuned is reported (conventional.ok false, its message), not thrown: the
/// baseline and the H-inf DOB are simulated all the same.
SimulationResult RunHoverExperiment(const DobModels& m, const lft::StateSpace& hinf, const SimulationOptions& o,
                                    const Uncertainty& family, const lft::StateSpace* true_plant = nullptr);

}  // namespace hinfdob::synth
