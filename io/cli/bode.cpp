// hinfdob bode: frequency responses and margins of a result.
#include "io/cli/commands.h"

#include <cstdio>
#include <iostream>
#include <string>

#include "io/format/staged_dir.h"
#include "io/report/bode.h"
#include "io/report/report.h"
#include "synth/dob_analysis.h"

namespace hinfdob::cli {

int RunBode(const std::string& result_path, const std::string& out_dir, bool as_json) {
  using namespace hinfdob;
  const LoadedResult l = LoadResult(result_path);
  io::StagedDir out(out_dir, {result_path});
  const synth::DobModels models = l.spec.Models();
  const synth::DobLoops loops = synth::BuildDobLoops(models, l.dob);
  const synth::DobAnalysis an = synth::Analyze(loops);
  const nlohmann::json aj = io::AnalysisJson(an);
  const auto files = io::WriteFigures(out, ".", io::DesignFigures(loops, l.dob, an, l.spec.name));
  out.WriteText("analysis.json", aj.dump(2) + "\n");
  out.Commit();
  if (as_json) {
    std::cout << aj.dump(2) << "\n";
    return kExitOk;
  }
  PrintAnalysis(an);
  std::printf("  wrote                %zu files into %s (CSV + SVG per response, analysis.json)\n", files.size() + 1,
              out_dir.c_str());
  return kExitOk;
}

}  // namespace hinfdob::cli
