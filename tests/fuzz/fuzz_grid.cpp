// Fuzzes the sweep grid parser against the example spec, and applies the
// first and last point of what it accepts.
#include <exception>

#include "fuzz_util.h"
#include "io/format/json_path.h"
#include "io/sweep/sweep.h"

namespace {
const char* kSpec = R"({"name": "tailsitter_xc", "sample_time": 0.012,
  "plant": {"factors": {"gain": 0.0055547, "num": [[1, 3.184], [1, -0.5806], [1, 0.2115]],
                        "den": [[1, -0.412], [1, -0.929], [1, -1], [1, 0.0307, 0.0495]]}},
  "baseline": {"pid": {"kp": 0.09, "ki": 0.02, "kd": 0.01}},
  "weights": {"noise": {"tf": {"num": [34.67, -34.65], "den": [1, 0.3068]}},
              "disturbance": {"tf": {"num": [0.02885, 0.00885], "den": [1, -0.9996]}}}})";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hinfdob;
  static const nlohmann::json spec = nlohmann::json::parse(kSpec);
  io::SweepGrid g;
  try {
    g = io::ParseGrid(io::ParseJsonText(fuzz::Text(data, size), "grid.json"), spec);
  } catch (const io::InputError& e) {
    fuzz::CheckOneLine(e.what());
    return 0;
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("bad grid gave a non-input error: ") + e.what());
  }
  const size_t n = g.size();
  if (n == 0 || n > io::kMaxSweepPoints) fuzz::Finding("accepted a grid of " + std::to_string(n) + " points");
  try {
    (void)io::ApplyPoint(spec, g, 0);
    (void)io::ApplyPoint(spec, g, n - 1);
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("ApplyPoint on an accepted grid: ") + e.what());
  }
  return 0;
}
