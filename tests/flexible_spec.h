// Generated high-order specs (issue 8): the example's x_c plant (integrator, the
// paper's two real poles 0.412 and 0.929, its complex pair and three zeros) with
// lightly damped flexible pole/zero pairs between 50 and 240 rad/s (below
// Nyquist, 262 rad/s; the paper's Fig. 8 shows modes from 50 rad/s up), the
// example's PID and weights. Each pair has unit DC gain, so the low-frequency
// plant, and with it the DOB problem's difficulty, stays the example's.
#pragma once

#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace hinfdob::testing {

/// Spec whose generalized plant has order `p_order` (>= 9, G of order p_order - 4).
inline nlohmann::json FlexibleSpec(int p_order) {
  using nlohmann::json;
  std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  json s = json::parse(in);
  const int ng = p_order - 4;
  json num = json::parse("[[1, 3.184], [1, -0.5806], [1, 0.2115]]");
  json den = json::parse("[[1, -0.412], [1, -0.929], [1, -1], [1, 0.0307, 0.0495]]");
  const int pairs = (ng - 5) / 2, extra = (ng - 5) - 2 * pairs;
  const double ts = s["sample_time"].get<double>(), zp = 0.02, zz = 0.03;
  double gain = 0.0055547;
  for (int i = 0; i < pairs; ++i) {
    const double w = 50.0 * std::pow(240.0 / 50.0, pairs > 1 ? static_cast<double>(i) / (pairs - 1) : 0.0);
    const double wz = w * (i % 2 == 0 ? 1.08 : 0.92);
    const double rp = std::exp(-zp * w * ts), tp = w * ts * std::sqrt(1 - zp * zp);
    const double rz = std::exp(-zz * wz * ts), tz = wz * ts * std::sqrt(1 - zz * zz);
    const json a = {1.0, -2 * rp * std::cos(tp), rp * rp}, b = {1.0, -2 * rz * std::cos(tz), rz * rz};
    den.push_back(a);
    num.push_back(b);
    gain *= (1.0 + a[1].get<double>() + a[2].get<double>()) / (1.0 + b[1].get<double>() + b[2].get<double>());
  }
  if (extra) {  // a fast real (actuator) pole makes the count even
    den.push_back({1.0, -0.3});
    gain *= 0.7;
  }
  s["name"] = "flex" + std::to_string(p_order);
  s["plant"] = {{"factors", {{"gain", gain}, {"num", num}, {"den", den}}}};
  return s;
}

}  // namespace hinfdob::testing
