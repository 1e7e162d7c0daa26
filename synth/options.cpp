#include "synth/options.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hinfdob::synth {

const char* ToString(Formulation f) {
  switch (f) {
    case Formulation::kAuto: return "auto";
    case Formulation::kEstimator: return "estimator";
    case Formulation::kObserver: return "observer";
    case Formulation::kChangeOfVariables: return "change_of_variables";
  }
  return "unknown";
}

bool ParseFormulation(const std::string& text, Formulation* f) {
  for (Formulation c : {Formulation::kAuto, Formulation::kEstimator, Formulation::kObserver,
                        Formulation::kChangeOfVariables})
    if (text == ToString(c)) {
      *f = c;
      return true;
    }
  return false;
}

void SynthesisOptions::Validate() const {
  auto bad = [](const std::string& key, const std::string& why) {
    throw std::invalid_argument(key + ": " + why);
  };
  if (!(tolerance > 0.0 && tolerance < 0.1)) bad("tolerance", "must be in (0, 0.1)");
  if (!(backoff >= 0.0 && backoff <= 1.0)) bad("backoff", "must be in [0, 1]");
  if (!(verify_tolerance >= 0.0 && verify_tolerance < 0.1)) bad("verify_tolerance", "must be in [0, 0.1)");
  if (lower_bound_max_horizon != 0 && (lower_bound_max_horizon < 16 || lower_bound_max_horizon > 4096))
    bad("lower_bound_max_horizon", "must be 0 (no lower bound) or between 16 and 4096");
  if (max_iterations < 1 || max_iterations > 100000) bad("max_iterations", "must be in [1, 100000]");
  if (!(time_limit_s > 0.0 && std::isfinite(time_limit_s))) bad("time_limit_s", "must be finite and > 0");
  if (!(memory_limit_mib >= 16 && memory_limit_mib <= 1048576)) bad("memory_limit_mib", "must be in [16, 1048576]");
}

void ExportOptions::Validate() const {
  if (self_test_samples < 1 || self_test_samples > 4096)
    throw std::invalid_argument("self_test_samples: must be in [1, 4096]");
  if (max_rejected_samples < 0 || max_rejected_samples > 1000000)
    throw std::invalid_argument("max_rejected_samples: must be in [0, 1e6] (0: a tenth of a second)");
  if (reengage_samples < 0 || reengage_samples > 1000000)
    throw std::invalid_argument("reengage_samples: must be in [0, 1e6] (0: half a second)");
}

namespace {
int SamplesOf(int given, double seconds, double ts) {
  return given > 0 ? given : std::max(1, static_cast<int>(std::lround(seconds / ts)));
}
}  // namespace

int ExportOptions::MaxRejected(double ts) const { return SamplesOf(max_rejected_samples, kDefaultMaxRejectedS, ts); }
int ExportOptions::Reengage(double ts) const { return SamplesOf(reengage_samples, kDefaultReengageS, ts); }

const char* ToString(ConventionalTuning t) { return t == ConventionalTuning::kPaper ? "paper" : "disk_margin"; }

bool ParseConventionalTuning(const std::string& text, ConventionalTuning* t) {
  if (text == "paper") *t = ConventionalTuning::kPaper;
  else if (text == "disk_margin") *t = ConventionalTuning::kDiskMargin;
  else return false;
  return true;
}

double SimulationOptions::StageSamples(double ts) const {
  const double periodic = (2.0 * periodic_cycles - 1.0) * periodic_half_period_s;
  return (lead_in_s + std::max(constant_duration_s, periodic) + settle_s) / ts + 1.0;
}

void SimulationOptions::Validate() const {
  auto bad = [](const std::string& key, const std::string& why) {
    throw std::invalid_argument(key + ": " + why);
  };
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_pos(position_gain) || position_gain > 100) bad("position_gain", "must be in (0, 100]");
  if (!(std::isfinite(wind_amplitude) && std::abs(wind_amplitude) <= 1e6))
    bad("wind_amplitude", "must be finite, |value| <= 1e6 (0: derived from the spec)");
  if (!(std::isfinite(noise_std) && noise_std >= 0.0 && noise_std <= 100.0))
    bad("noise_std", "must be in [0, 100] m/s");
  if (!finite_pos(constant_duration_s) || constant_duration_s > 3600) bad("constant_duration_s", "must be in (0, 3600]");
  if (!finite_pos(periodic_half_period_s) || periodic_half_period_s > 3600)
    bad("periodic_half_period_s", "must be in (0, 3600]");
  if (periodic_cycles < 1 || periodic_cycles > 100) bad("periodic_cycles", "must be in [1, 100]");
  if (!(std::isfinite(lead_in_s) && lead_in_s >= 0 && lead_in_s <= 3600)) bad("lead_in_s", "must be in [0, 3600]");
  if (!finite_pos(settle_s) || settle_s > 3600) bad("settle_s", "must be in (0, 3600]");
  if (!finite_pos(settle_band_m)) bad("settle_band_m", "must be finite and > 0");
  if (!(std::isfinite(settle_hold_s) && settle_hold_s >= 0)) bad("settle_hold_s", "must be finite and >= 0");
  if (!(std::isfinite(conventional_tau_s) && conventional_tau_s >= 0 && conventional_tau_s <= 20))
    bad("conventional_tau_s", "must be in [0, 20] (0: tune it)");
  if (!(actuator_limit == 0.0 || (actuator_limit >= 1e-6 && actuator_limit <= 1e6)))
    bad("actuator_limit", "must be 0 (none) or in [1e-6, 1e6]");
  if (!(conventional_min_disk_alpha >= 0 && conventional_min_disk_alpha < 2))
    bad("conventional_min_disk_alpha", "must be in [0, 2) (0: match the H-inf DOB)");
}

}  // namespace hinfdob::synth
