// Fuzzes the spec parser and the plant build: bytes -> JSON -> spec -> the
// generalized plant, the baseline loop's poles and the plant's H-inf norm.
// Bad input must end as an InputError (one line); a valid spec's models must
// build or fail with a std::exception, never crash or hang.
#include <exception>

#include "fuzz_util.h"
#include "io/format/json_path.h"
#include "io/format/spec.h"
#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "synth/generalized_plant.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hinfdob;
  io::Spec spec;
  try {
    spec = io::ParseSpec(io::ParseJsonText(fuzz::Text(data, size), "spec.json"));
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
    return 0;
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("bad spec gave a non-input error: ") + e.what());
  }
  try {
    const synth::GeneralizedPlant gp = synth::BuildGeneralizedPlant(spec.Models());
    (void)lft::Poles(gp.P);
    (void)lft::HinfNorm(spec.plant.ss);
  } catch (const std::exception&) {
    // numerical trouble on a valid spec: the CLI reports it (exit 1)
  }
  return 0;
}
