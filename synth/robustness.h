// The DOB against a family of plants (issue 18): for a controller in its loop
// (the baseline alone, or with a DOB), broken at the plant input,
//
//   L = (C + D2) G / (1 + D1)   (L = C G without a DOB),
//
// the stable range of a gain in series with G, the extra delay in whole samples
// it tolerates, the robust-stability margin 1 / ||W_m T||_inf against a
// multiplicative uncertainty G (1 + W_m Delta) (T = L / (1 + L); exact for SISO:
// the loop is stable for every ||Delta||_inf < margin), and a map of flexible
// modes M(f, zeta) in series with G, each decided by the closed loop's poles.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lft/robustness.h"
#include "lft/state_space.h"

namespace hinfdob::synth {

struct FlexibleMode {
  double freq_hz = 0.0, damping = 0.0;
};

/// The plant family (the spec's "uncertainty" object).
struct Uncertainty {
  double gain_low = 0.5, gain_high = 2.0;  ///< gain_scale: G -> k G
  int extra_delay_samples = 3;             ///< G -> z^-e G, e = 0..this
  std::vector<FlexibleMode> modes;         ///< G -> M(f, zeta) G
  std::optional<lft::StateSpace> multiplicative;  ///< W_m
  /// The hover-in-wind Monte-Carlo of `robust`: this many members drawn with
  /// this seed (FamilyMember::Draw).
  int monte_carlo_samples = 100;
  unsigned long long monte_carlo_seed = 1;
  /// The defaults at sample time ts: gain 0.5-2, 3 samples, modes from
  /// mode_low_hz to 0.95 Nyquist (12 log-spaced frequencies) x damping
  /// 0.005-0.2 (6 log-spaced). A spec's default mode_low_hz is
  /// DefaultModeLowHz of its baseline loop.
  static Uncertainty Default(double ts, double mode_low_hz);
};

/// Where the default flexible-mode grid starts: a decade above the baseline
/// loop's highest gain crossover (a structural mode below it is part of the
/// rigid-body model the PID was tuned on, not an unmodelled one), at most half
/// of the grid's top (0.95 Nyquist), so that the grid spans an octave at least.
inline constexpr double kModeLowDecadesAboveCrossover = 1.0;
double DefaultModeLowHz(const lft::StateSpace& L0, double ts);


/// A unit-DC-gain flexible mode omega^2 / (s^2 + 2 zeta omega s + omega^2),
/// omega = 2 pi f, discretized with a zero-order hold (exact at the samples).
lft::StateSpace FlexibleModeModel(double freq_hz, double damping, double ts);

struct ModePoint {
  FlexibleMode mode;
  double spectral_radius = 0.0;  ///< of the closed loop with M G
  bool stable = false;
};

struct LoopRobustness {
  bool nominal_stable = false;
  lft::GainRange gain_range;         ///< gains k of k G that keep the loop stable
  int delay_margin_samples = -1;     ///< largest extra delay (all up to it stable)
  double delay_margin_s = 0.0;
  std::optional<double> multiplicative_margin;  ///< 1 / ||W_m T||_inf
  double multiplicative_w = 0.0;                ///< rad/s where |W_m T| peaks
  std::vector<ModePoint> modes;
  double modes_stable_fraction = 1.0;
  /// Stable on the whole family: the gain range covers [gain_low, gain_high],
  /// every delay up to extra_delay_samples, every mode, margin >= 1. What fails, else.
  bool family_stable = false;
  std::vector<std::string> violations;
};

/// One plant of the family: k z^-delay M(f, zeta) G.
struct FamilyMember {
  double gain = 1.0;
  int delay = 0;
  bool has_mode = false;
  FlexibleMode mode;
  /// "gain 1.3, delay 2, mode 8.1 Hz / 0.005" ("nominal" for the design plant).
  std::string Describe() const;
  lft::StateSpace Apply(const lft::StateSpace& G) const;
  /// Member `index` of the seeded Monte-Carlo: gain log-uniform in
  /// [gain_low, gain_high], delay uniform in 0..extra_delay_samples, one mode
  /// drawn uniformly from the list (none if it is empty). Each index has its
  /// own SplitMix64 stream (seed, index), so a draw does not depend on how many
  /// others are drawn or in which order.
  static FamilyMember Draw(const Uncertainty& u, unsigned long long index);
};
/// The family's corners: gains {low, 1 if inside, high} x delays {0, max},
/// and the design plant with each mode of the list.
std::vector<FamilyMember> FamilyCorners(const Uncertainty& u);

/// G the plant, C the controller (u = -C y_m), dob nullptr or [D1 D2]
/// (inputs [u_e, y_m]).
LoopRobustness AnalyzeLoopRobustness(const lft::StateSpace& G, const lft::StateSpace& C, const lft::StateSpace* dob,
                                     const Uncertainty& u);

/// The members of the family on which `baseline` (the loop without a DOB) is
/// stable and `with_dob` is not, each described: gains in the family and in the
/// baseline's range outside the DOB loop's, delays up to the smaller of the two
/// limits beyond its delay margin, modes stable without and unstable with the
/// DOB, a multiplicative margin below 1 where the baseline's is not. Empty: the
/// DOB destabilizes nothing the aircraft could be, given that it flies with the
/// baseline (the paper's "tau raised until the aircraft stops vibrating").
std::vector<std::string> NewInstabilities(const LoopRobustness& with_dob, const LoopRobustness& baseline,
                                          const Uncertainty& u);

}  // namespace hinfdob::synth
