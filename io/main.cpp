// hinfdob: H-infinity disturbance-observer design for flight controllers.
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "io/json_path.h"
#include "io/report.h"
#include "io/spec.h"
#include "synth/generalized_plant.h"
#include "lmi/sdp_solver.h"
#include "lmi/sdpa_io.h"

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

int RunSdp(const std::string& path, bool as_json) {
  hinfdob::lmi::SdpProblem p;
  try {
    p = hinfdob::lmi::ReadSdpaFile(path);
  } catch (const hinfdob::lmi::SdpaFormatError& e) {
    throw hinfdob::io::InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw hinfdob::io::InputError(path + ": " + e.what());
  }
  const hinfdob::lmi::IpoptSdpSolver solver;
  const hinfdob::lmi::SdpResult r = solver.Solve(p);
  const nlohmann::json j = hinfdob::io::SdpReportJson(p, r, solver.name());
  if (as_json)
    std::cout << j.dump(2) << "\n";
  else
    std::cout << hinfdob::io::SdpReportText(p, r, solver.name());
  return r.status == hinfdob::lmi::SdpStatus::kOptimal ? kExitOk : kExitUnsolved;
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

  std::string sdp_path;
  bool sdp_json = false;
  CLI::App* sdp = app.add_subcommand("sdp", "Solve an SDP in SDPA sparse format (min c'x, sum x_i F_i - F_0 PSD)");
  sdp->add_option("FILE", sdp_path, "problem file (.dat-s)")->required();
  sdp->add_flag("--json", sdp_json, "print a JSON report");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*plant) return RunPlant(spec_path, as_json);
    if (*sdp) return RunSdp(sdp_path, sdp_json);
  } catch (const hinfdob::io::InputError& e) {
    std::cerr << "hinfdob: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "hinfdob: error: " << e.what() << "\n";
    return kExitUnsolved;
  }
  return kExitBadInput;
}
