// Stability margins of a SISO discrete loop gain L(z), negative feedback
// (closed loop 1 / (1 + L)), and magnitude-level crossings of any SISO model.
//
// Every crossing is found in two independent ways and then solved to rounding on
// the frequency response itself:
//  - candidates from algebra: gain crossings are unit-circle eigenvalues of the
//    level-set pencil at level 1 (SingularValueCrossings), phase crossings are the
//    unit-circle roots of N(z) D~(z) - N~(z) D(z) (L = N/D, ~ = reversed
//    coefficients: Im L(e^{j theta}) = 0);
//  - sign changes of the crossing function on a log grid of kMarginGridPoints;
// each candidate is bracketed and refined by Brent's method on f(theta)
// (log|L| for gain, Im L / |L| for phase) until |f| <= kCrossingTol.
#pragma once

#include <vector>

#include "lft/state_space.h"

namespace hinfdob::lft {

/// Log grid of the bracketing sweep, theta in [1e-6 pi, pi] rad/sample: crossings
/// closer together than a grid step are still found through the algebraic candidates.
inline constexpr int kMarginGridPoints = 4000;
/// A refined crossing is accepted when |f(theta)| <= kCrossingTol (f is log|L| or
/// sin(phase L)): 1e-10 is 1e-9 dB or 6e-9 degrees, far below anything a margin
/// is quoted to, and reachable by Brent in double precision for simple crossings.
inline constexpr double kCrossingTol = 1e-10;

struct GainCrossover {
  double w = 0.0;                 ///< rad/s, |L| = 1
  double phase_margin_deg = 0.0;  ///< 180 + angle L, wrapped to (-180, 180]
  double delay_margin_s = 0.0;    ///< PM / w (seconds of extra loop delay that destabilize); <0 if PM < 0
};

struct PhaseCrossover {
  double w = 0.0;               ///< rad/s, angle L = -180 (mod 360), includes w = 0 and Nyquist
  double gain_margin_db = 0.0;  ///< -20 log10 |L|: > 0 means the gain may rise by that much
};

/// Symmetric disk margin (Seiler, Packard, Gahinet 2020, skew sigma = 0):
/// alpha = 1 / ||S - I/2||_inf with S = (1 + L)^-1; the loop tolerates gain
/// and phase variations f in the disk D(alpha) = {(2 + alpha d)/(2 - alpha d) : |d| <= 1},
/// i.e. gains in [(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)] and phases
/// +-2 atan(alpha/2), simultaneously. alpha = 0 if the closed loop is unstable.
struct DiskMargin {
  double alpha = 0.0;
  double gain_margin_db = 0.0;   ///< 20 log10((2 + alpha)/(2 - alpha)); inf for alpha >= 2
  double phase_margin_deg = 0.0; ///< 2 atan(alpha / 2) in degrees
  double w = 0.0;                ///< rad/s where |S - 1/2| peaks
};

struct LoopMargins {
  bool closed_loop_stable = false;
  double closed_loop_spectral_radius = 0.0;
  std::vector<GainCrossover> gain_crossovers;    ///< all of them, by frequency
  std::vector<PhaseCrossover> phase_crossovers;  ///< all of them, by frequency
  /// The binding ones: smallest |GM| in dB and smallest PM (inf and w = nan when
  /// there is no such crossing), smallest positive delay margin.
  double gain_margin_db = 0.0, gain_margin_w = 0.0;
  double phase_margin_deg = 0.0, phase_margin_w = 0.0;
  double delay_margin_s = 0.0, delay_margin_samples = 0.0;
  DiskMargin disk;
};

/// Margins of the SISO loop gain L (throws std::invalid_argument if not SISO).
LoopMargins Margins(const StateSpace& L);

/// theta in (0, pi) (rad/sample, sorted) where L(e^{j theta}) is real (Im L = 0),
/// of either sign, for SISO L, found and refined as described above.
std::vector<double> RealAxisCrossings(const StateSpace& L);

/// All frequencies (rad/s, sorted, in (0, pi/Ts]) where |G(e^{j w Ts})| = level,
/// for SISO G, found and refined as described above.
std::vector<double> MagnitudeCrossings(const StateSpace& G, double level);

}  // namespace hinfdob::lft
