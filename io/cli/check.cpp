// hinfdob check: a result against a regression baseline.
#include "io/cli/commands.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "io/format/json_path.h"
#include "io/report/check.h"

namespace hinfdob::cli {

int RunCheck(const std::string& result_path, const std::string& baseline, const std::string& write_baseline) {
  using namespace hinfdob;
  const nlohmann::json result = io::ParseJsonFile(result_path);
  if (!write_baseline.empty()) {
    const nlohmann::json b = io::WriteBaselineJson(result);
    io::ParseBaseline(b, write_baseline);  // what we write must read back
    const std::string tmp = write_baseline + ".tmp";
    {
      std::ofstream f(tmp);
      f << b.dump(2) << "\n";
      if (!f) throw std::runtime_error("cannot write " + write_baseline);
    }
    std::filesystem::rename(tmp, write_baseline);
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
