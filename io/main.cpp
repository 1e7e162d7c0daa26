// hinfdob: H-infinity disturbance-observer design for flight controllers.
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "io/json_path.h"
#include "io/report.h"
#include "io/spec.h"
#include "synth/generalized_plant.h"

namespace {

constexpr int kExitOk = 0, kExitUnsolved = 1, kExitBadInput = 2;

int RunPlant(const std::string& spec_path, bool as_json) {
  const hinfdob::io::Spec spec = hinfdob::io::ParseSpecFile(spec_path);
  const auto gp = hinfdob::synth::BuildGeneralizedPlant(spec.Models());
  if (as_json)
    std::cout << hinfdob::io::PlantReportJson(spec, gp).dump(2) << "\n";
  else
    std::cout << hinfdob::io::PlantReportText(spec, gp);
  const auto& c = gp.checks;
  return (c.stabilizable && c.detectable) ? kExitOk : kExitUnsolved;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hinfdob " HINFDOB_VERSION ": H-infinity disturbance observers for flight controllers"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(HINFDOB_VERSION));

  std::string spec_path;
  bool as_json = false;
  CLI::App* plant = app.add_subcommand("plant", "Build and check the DOB generalized plant of a spec");
  plant->add_option("SPEC", spec_path, "spec file (JSON)")->required();
  plant->add_flag("--json", as_json, "print a JSON report");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*plant) return RunPlant(spec_path, as_json);
  } catch (const hinfdob::io::InputError& e) {
    std::cerr << "hinfdob: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "hinfdob: error: " << e.what() << "\n";
    return kExitUnsolved;
  }
  return kExitBadInput;
}
