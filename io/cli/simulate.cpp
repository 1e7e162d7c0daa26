// hinfdob simulate: the hover-in-wind experiment.
#include "io/cli/commands.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "io/format/json_path.h"
#include "io/format/spec.h"
#include "io/format/staged_dir.h"
#include "io/report/report_sections.h"
#include "io/report/simulation_report.h"
#include "synth/design.h"
#include "synth/simulation.h"

namespace hinfdob::cli {

int RunSimulate(const std::string& spec_path, const std::string& result_path, const std::string& plant_path,
                const std::string& out_dir, bool as_json) {
  using namespace hinfdob;
  const io::Spec spec = io::ParseSpecFile(spec_path);
  const synth::DobModels models = spec.Models();
  std::optional<lft::StateSpace> true_plant = spec.true_plant;
  std::string plant_text = spec.true_plant ? spec_path + ": simulation.true_plant" : "";
  if (!plant_path.empty()) {
    const nlohmann::json doc = io::ParseJsonFile(plant_path);  // its errors name the file
    try {
      true_plant = io::ParsePlantModel(doc, "", spec.sample_time);
    } catch (const io::InputError& e) {
      throw io::InputError(plant_path + ": " + e.what());
    }
    plant_text = plant_path;
  }
  lft::StateSpace dob;
  std::string source;
  std::optional<LoadedResult> loaded;
  if (!result_path.empty()) loaded = LoadResult(result_path);
  io::StagedDir out(out_dir, {spec_path, result_path, plant_path});
  if (loaded) {
    const LoadedResult& l = *loaded;
    for (const char* k : {"sample_time", "plant", "baseline", "weights"})
      if (l.doc["spec"][k] != spec.json[k])
        throw io::InputError(result_path + ": spec." + k + ": differs from " + spec_path +
                             " (the DOB was synthesized for other models)");
    dob = l.dob;
    source = result_path;
  } else {
    const synth::DobDesign d = synth::DesignDob(models, spec.synthesis, synth::DesignOptions::DesignOnly());
    if (d.status == synth::DesignStatus::kTooLarge) throw io::InputError(spec_path + ": " + d.message);
    if (!d.ok()) {
      std::cerr << "hinfdob: " << d.message << "\n";
      return kExitUnsolved;
    }
    dob = d.synthesis.dob;
    char buf[96];
    std::snprintf(buf, sizeof buf, "synthesized now (gamma %.6f)", d.synthesis.gamma);
    source = buf;
  }
  const synth::SimulationResult sim =
      synth::RunHoverExperiment(models, dob, spec.simulation, spec.uncertainty, true_plant ? &*true_plant : nullptr);
  io::WriteSimulation(out, sim, spec.simulation, {spec.name, spec.channel});
  out.WriteText("report.html",
                io::ReportHtml(io::SingleReport(spec.name, io::SimulationSection(io::SimulationJson(sim, spec.simulation),
                                                                                  spec.name,
                                                                                  io::SimulationFigures(sim, {spec.name, spec.channel})))));
  out.Commit();
  // The exit status is about the H-inf DOB: 1 when its hover loop is unstable on the simulated plant.
  const int status = sim.hinf_hover_stable ? kExitOk : kExitUnsolved;
  if (as_json) {
    std::cout << io::SimulationJson(sim, spec.simulation).dump(2) << "\n";
    return status;
  }
  std::printf("hover-in-wind simulation of '%s' (H-inf DOB: %s)\n", spec.name.c_str(), source.c_str());
  if (true_plant)
    std::printf("on the TRUE PLANT of %s (order %d); both DOBs were designed for the spec's plant\n",
                plant_text.c_str(), static_cast<int>(true_plant->order()));
  std::printf("hover loop (position P %.3g closed%s): spectral radius baseline %.6g, H-inf %.6g%s\n",
              spec.simulation.position_gain, true_plant ? ", true plant" : "", sim.baseline_hover_spectral_radius, sim.hinf_hover_spectral_radius,
              sim.hinf_hover_stable ? "" : "  UNSTABLE");
  for (const auto& [name, rho] : {std::pair<const char*, double>{"baseline", sim.baseline_hover_spectral_radius},
                                  {"conventional DOB", sim.conventional_hover_spectral_radius},
                                  {"H-inf DOB", sim.hinf_hover_spectral_radius}})
    if (!std::isnan(rho) && !(rho < 1.0))
      std::printf("  UNSTABLE: the %s's hover loop (spectral radius %.6g): not simulated\n", name, rho);
  std::cout << io::SimulationTables(sim, spec.simulation);
  std::printf("wrote %s/report.html, simulation.json, constant.csv, periodic.csv, position_error.svg, d_hat.svg, u_e.svg\n",
              out_dir.c_str());
  if (status != kExitOk) std::printf("the H-inf DOB's hover loop is UNSTABLE on the simulated plant\n");
  return status;
}

}  // namespace hinfdob::cli
