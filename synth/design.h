// Designing a DOB in one call: checks -> synthesis -> parts -> float32
// acceptance -> analysis. Every command that designs a DOB (synth, sweep,
// simulate without a result) goes through DesignDob; none repeats a step.
#pragma once

#include <optional>
#include <string>

#include "lft/modal_form.h"
#include "synth/dob_analysis.h"
#include "synth/dob_parts.h"
#include "synth/float32_check.h"
#include "synth/generalized_plant.h"
#include "synth/header_plan.h"
#include "synth/hinf_synthesis.h"
#include "synth/options.h"
#include "synth/robustness.h"
#include "synth/warnings.h"

namespace hinfdob::synth {

struct DesignOptions {
  bool analyze = true;  ///< margins and bandwidths (off for simulate, which has its own loops)
  /// With a family: the H-inf DOB's velocity loop on it (DobDesign::robust_hinf),
  /// what result.json's robust.hinf and `check`'s robust.hinf.* metrics hold.
  std::optional<Uncertainty> robustness;
  /// With export options: the header's plan (DobDesign::header), checked with the design.
  std::optional<ExportOptions> header;
  /// The design alone: no analysis, robustness or header plan.
  static DesignOptions DesignOnly() {
    DesignOptions o;
    o.analyze = false;
    return o;
  }
};

/// How fast and how large the DOB itself is (result.json's conditioning.dob_*).
struct DobSize {
  double spectral_radius = 0.0;
  double fastest_pole_rad_s = 0.0;  ///< natural frequency |ln p| / Ts of its fastest pole
  double peak_gain = 0.0;           ///< ||D||_inf (+inf when not finite)
};
DobSize SizeOf(const lft::StateSpace& dob);

enum class DesignStatus {
  kNotRun,           ///< DesignDob was not called
  kOk,
  kNotStabilizable,  ///< the generalized plant is not stabilizable from d_hat
  kNotDetectable,    ///< ... or not detectable from [u_e, y_m]
  kSynthesisFailed,  ///< SynthesizeDob gave no verified DOB (message: its reason)
  kFloat32Rejected,  ///< the float32-rounded DOB fails Float32Check::Accepted
  kTooLarge,         ///< the SDP would not fit in synthesis.memory_limit_mib: nothing was solved
};

/// "ok", "not_stabilizable", ...: for reports.
const char* ToString(DesignStatus s);

struct DobDesign {
  DesignStatus status = DesignStatus::kNotRun;
  std::string message;  ///< one line for the user when status != kOk
  GeneralizedPlant gp;
  SynthesisResult synthesis;
  DobParts parts;
  /// ||Wd||_inf: the closed-loop norm with D = 0, the bound every DOB must beat.
  double gamma_baseline = 0.0;
  lft::ModalRealization modal;  ///< the realization the flight code runs
  Float32Check float32;
  DobLoops loops;
  DobAnalysis analysis;  ///< with options.analyze
  bool analyzed = false;  ///< analysis (and warnings) were computed
  DobSize size;           ///< of synthesis.dob
  std::optional<LoopRobustness> robust_hinf;  ///< with options.robustness
  std::optional<HeaderPlan> header;           ///< with options.header
  /// What a reviewer should know about the verified design (AnalysisWarnings; with options.analyze).
  DesignWarnings warnings;
  double plant_s = 0.0, analysis_s = 0.0;  ///< wall times; analysis_s covers the float32 check too

  bool ok() const { return status == DesignStatus::kOk; }
};

/// Thresholds of AnalysisWarnings (docs/warnings.md): the classical margins a
/// flight loop is asked to keep (6 dB, 30 deg), a disk margin that keeps at
/// least half of the baseline's, and a DC bias of d_hat beyond the +-1 dB band.
inline constexpr double kWarnGainMarginDb = 6.0;
inline constexpr double kWarnPhaseMarginDeg = 30.0;
inline constexpr double kWarnDiskMarginFraction = 0.5;
inline constexpr double kWarnDcBiasDb = kBandDb;

/// The warnings of a verified design's analysis: "dc_bias", "low_gain_margin",
/// "low_phase_margin", "disk_margin_drop".
DesignWarnings AnalysisWarnings(const DobAnalysis& a);

/// The noise-weight factor k that gives the verified DOB of (plant, baseline,
/// k Wn, Wd) the -3 dB bandwidth target_hz within kBandwidthTargetTol: the
/// bandwidth falls as k grows (a louder noise weight, a slower DOB), so k is
/// bracketed by factors of kBandwidthBracketStep from 1 within
/// [kMinNoiseScale, kMaxNoiseScale] and then bisected in log k. Each trial is a
/// verified synthesis without the lower bound (which does not change the DOB).
inline constexpr double kBandwidthTargetTol = 0.02;
inline constexpr double kBandwidthBracketStep = 4.0;
inline constexpr double kMinNoiseScale = 1e-4, kMaxNoiseScale = 1e4;
inline constexpr int kMaxBandwidthSyntheses = 40;
struct NoiseScaleSearch {
  bool ok = false;
  double factor = 1.0, achieved_hz = 0.0;
  int syntheses = 0;
  /// The bandwidths at the ends of the factors tried (what is reachable), Hz (NaN: none there).
  double reachable_low_hz = 0.0, reachable_high_hz = 0.0;
  std::string message;  ///< why not, when !ok
};
NoiseScaleSearch FindNoiseScale(const DobModels& models, const SynthesisOptions& options, double target_hz);

/// The whole design for the spec's models. Solver trouble and rejected results
/// are returned in status/message, not thrown; exceptions are for broken
/// contracts (as the steps below throw them).
DobDesign DesignDob(const DobModels& models, const SynthesisOptions& options, const DesignOptions& design = {});

}  // namespace hinfdob::synth
