#include "synth/options.h"

#include <cmath>
#include <stdexcept>

namespace hinfdob::synth {

void SynthesisOptions::Validate() const {
  auto bad = [](const std::string& key, const std::string& why) {
    throw std::invalid_argument(key + ": " + why);
  };
  if (!(tolerance > 0.0 && tolerance < 0.1)) bad("tolerance", "must be in (0, 0.1)");
  if (!(backoff >= 0.0 && backoff <= 1.0)) bad("backoff", "must be in [0, 1]");
  if (!(verify_tolerance >= 0.0 && verify_tolerance < 0.1)) bad("verify_tolerance", "must be in [0, 0.1)");
  if (max_iterations < 1 || max_iterations > 100000) bad("max_iterations", "must be in [1, 100000]");
  if (!(time_limit_s > 0.0 && std::isfinite(time_limit_s))) bad("time_limit_s", "must be finite and > 0");
}

}  // namespace hinfdob::synth
