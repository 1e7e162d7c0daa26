// Bode data (CSV) and plots (SVG) of a DOB in its loop, and the analysis
// figures (margins, bandwidths) as JSON for result.json.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/format/staged_dir.h"
#include "synth/dob_analysis.h"

namespace hinfdob::io {

/// Points of the Bode grid: log-spaced from kBodeMinHz to Nyquist.
inline constexpr int kBodePoints = 600;
inline constexpr double kBodeMinHz = 1e-3;

/// Writes into `subdir` of `out` (created): dob.csv/svg (D1, D2), gn_inv.csv/svg
/// (reconstructed Gn^-1 against G^-1), d_to_dhat, n_to_dhat, loop_gain and sensitivity (with and without the DOB). CSV: one
/// header row, frequency in Hz, magnitude in dB, unwrapped phase in degrees.
/// Returns the file names written (relative to `out`).
std::vector<std::string> WriteBode(const StagedDir& out, const std::string& subdir, const synth::DobLoops& loops,
                                   const lft::StateSpace& dob, const std::string& name = "");

/// {"baseline": margins, "dob": margins, "bandwidth": {...}}; infinite or
/// missing values are null.
nlohmann::json AnalysisJson(const synth::DobAnalysis& a);

}  // namespace hinfdob::io
