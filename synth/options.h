// Options of the DOB synthesis (the spec's "synthesis" object; README documents them).
#pragma once

#include <string>

namespace hinfdob::synth {

struct SynthesisOptions {
  /// Relative accuracy on gamma of the gamma-minimizing LMI solve.
  double tolerance = 1e-4;
  /// Conditioning step: re-solve at gamma = (1 + backoff) * gamma_min, with an
  /// objective that keeps the controller well conditioned. 0 disables it.
  double backoff = 1e-3;
  /// Accepted excess of the verified (frequency-domain) norm over the LMI's gamma,
  /// relative. Beyond it synthesis fails rather than export an unverified DOB.
  double verify_tolerance = 1e-6;
  /// Solver limits.
  int max_iterations = 500;
  double time_limit_s = 300.0;

  /// Throws std::invalid_argument("<key>: <reason>") naming the bad field.
  void Validate() const;
};

}  // namespace hinfdob::synth
