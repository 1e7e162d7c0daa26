// Designing a DOB in one call: checks -> synthesis -> parts -> float32
// acceptance -> analysis. Every command that designs a DOB (synth, sweep,
// simulate without a result) goes through DesignDob; none repeats a step.
#pragma once

#include <string>

#include "lft/modal_form.h"
#include "synth/dob_analysis.h"
#include "synth/dob_parts.h"
#include "synth/float32_check.h"
#include "synth/generalized_plant.h"
#include "synth/hinf_synthesis.h"
#include "synth/options.h"

namespace hinfdob::synth {

struct DesignOptions {
  bool analyze = true;  ///< margins and bandwidths (off for simulate, which has its own loops)
};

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
  double plant_s = 0.0, analysis_s = 0.0;  ///< wall times; analysis_s covers the float32 check too

  bool ok() const { return status == DesignStatus::kOk; }
};

/// The whole design for the spec's models. Solver trouble and rejected results
/// are returned in status/message, not thrown; exceptions are for broken
/// contracts (as the steps below throw them).
DobDesign DesignDob(const DobModels& models, const SynthesisOptions& options, const DesignOptions& design = {});

}  // namespace hinfdob::synth
