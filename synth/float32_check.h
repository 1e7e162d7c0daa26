// The DOB as flight code runs it: rounded to float32, closed with the plant in double.
#pragma once

#include "lft/state_space.h"
#include "synth/generalized_plant.h"

namespace hinfdob::synth {

/// Acceptance: the float32-rounded DOB keeps the loop stable and its gamma
/// within this fraction of the double-precision DOB's (1 %: far above the
/// rounding effect of a well-conditioned realization, ~1e-6, and far below what
/// would change a design decision).
inline constexpr double kFloat32GammaTol = 0.01;

struct Float32Check {
  bool stable = false;
  double spectral_radius = 0.0;
  double gamma = 0.0;            ///< closed-loop norm with the float32-rounded DOB
  double gamma_rel_change = 0.0; ///< |gamma_f32 / gamma - 1|
  double max_pole_shift = 0.0;   ///< largest |pole(f32) - pole(f64)| of the DOB
  bool Accepted() const;         ///< stable and gamma_rel_change <= kFloat32GammaTol
};

/// Rounds `dob` (the realization the flight code runs: lft::ModalForm's) to
/// float32 and closes it with the generalized plant in double.
Float32Check CheckFloat32(const GeneralizedPlant& gp, const lft::StateSpace& dob, double gamma);

}  // namespace hinfdob::synth
