// The discrete PID of the spec (docs/design/problem.md):
//   C(z) = kp + ki Ts/(z-1) + kd (1-a)(z-1) / (Ts (z-a)),  a = exp(-2 pi f Ts), a = 0 without filter.
#pragma once

#include "lft/state_space.h"

namespace hinfdob::lft {

struct Pid {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
  double derivative_filter_hz = 0.0;  ///< f in Hz; 0 = no filter (a = 0)

  /// The filter pole a = exp(-2 pi f Ts), or 0 without filter.
  double FilterPole(double ts) const;
};

/// Minimal state-space form: one integrator state if ki != 0, one derivative
/// state if kd != 0 (order 0 to 2).
StateSpace PidToSs(const Pid& pid, double ts);

}  // namespace hinfdob::lft
