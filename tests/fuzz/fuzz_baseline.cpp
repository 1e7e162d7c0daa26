// Fuzzes the check command's inputs: a baseline file (ParseBaseline), a result
// checked against it (CheckResult), and --write-baseline on the input taken
// as a result (what it writes must parse back).
#include <exception>

#include "fuzz_util.h"
#include "io/format/json_path.h"
#include "io/report/check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hinfdob;
  nlohmann::json doc;
  try {
    doc = io::ParseJsonText(fuzz::Text(data, size), "baseline.json");
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
    return 0;
  }
  try {
    const std::vector<io::Bound> b = io::ParseBaseline(doc, "baseline.json");
    (void)io::FormatCheckTable(io::CheckResult(doc, b));
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("ParseBaseline/CheckResult: non-input error: ") + e.what());
  }
  try {
    const nlohmann::json w = io::WriteBaselineJson(doc);
    try {
      (void)io::ParseBaseline(w, "written.json");
    } catch (const io::InputError& e) {
      if (!w["metrics"].empty()) fuzz::Finding(std::string("a written baseline does not parse back: ") + e.what());
    }
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("WriteBaselineJson: non-input error: ") + e.what());
  }
  return 0;
}
