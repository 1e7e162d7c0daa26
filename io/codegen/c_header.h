// <name>_dob.h: the DOB for the flight code, float32-safe, fault-guarded,
// every coefficient checked against the model it came from before it is written.
#pragma once

#include <string>
#include <vector>

#include "io/format/spec.h"
#include "lft/modal_form.h"
#include "lft/sos.h"
#include "lft/state_space.h"
#include "synth/dob_parts.h"
#include "synth/float32_check.h"
#include "synth/generalized_plant.h"
#include "synth/header_plan.h"
#include "synth/warnings.h"

namespace hinfdob::io {

/// The plan (synth/header_plan.h) is computed with the design; this file writes it.
using synth::CoefficientArray;
using synth::ExportedPart;
using synth::HeaderPlan;
using synth::kL1TailTol;
using synth::kStateBoundMargin;
using synth::SelfTestInput;

/// synth::PlanHeader with the spec's export options and sample time.
inline HeaderPlan PlanHeader(const Spec& spec, const lft::ModalRealization& modal, const lft::StateSpace& dob,
                             const synth::DobParts& parts) {
  return synth::PlanHeader(spec.export_options, spec.sample_time, modal, dob, parts);
}

/// The header text. Deterministic: the same inputs give the same bytes.
/// Identifiers start with <name>_dob (float) or <name>_dob_f64 (f64 = true,
/// literals "%.17g", for flight computers with a double FPU).
std::string GenerateHeader(const Spec& spec, const HeaderPlan& plan, double gamma, const synth::Float32Check& f32,
                           bool f64 = false);

/// result.json's "header": file names, realization, guard limits, cost and the
/// table checks (errors as fractions of each part's peak gain).
nlohmann::json HeaderJson(const Spec& spec, const HeaderPlan& plan);

/// <name>_dob.c (export.source_file): the translation unit that holds the tables
/// and functions, for firmware that includes the header in several files.
std::string GenerateSource(const Spec& spec, bool f64 = false);

/// "%.9g" of v rounded to float, as a C float literal (always a '.' or exponent, 'f' suffix).
std::string F(double v);

}  // namespace hinfdob::io
