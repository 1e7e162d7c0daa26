// Reports of the commands: JSON documents and human-readable text.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "io/spec.h"
#include "synth/generalized_plant.h"

namespace hinfdob::io {

/// A root as JSON: a number if real, [re, im] otherwise.
nlohmann::json RootJson(const lft::Complex& r);
nlohmann::json RootsJson(const lft::Roots& r);
/// Row-major nested lists.
nlohmann::json MatrixJson(const Eigen::MatrixXd& m);

/// `hinfdob plant --json`: order, poles, baseline_poles, checks, ...
nlohmann::json PlantReportJson(const Spec& spec, const synth::GeneralizedPlant& gp);
/// The same for a terminal.
std::string PlantReportText(const Spec& spec, const synth::GeneralizedPlant& gp);

}  // namespace hinfdob::io
