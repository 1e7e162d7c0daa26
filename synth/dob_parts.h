// The conventional-DOB reading of an H-inf DOB D = [D1 D2] (paper Fig. 10):
// Q = -D1 and Gn^-1 = -D1^-1 D2, so that D2 = Q Gn^-1.
#pragma once

#include <string>

#include "lft/state_space.h"
#include "lft/transfer_function.h"

namespace hinfdob::synth {

struct SisoPart {
  lft::StateSpace ss;  ///< minimal realization
  lft::Zpk zpk;
  bool proper = true;
  bool stable = false;
  double spectral_radius = 0.0;
};

struct DobParts {
  SisoPart D1, D2, Q;
  /// Gn^-1 = -D1^-1 D2: proper only when D1 has a nonzero feedthrough;
  /// otherwise `Gn_inv.proper` is false and only its zpk (with more zeros than
  /// poles) and frequency response are meaningful.
  SisoPart Gn_inv;
  /// d_hat = (C x + D1(inf) u + D2(inf) y_m) / (1 + D1(inf)) in the firmware's
  /// algebraic-loop form needs 1 + D1(inf) away from 0.
  double d1_feedthrough = 0.0;
};

/// Splits the DOB (inputs [u_e, y_m]) into its parts. Relative tolerance for a
/// zero feedthrough of D1: kFeedthroughZeroTol.
DobParts SplitDob(const lft::StateSpace& dob);
inline constexpr double kFeedthroughZeroTol = 1e-12;

/// Gn^-1 evaluated at z (works for the improper case too, from D1 and D2 directly).
lft::Complex GnInvAt(const lft::StateSpace& dob, lft::Complex z);

}  // namespace hinfdob::synth
