// The sections of report.html, one per command, built from the files the command
// writes (result.json, simulation.json, robust.json, sweep.jsonl) so that every
// number on the page is the file's number.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/report/bode.h"
#include "io/report/html.h"

namespace hinfdob::io {

/// synth: provenance, gamma beside the certified lower bound and the LMI gamma,
/// bandwidth, margins with and without the DOB, plant-family robustness,
/// warnings, the design's figures and the header's summary (realization, cost,
/// guard limits, table checks). `spec_file` is named as given (no date, no host).
ReportSection SynthSection(const nlohmann::json& result, const std::vector<FigureFile>& figures,
                           const std::string& spec_file);

/// simulate: the hover metrics of each loop, the improvement ratios and the time traces.
ReportSection SimulationSection(const nlohmann::json& simulation, const std::string& name,
                                const std::vector<Figure>& figures);

/// robust: each controller's robustness in each loop, hover on the family, the mode maps.
ReportSection RobustSection(const nlohmann::json& robust, const std::string& name, const std::vector<Figure>& figures);

/// sweep: the Pareto front (hover labels name each point's weights) and its table.
ReportSection SweepSection(const std::vector<nlohmann::json>& lines, const std::vector<size_t>& front,
                           const std::string& name);

/// identify: the log and signals, the fitted model with its standard deviations,
/// the coherent band, the held-out validation, W_m, and the estimate against the model.
ReportSection IdentifySection(const nlohmann::json& identified, const std::vector<Figure>& figures);

/// The page of one section: its title and the section.
Report SingleReport(const std::string& name, ReportSection section);

}  // namespace hinfdob::io
