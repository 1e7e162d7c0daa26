// Reports of the commands: JSON documents and human-readable text.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "io/format/spec.h"
#include "lmi/sdp_solver.h"
#include "synth/generalized_plant.h"
#include "synth/robustness.h"

namespace hinfdob::io {

/// A root as JSON: a number if real, [re, im] otherwise.
nlohmann::json RootJson(const lft::Complex& r);
nlohmann::json RootsJson(const lft::Roots& r);
/// Row-major nested lists.
nlohmann::json MatrixJson(const Eigen::MatrixXd& m);

/// `hinfdob plant --json`: order, poles, baseline_poles, checks, ...
nlohmann::json PlantReportJson(const Spec& spec, const synth::GeneralizedPlant& gp);
/// The same for a terminal.
/// One pole as "z   f Hz, damping zeta" (s = ln(z) / Ts): how a user reads a z-domain pole.
std::string PoleInHz(const lft::Complex& p, double ts);

std::string PlantReportText(const Spec& spec, const synth::GeneralizedPlant& gp);

/// A loop's robustness on a plant family as robust.json writes it (and, without
/// the flexible-mode points, result.json's `robust.hinf`).
nlohmann::json LoopRobustnessJson(const synth::LoopRobustness& r, bool with_modes);

/// Whether r holds a strictly feasible x whose objective is worth reporting
/// (optimal, inaccurate, feasible, not run).
bool HasFeasiblePoint(const lmi::SdpResult& r);
/// `hinfdob sdp --json`: status, objective (null without a strictly feasible
/// point), dual_objective and gap (null without a certified pair), reason, x,
/// dimacs, iterations, time_s, ...
nlohmann::json SdpReportJson(const lmi::SdpProblem& p, const lmi::SdpResult& r, const std::string& solver);
std::string SdpReportText(const lmi::SdpProblem& p, const lmi::SdpResult& r, const std::string& solver);

}  // namespace hinfdob::io
