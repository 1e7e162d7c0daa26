// Random DOB specs for tests: plants of order 1-8 with an integrator and a
// non-minimum-phase zero, stabilizing PIDs, assorted weights.
#pragma once

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "io/format/spec.h"

namespace hinfdob::testing {

// Random plants of order 1-8 with an integrator and a NMP zero, stabilizing PIDs, assorted weights.
inline nlohmann::json RandomSpec(std::mt19937& rng, int order) {
  std::uniform_real_distribution<double> u(0, 1);
  for (int attempt = 0; attempt < 200; ++attempt) {
    nlohmann::json poles = nlohmann::json::array({1.0});
    nlohmann::json zeros = nlohmann::json::array();
    if (order >= 2) zeros.push_back(-(1.5 + 2 * u(rng)));  // NMP zero outside the unit circle
    while (static_cast<int>(poles.size()) < order) {
      if (order - static_cast<int>(poles.size()) >= 2 && u(rng) < 0.4) {
        const double r = 0.2 + 0.7 * u(rng), th = 0.2 + 2.0 * u(rng);
        poles.push_back({r * std::cos(th), r * std::sin(th)});
        poles.push_back({r * std::cos(th), -r * std::sin(th)});
      } else {
        poles.push_back(0.1 + 0.85 * u(rng));
      }
    }
    while (static_cast<int>(zeros.size()) < order - 1 && u(rng) < 0.5) zeros.push_back(-0.5 + u(rng));
    nlohmann::json doc = {{"name", "rnd"},
                {"sample_time", 0.01},
                {"plant", {{"zpk", {{"zeros", zeros}, {"poles", poles}, {"gain", 0.01 + 0.05 * u(rng)}}}}},
                {"baseline", {{"pid", {{"kp", 0.05 + 0.3 * u(rng)}, {"ki", 0.01 + 0.1 * u(rng)}}}}},
                {"weights",
                 {{"noise", {{"tf", {{"num", {1.0 + 20 * u(rng), -(0.9 + 0.09 * u(rng))}}, {"den", {1.0, 0.3 * u(rng)}}}}}},
                  {"disturbance",
                   {{"tf", {{"num", {0.01 + 0.05 * u(rng), 0.005}}, {"den", {1.0, -(0.95 + 0.0499 * u(rng))}}}}}}}}};
    try {
      io::ParseSpec(doc);  // stabilizing baseline?
      return doc;
    } catch (const io::InputError&) {
    }
  }
  return nlohmann::json();
}

}  // namespace hinfdob::testing
