// Options of the DOB synthesis (the spec's "synthesis" object; docs/spec.md documents them).
#pragma once

#include <string>

namespace hinfdob::synth {

/// Which LMI the synthesis solves (SynthesisOptions::formulation).
enum class Formulation {
  kAuto,               ///< the first of the three below that applies
  kEstimator,          ///< the observer LMI of the DOB's open-loop estimation problem
  kObserver,           ///< the observer LMI of the full generalized plant
  kChangeOfVariables,  ///< the general full-order change-of-variables LMI
};
/// "auto", "estimator", "observer", "change_of_variables": the spec's and result.json's names.
const char* ToString(Formulation f);
/// The inverse of ToString; false for any other text.
bool ParseFormulation(const std::string& text, Formulation* f);

struct SynthesisOptions {
  /// Relative accuracy on gamma of the gamma-minimizing LMI solve.
  double tolerance = 1e-4;
  /// Conditioning step: re-solve at gamma = (1 + backoff) * gamma_min, with an
  /// objective that keeps the controller well conditioned. 0 disables it.
  double backoff = 1e-3;
  /// Accepted excess of the verified (frequency-domain) norm over the LMI's gamma,
  /// relative. Beyond it synthesis fails rather than export an unverified DOB.
  double verify_tolerance = 1e-6;
  /// Which LMI: "estimator" (the observer LMI of GeneralizedPlant::estimation,
  /// the DOB problem without the baseline's states), "observer" (the observer
  /// LMI of the full P, an output-estimation problem), "change_of_variables"
  /// (the general full-order form), or "auto" (the first that applies).
  Formulation formulation = Formulation::kAuto;
  /// Longest horizon (samples) of the zero-output lower bound (lower_bound.h);
  /// its dense step costs O(k^3): about 0.2 s at 768. 0: no lower bound.
  int lower_bound_max_horizon = 768;
  /// Solver limits.
  int max_iterations = 500;
  double time_limit_s = 300.0;
  /// Synthesis refuses, before building its LMI, a plant whose SDP's dense
  /// storage (EstimateSynthesisBytes) is above this many MiB. 2048: a shared
  /// 2-core build machine or a laptop; the example needs ~1 MiB, generalized
  /// order 44 about 100.
  double memory_limit_mib = 2048.0;
  /// > 0: synth scales the noise weight so that the verified DOB's d -> d_hat
  /// -3 dB bandwidth is this (Hz) within kBandwidthTargetTol (FindNoiseScale).
  double target_bandwidth_hz = 0.0;
  /// One line per barrier stage of every SDP solve on stderr. Not a spec key:
  /// the command line sets it (`synth --trace-sdp`, or HINFDOB_SDP_TRACE=1).
  bool trace = false;

