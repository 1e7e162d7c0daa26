// hinfdob sdp and export-sdpa: SDPA files in and out.
#include "io/cli/commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "io/format/json_path.h"
#include "io/format/spec.h"
#include "io/format/staged_dir.h"
#include "io/report/report.h"
#include "lmi/sdp_solver.h"
#include "lmi/sdpa_io.h"
#include "synth/generalized_plant.h"
#include "synth/hinf_synthesis.h"

namespace hinfdob::cli {

int RunSdp(const std::string& path, bool as_json, bool trace) {
  hinfdob::lmi::SdpProblem p;
  try {
    p = hinfdob::lmi::ReadSdpaFile(path);
  } catch (const hinfdob::lmi::SdpaFormatError& e) {
    throw hinfdob::io::InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw hinfdob::io::InputError(path + ": " + e.what());
  }
  hinfdob::lmi::SdpSolverOptions options;
  options.verbose = trace;
  const double need = hinfdob::lmi::EstimateSolverBytes(p);
  if (need > options.memory_limit_bytes)
    throw hinfdob::io::InputError(path + ": problem too large: the solver's dense storage needs about " +
                                  hinfdob::lmi::FormatBytes(need) + " (m = " + std::to_string(p.num_vars()) +
                                  "), above the limit of " + hinfdob::lmi::FormatBytes(options.memory_limit_bytes));
  const hinfdob::lmi::IpoptSdpSolver solver;
  const hinfdob::lmi::SdpResult r = solver.Solve(p, options);
  const nlohmann::json j = hinfdob::io::SdpReportJson(p, r, solver.name());
  if (as_json)
    std::cout << j.dump(2) << "\n";
  else
    std::cout << hinfdob::io::SdpReportText(p, r, solver.name());
  return r.status == hinfdob::lmi::SdpStatus::kOptimal ? kExitOk : kExitUnsolved;
}
int RunExportSdpa(const std::string& spec_path, const std::string& out_file) {
  using namespace hinfdob;
  io::CheckOutputFile(out_file, "--out");
  const io::Spec spec = io::ParseSpecFile(spec_path);
  const auto gp = synth::BuildGeneralizedPlant(spec.Models());
  int gi = -1;
  std::string why;
  const std::optional<synth::Formulation> chosen = synth::ChooseFormulation(gp, spec.synthesis, &why);
  if (!chosen) {
    std::fprintf(stderr, "error: %s: synthesis.formulation \"%s\" does not apply: %s\n", spec_path.c_str(),
                 synth::ToString(spec.synthesis.formulation), why.c_str());
    return kExitUnsolved;
  }
  const synth::Formulation f = *chosen;
  const double need = *synth::EstimateSynthesisBytes(gp, spec.synthesis);
  if (need > spec.synthesis.memory_limit_mib * 1024.0 * 1024.0)
    throw io::InputError(spec_path + ": the LMI's SDP would need about " + lmi::FormatBytes(need) +
                         " to solve, above synthesis.memory_limit_mib; not exported");
  const lmi::SdpProblem p = synth::GammaSdp(gp, f, &gi);
  const std::string comment =
      "hinfdob " HINFDOB_VERSION ": gamma-minimizing LMI of spec '" + spec.name + "' (sha256 " + spec.sha256 +
      ", formulation " + synth::ToString(f) + ")\nminimize c'x = gamma = x_" + std::to_string(gi + 1) +
      " (1-based, SDPA numbering); the other variables are " +
      (f == synth::Formulation::kEstimator  ? "P, W = P L, M of the estimation plant (states of G, Wn, Wd)"
       : f == synth::Formulation::kObserver ? "P, W = P L, M"
                                   : "X, Y, A_hat, B_hat, C_hat, D_hat");
  io::WriteFileAtomically(out_file, lmi::FormatSdpa(p, comment));
  std::printf("wrote %s (m = %d, block sizes", out_file.c_str(), p.num_vars());
  for (int b : p.block_sizes) std::printf(" %d", b);
  std::printf("; gamma is x_%d)\n", gi + 1);
  return kExitOk;
}

}  // namespace hinfdob::cli
