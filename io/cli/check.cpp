// hinfdob check: a result against a regression baseline.
#include "io/cli/commands.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "io/format/json_path.h"
#include "io/format/staged_dir.h"
#include "io/report/check.h"

namespace hinfdob::cli {

int RunCheck(const std::string& result_path, const std::string& baseline, const std::string& write_baseline) {
  using namespace hinfdob;
  if (!write_baseline.empty()) io::CheckOutputFile(write_baseline, "--write-baseline", {result_path, baseline});
  const nlohmann::json result = io::ParseJsonFile(result_path);
  if (!write_baseline.empty()) {
    nlohmann::json b;
    try {
      b = io::WriteBaselineJson(result);
    } catch (const io::InputError& e) {
      throw io::InputError(result_path + ": " + e.what());
    }
    io::ParseBaseline(b, write_baseline);  // what we write must read back
    io::WriteFileAtomically(write_baseline, b.dump(2) + "\n");
    std::printf("wrote %s (%zu metrics)\n", write_baseline.c_str(), b["metrics"].size());
    if (baseline.empty()) return kExitOk;
  }
  const nlohmann::json bdoc = io::ParseJsonFile(baseline);
  std::vector<io::Bound> bounds;
  try {
    bounds = io::ParseBaseline(bdoc, baseline);
  } catch (const io::InputError& e) {
    throw io::InputError(baseline + ": " + e.what());
  }
  const auto rows = io::CheckResult(result, bounds);
  std::cout << io::FormatCheckTable(rows);
  for (const auto& r : rows)
    if (!r.ok) return kExitUnsolved;
  return kExitOk;
}

}  // namespace hinfdob::cli
