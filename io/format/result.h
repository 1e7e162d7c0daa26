// result.json of `hinfdob synth`: the keys users and tests rely on.
#pragma once

#include <nlohmann/json.hpp>

#include "io/format/spec.h"
#include "synth/dob_parts.h"
#include "synth/design.h"
#include "synth/header_plan.h"
#include "synth/hinf_synthesis.h"

namespace hinfdob::io {

struct Timing {
  /// lower_bound_s overlaps solve_s (a second thread); analysis_s is the
  /// float32 check, margins and bandwidth after the synthesis; total_s is the
  /// wall time from parsing to the end of the analysis.
  double parse_s = 0, plant_s = 0, solve_s = 0, verify_s = 0, lower_bound_s = 0, analysis_s = 0, total_s = 0;
};

/// Every warning of a design: the analysis' (DobDesign::warnings), then the
/// header plan's (tables left out, the default input limit) when there is one.
synth::DesignWarnings AllWarnings(const synth::DobDesign& d, const synth::HeaderPlan* plan);

/// result.json, the one writer (synth's result, sweep's points take its parts):
/// the synthesis, the parts, the DOB's size, the float32 check, the analysis
/// (when d.analyzed), robust.hinf (when d.robust_hinf), the header's summary
/// (when plan), AllWarnings, timing, provenance and the spec itself.
nlohmann::json ResultJson(const Spec& spec, const synth::DobDesign& d, const synth::HeaderPlan* plan, const Timing& t);

/// The lower bound's certificate as CSV: k, the disturbance (n', d'), the open
/// loop's z, u_e, y_m (u_e, y_m zero to rounding). Written as DIR/lower_bound.csv.
std::string LowerBoundCsv(const synth::ZeroOutputBound& b);

/// Model description: num/den (descending z), zeros, poles, gain, stable, proper.
nlohmann::json SisoJson(const synth::SisoPart& p);

/// result.json's "warnings": [{"code", "message", "value"}] (value null without a number).
nlohmann::json WarningsJson(const synth::DesignWarnings& w);

/// The DOB state space back from result.json["dob"] (for bode/check/simulate),
/// checked as input: two inputs (u_e, y_m), one output, A n x n with n at most
/// kMaxDobOrder, every entry finite and at most kMaxDobEntry in magnitude, and
/// the sample time equal to `sample_time` (the spec's). Errors are InputError
/// "<source>: dob...: <what>".
lft::StateSpace DobFromResult(const nlohmann::json& result, const std::string& source, double sample_time);
/// The generalized plant's largest order (four models at the spec's limit) and
/// a magnitude far above any synthesized DOB's entries (the example's largest
/// is ~30) that keeps every sum and product of the analysis finite.
constexpr int kMaxDobOrder = 4 * kMaxModelOrder;
constexpr double kMaxDobEntry = 1e100;

}  // namespace hinfdob::io
