// Robustness of a SISO discrete loop gain L(z), negative feedback: the range of
// gains k for which 1 + k L stays stable, and the largest extra delay in whole
// samples. Both are found from the loop's crossings and confirmed by the closed
// loop's poles.
#pragma once

#include "lft/state_space.h"

namespace hinfdob::lft {

/// Spectral radius of the closed loop of k L (u = -k L u): the eigenvalues of
/// A - k B (1 + k D)^-1 C; +inf when 1 + k D = 0 (an ill-posed loop).
double ClosedLoopSpectralRadius(const StateSpace& L, double k);

/// The open interval (low, high) of loop gains k around k = 1 for which the
/// closed loop of k L is stable: a gain error, so k > 0 (low >= 0, high may be
/// +inf). With include_negative the interval is the one around 1 over all real
/// k (low may be negative or -inf: a sign flip of the loop).
/// The loop's poles move across the unit circle only where k L(e^{j theta})
/// = -1, i.e. at k = -1 / L(e^{j theta}) for theta where L is real (theta = 0,
/// pi and the unit-circle roots of Im L = 0), or where the characteristic
/// polynomial loses degree (k = -1/D); between consecutive candidates the
/// stability is constant, and it is decided by the closed-loop poles at the
/// midpoint. `stable` is false, and the interval empty, when k = 1 is unstable.
/// low = 0 means: stable for every k in (0, 1] (no boundary in between).
struct GainRange {
  bool stable = false;
  double low = 0.0, high = 0.0;
};
/// Candidates |k| below this are not boundaries but rounding: they come from
/// theta within a hair of a pole on the unit circle (an integrator at z = 1),
/// where |L| > 1e6 and the sign of Im L is noise (-120 dB of loop gain).
inline constexpr double kMinResolvedGain = 1e-6;
GainRange StableGainRange(const StateSpace& L, bool include_negative = false);

/// The largest d such that the loops z^-e L are stable for every e = 0..d
/// (whole samples of extra delay), at most max_samples; -1 when L itself is
/// unstable in closed loop. Decided by the closed-loop poles of each delay.
int DelayMarginSamples(const StateSpace& L, int max_samples = 1000);
/// The same from the gain crossovers alone: a delay of e samples puts
/// L(e^{j theta_c}) e^{-j e theta_c} at -1 when e theta_c reaches the phase
/// margin, so the answer is min over crossovers of ceil(PM / theta_c) - 1
/// (INT_MAX without a crossover). It agrees with DelayMarginSamples unless a
/// larger delay first destabilizes through a crossover of the delayed loop's
/// phase wrapping (which the poles see and this does not).
int DelayMarginFromCrossovers(const StateSpace& L);

/// L followed by d samples of delay (z^-d L: d extra states).
StateSpace WithDelay(const StateSpace& L, int d);

}  // namespace hinfdob::lft
