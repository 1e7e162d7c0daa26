// Bode data (CSV) and plots (SVG) of a DOB in its loop, and the analysis
// figures (margins, bandwidths) as JSON for result.json.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/format/staged_dir.h"
#include "io/report/plot.h"
#include "synth/dob_analysis.h"

namespace hinfdob::io {

/// Points of the Bode grid: log-spaced from kBodeMinHz to Nyquist.
inline constexpr int kBodePoints = 600;
inline constexpr double kBodeMinHz = 1e-3;

/// One figure of a design with its data: `stem`.csv (one header row, frequency in
/// Hz, magnitude in dB, unwrapped phase in degrees; poles.csv: set, re, im, abs)
/// and the Figure that both `stem`.svg and report.html draw.
struct FigureFile {
  std::string stem, csv;
  Figure figure;
};

/// The figures of a DOB in its loop, in the order a reviewer reads them:
/// d_to_dhat (the +-1 dB band and the -3 dB point marked), n_to_dhat (its peak),
/// loop_gain (with and without the DOB, GM and PM marked), sensitivity, dob (D1,
/// D2, Q), gn_inv (Gn^-1 against G^-1), poles (the DOB's and both closed loops'
/// in the z-plane).
std::vector<FigureFile> DesignFigures(const synth::DobLoops& loops, const lft::StateSpace& dob,
                                      const synth::DobAnalysis& analysis, const std::string& name = "");

/// Writes each figure's CSV and SVG into `subdir` of `out` (created); returns the
/// file names written (relative to `out`).
std::vector<std::string> WriteFigures(const StagedDir& out, const std::string& subdir,
                                      const std::vector<FigureFile>& figures);

/// {"baseline": margins, "dob": margins, "bandwidth": {...}}; infinite or
/// missing values are null.
nlohmann::json AnalysisJson(const synth::DobAnalysis& a);

}  // namespace hinfdob::io
