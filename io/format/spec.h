// The JSON spec (docs/design/problem.md): parsing and strict validation.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "io/format/json_path.h"
#include "lft/transfer_function.h"
#include "synth/generalized_plant.h"
#include "synth/options.h"
#include "synth/robustness.h"

namespace hinfdob::io {

/// Options of the generated C header (the spec's "export" object): synth plans the header with them.
using ExportOptions = synth::ExportOptions;

/// Size and range limits of a spec, checked while parsing, before anything is
/// allocated from a size (docs/spec.md). A model of order 64 is far above an
/// identified airframe's (the example's plant is of order 5); the generalized
/// plant is then at most of order 256, and synth's memory estimate decides
/// whether its SDP fits.
constexpr int kMaxModelOrder = 64;
/// The largest |coefficient| of a model's balanced realization: a gain of 1e9
/// in the units of a flight loop is a unit error; beyond it the loop's
/// interconnections lose every digit against the other models' O(1) entries.
constexpr double kMaxCoefficient = 1e9;
/// A tf polynomial may lose at most 6 of its 16 digits at z = 1 (sum |c_i| <=
/// 1e6 |sum c_i|): beyond it a root near z = 1 is rounding (the example's Wn
/// loses 3.5 digits, its Wd 3.7). A sum within kRootAtOneRelTol of the
/// coefficients' size is a root at z = 1 itself (an integrator), not a loss.
constexpr double kMaxDcCancellation = 1e6;
constexpr double kRootAtOneRelTol = 1e-12;
/// A weight's peak gain at least this: below it the H-inf computations on it
/// (norms, crossings) divide by rounding.
constexpr double kMinWeightPeak = 1e-9;
/// simulation.conventional_tau_s, when set, at least this many samples.
constexpr double kMinTauSamples = 0.01;
/// 1 microsecond (1 MHz) to 60 s: a PID's derivative term kd / Ts and the
/// weights' poles near z = 1 lose their digits below the first.
constexpr double kMinSampleTime = 1e-6, kMaxSampleTime = 60.0;

/// One model of the spec as the user wrote it and as a state space.
struct SpecModel {
  std::string form;      ///< "tf", "zpk", "factors", "ss", "pid" or "makeweight"
  lft::StateSpace ss;    ///< realization used downstream (balanced sections for tf/zpk/factors)
  bool has_zpk = false;  ///< true except for a z-domain "ss"
  lft::Zpk zpk;          ///< exact zeros/poles/gain as written (tf/zpk/factors/pid), or of the discretized model
  /// "domain": "s": the model was continuous and is discretized (its method,
  /// its delay in seconds and the check of the discrete response against it).
  bool continuous = false;
  std::string discretization;  ///< "zoh", "tustin", "matched" (continuous models)
  double delay_s = 0.0;        ///< the model's delay in seconds (both domains)
  double discretization_mismatch = 0.0;  ///< lft::DiscretizationMismatch (<= 1)
};

/// A spec MODEL as the z-domain model the tool uses, in the spec's own syntax
/// (a zpk, or the ss a z-domain ss was written as): spec.json's discrete_models.
nlohmann::json DiscreteModelJson(const SpecModel& m);

struct Spec;
/// "discrete_models": plant, baseline, noise_weight, disturbance_weight (and
/// true_plant, multiplicative where given), each as DiscreteModelJson: pasted
/// into a spec, they give the same design.
nlohmann::json DiscreteModelsJson(const Spec& spec);

/// A z-domain pole beyond this modulus is not a sampled flight model: it is
/// refused with the hint that the model may be continuous (a den [0.08, 1, 0]
/// typed in z has a pole at -12.5).
constexpr double kLooksContinuousPole = 2.0;
/// A discretized root within this of z = 1 or z = 0 is that point: an
/// integrator maps to e^0 = 1 and a delay state to 0, and the matrix
/// exponential and the eigenvalue solve leave them ~1e-16 off.
constexpr double kSnapRootTol = 1e-12;

struct Spec {
  std::string name;
  /// "channel": what the loop controls, for labels ("velocity" by default; e.g. "x", "z").
  std::string channel = "velocity";
  double sample_time = 0.0;
  SpecModel plant, baseline, noise_weight, disturbance_weight;
  synth::SynthesisOptions synthesis;
  synth::SimulationOptions simulation;
  ExportOptions export_options;
  synth::Uncertainty uncertainty;  ///< the plant family of `hinfdob robust` (defaults when absent)
  /// Where the default flexible-mode grid starts (synth::DefaultModeLowHz of the baseline loop).
  double mode_low_hz = 0.0;
  /// simulation.true_plant: the plant `simulate` runs the DOBs on (absent: the design plant).
  std::optional<lft::StateSpace> true_plant;
  nlohmann::json json;   ///< the parsed document
  std::string sha256;    ///< SHA-256 of the canonical (sorted-key, compact) JSON text

  synth::DobModels Models() const;
};

/// The "uncertainty" object (also a file of its own for `robust --uncertainty`):
/// gain_scale [lo, hi], extra_delay_samples, flexible_modes (a list of
/// {"freq_hz", "damping"} or a log grid {"freq_hz": [lo, hi, n], "damping":
/// [lo, hi, n]}), multiplicative MODEL (a stable weight W_m). Missing keys keep
/// synth::Uncertainty::Default(ts, mode_low_hz).
synth::Uncertainty ParseUncertainty(const nlohmann::json& v, const std::string& path, double ts, double mode_low_hz);
constexpr size_t kMaxUncertaintyModes = 10000;
/// Monte-Carlo members of `robust`: each runs 4 controllers through the two
/// wind scenarios, ~20 ms at the example's size, so 10000 take ~2 minutes on
/// 2 cores.
constexpr int kMaxMonteCarloSamples = 10000;

/// A plant model (one of tf, zpk, factors, ss) at sample time ts, with the
/// checks of the spec's "plant" (SISO, strictly proper, the limits).
lft::StateSpace ParsePlantModel(const nlohmann::json& v, const std::string& path, double ts);

/// Parses and validates a spec document; errors are InputError "<path>: <what>".
Spec ParseSpec(const nlohmann::json& doc);
/// Reads a file; errors are prefixed with the file name.
Spec ParseSpecFile(const std::string& path);

/// Hex SHA-256 of a byte string (OpenSSL EVP).
std::string Sha256Hex(const std::string& bytes);

/// C keywords (C99/C11 and C++) that a spec name must not be.
bool IsCKeyword(const std::string& s);

}  // namespace hinfdob::io