  /// Throws std::invalid_argument("<key>: <reason>") naming the bad field.
  void Validate() const;
};

/// Options of the generated C header (the spec's "export" object).
struct ExportOptions {
  bool double_precision = false;  ///< also emit a double-precision variant of the header
  int self_test_samples = 32;     ///< length of the self-test vectors in the header
  /// The fault guard's input range: |u|, |u_e| <= input_limit_u and |y_m| <=
  /// input_limit_y, in the signals' own units ("input_limit": a number for both,
  /// or {"u": .., "y_m": ..}). The default lies beyond any normalized actuator
  /// command and any velocity in m/s, and far enough below float32's 3.4e38
  /// that the bounded state cannot overflow; set it to the sensor's and the
  /// mixer's real range to catch corrupt finite samples too.
  double input_limit_u = kDefaultInputLimit, input_limit_y = kDefaultInputLimit;
  static constexpr double kDefaultInputLimit = 1e4;
  bool input_limit_given = false;  ///< "input_limit" is in the spec (else the default, and a warning)
  bool source_file = false;       ///< also write <name>_dob.c, the one TU with the tables
  /// Which SOS tables the header holds ("tables": a subset of "D1", "D2", "Q",
  /// "Gn_inv"); a table that misses its float32 check is left out all the same.
  bool table_d1 = true, table_d2 = true, table_q = true, table_gn_inv = true;
  /// The fault guard's rejected-sample run: after this many rejected samples
  /// in a row the DOB stops correcting (d_hat 0, inactive) instead of holding
  /// a stale estimate. 0: kDefaultMaxRejectedS worth of samples.
  int max_rejected_samples = 0;
  static constexpr double kDefaultMaxRejectedS = 0.1;
  /// Re-engaging after inactivity, the estimate fades in linearly over this
  /// many samples from the steady state of the first valid inputs. 0:
  /// kDefaultReengageS worth of samples.
  int reengage_samples = 0;
  static constexpr double kDefaultReengageS = 0.5;
  /// The run and the fade at sample time ts (the defaults resolved, at least 1).
  int MaxRejected(double ts) const;
  int Reengage(double ts) const;
  void Validate() const;          ///< throws std::invalid_argument("<key>: <reason>")
};


/// How the conventional DOB's tau is chosen (SimulationOptions::conventional_tuning).
enum class ConventionalTuning {
  /// As the paper tuned it in flight: tau is raised until the DOB makes no plant
  /// of the family unstable that the baseline flies on, and the measurement
  /// noise puts no more RMS into u_e than with the H-inf DOB.
  kPaper,
  /// tau is raised until the hover loop's disk margin reaches the H-inf DOB's
  /// (or conventional_min_disk_alpha): the two DOBs at equal nominal robustness.
  kDiskMargin,
};
/// "paper", "disk_margin".
const char* ToString(ConventionalTuning t);
bool ParseConventionalTuning(const std::string& text, ConventionalTuning* t);

/// The hover-in-wind experiment (the spec's "simulation" object; paper section IV).
struct SimulationOptions {
  /// Position P gain (m/s per m), PX4's MPC_XY_P: v_sp = -position_gain * x.
  double position_gain = 0.95;
  /// Wind force at the plant input while the fans are on, in the units of the
  /// controller output u. 0 (the default): derived for the spec by
  /// ResolveWindAmplitude (the wind that moves the baseline kDefaultWindPeakErrorM
  /// at worst in the constant stage); with reference "paper", the paper's -0.063.
  double wind_amplitude = 0.0;
  /// "reference": "paper": the spec reproduces the letter's experiment (its
  /// wind amplitude by default, its Table II ratios shown beside ours).
  bool reference_paper = false;
  /// Standard deviation of the white noise on the velocity measurement (m/s).
  double noise_std = 0.01;
  /// Seed of the noise (SplitMix64 + Box-Muller: the same series on every platform).
  long long seed = 1;
  /// Constant wind: on for constant_duration_s. Periodic wind: on and off every
  /// periodic_half_period_s, periodic_cycles times.
  double constant_duration_s = 30.0;
  double periodic_half_period_s = 10.0;
  int periodic_cycles = 3;
  /// Quiet hover before the wind and time allowed to settle after it.
  double lead_in_s = 5.0, settle_s = 60.0;
  /// A stage ends when |error| stays below settle_band_m for settle_hold_s after
  /// the last wind-off (paper: "position error less than 1 cm").
  double settle_band_m = 0.01, settle_hold_s = 1.0;
  /// The rule that tunes the conventional DOB's tau.
  ConventionalTuning conventional_tuning = ConventionalTuning::kPaper;
  /// kDiskMargin: the conventional DOB's tau is raised from small until the hover loop is
  /// stable with at least this symmetric disk margin (alpha 0.5: +-4.4 dB, +-28 deg).
  /// 0 (the default): the H-inf DOB's own hover-loop disk margin, so that both
  /// DOBs are compared at equal robustness.
  double conventional_min_disk_alpha = 0.0;
  /// > 0: use this tau (seconds) for the conventional DOB instead of tuning it.
  double conventional_tau_s = 0.0;
  /// > 0: the actuator saturates at +-actuator_limit (the plant gets
  /// sat(u - d_hat) + d) and the DOBs run in the header's two-phase form: d_hat
  /// from the state, then the state updated with the command actually applied.
  /// 0: no limit.
  double actuator_limit = 0.0;

  /// The paper's wind force (normalized thrust): with it the example's baseline
  /// errs about 0.6 m at worst in the constant stage, as in its Tables I and II.
  static constexpr double kPaperWindAmplitude = -0.063;
  /// The derived default: the wind that moves the baseline this far (m) at worst
  /// in the constant stage (the paper's experiment on the example: 0.6 m).
  static constexpr double kDefaultWindPeakErrorM = 0.5;
  void Validate() const;  ///< throws std::invalid_argument("<key>: <reason>")
  /// Samples of the longer of the two stages (lead-in, wind, settling) at
  /// sample time ts.
  double StageSamples(double ts) const;
  /// The most samples a stage may have: every sample keeps about 30 doubles
  /// (inputs and the three loops' signals), so 2e6 is ~0.5 GB (6.7 hours of
  /// flight at the example's 83 Hz).
  static constexpr double kMaxStageSamples = 2e6;
};

}  // namespace hinfdob::synth
