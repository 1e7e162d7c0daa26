// Output of `hinfdob simulate`: the paper-layout tables, simulation.json, CSV
// time series and the SVG plots (Fig. 14: position error, Fig. 15: d_hat vs d).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/format/staged_dir.h"
#include "io/report/plot.h"
#include "synth/simulation.h"

namespace hinfdob::io {

/// Improvement ratios as the paper quotes them: baseline / controller for the
/// max positive error, the max negative error (magnitudes) and the mean |error|.
struct Ratios {
  double pos = 0.0, neg = 0.0, mean = 0.0;
};
Ratios Improvement(const synth::StageMetrics& reference, const synth::StageMetrics& better);

/// The paper's H-inf-vs-baseline ratios (Table II against stage 1/2), for the report.
inline constexpr Ratios kPaperHinfVsBaselineConstant{4.75, 4.18, 6.89};
inline constexpr Ratios kPaperHinfVsBaselinePeriodic{4.83, 4.18, 6.89};

/// One stage's metrics as simulation.json writes them (null numbers and
/// "not_run" for a loop that was not simulated).
nlohmann::json StageJson(const synth::StageMetrics& m);

/// What the plots and tables name: the spec and its channel ("velocity", "z", ...).
struct SimulationLabels {
  std::string spec_name, channel = "velocity";
};

nlohmann::json SimulationJson(const synth::SimulationResult& r, const synth::SimulationOptions& o);
/// The text tables; a loop that was not simulated says why in its column, the
/// paper's Table II row only with simulation.reference "paper".
std::string SimulationTables(const synth::SimulationResult& r, const synth::SimulationOptions& o);
/// The time traces: position_error, d_hat (against d) and u_e, one panel per
/// scenario (position_error and u_e only when a loop was simulated).
std::vector<Figure> SimulationFigures(const synth::SimulationResult& r, const SimulationLabels& labels);
/// simulation.json, <scenario>.csv and the figures' SVGs into `out`.
void WriteSimulation(const StagedDir& out, const synth::SimulationResult& r, const synth::SimulationOptions& o,
                     const SimulationLabels& labels);

}  // namespace hinfdob::io
