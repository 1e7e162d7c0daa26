// Fuzzes what bode reads: a result.json's spec and DOB (as LoadResult does),
// then the loops and their analysis when the models are small.
#include <exception>

#include "fuzz_util.h"
#include "io/format/json_path.h"
#include "io/format/result.h"
#include "io/format/spec.h"
#include "synth/dob_analysis.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hinfdob;
  io::Spec spec;
  lft::StateSpace dob;
  try {
    const nlohmann::json doc = io::ParseJsonText(fuzz::Text(data, size), "result.json");
    if (!doc.is_object() || !doc.contains("spec")) return 0;
    spec = io::ParseSpec(doc["spec"]);
    dob = io::DobFromResult(doc, "result.json", spec.sample_time);
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
    return 0;
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("bad result gave a non-input error: ") + e.what());
  }
  if (dob.order() > 12 || spec.plant.ss.order() > 12) return 0;
  try {
    (void)synth::Analyze(synth::BuildDobLoops(spec.Models(), dob));
  } catch (const std::exception&) {
    // numerical trouble with a valid file: reported (exit 1)
  }
  return 0;
}
