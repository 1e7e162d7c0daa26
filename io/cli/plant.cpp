// hinfdob plant: the generalized plant of a spec and its checks.
#include "io/cli/commands.h"

#include <iostream>
#include <string>

#include "io/format/spec.h"
#include "io/report/report.h"
#include "synth/generalized_plant.h"

namespace hinfdob::cli {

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

}  // namespace hinfdob::cli
