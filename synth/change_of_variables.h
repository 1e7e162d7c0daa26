// The change-of-variables LMI of H-infinity synthesis (Scherer, Gahinet,
// Chilali 1997; discrete form as in Masubuchi et al. 1998), for any plant with
// D22 = 0 (the caller loop-shifts).
#pragma once

#include <optional>
#include <string>

#include <Eigen/Dense>

#include "lft/state_space.h"
#include "lmi/lmi_model.h"
#include "synth/channels.h"

namespace hinfdob::synth {

/// The LMI of the synthesis for a plant with D22 = 0, its variables, and the
/// gamma it was built for (no gamma_fixed: gamma is a variable).
struct SynthesisLmi {
  lmi::LmiProblem problem;
  lmi::Variable X, Y, Ah, Bh, Ch, Dh, gamma;
  bool gamma_is_variable = true;
  int main_lmi = -1;  ///< index of the bounded-real LMI
};

/// The change-of-variables LMI (size 4n + nw + nz) of plant `P` (channels as in
/// PlantChannels, D22 ignored: the caller loop-shifts). Without gamma_fixed the
/// objective is gamma; with it gamma is that constant.
/// bounded = false leaves out the variable bounds (the LMI whose infimum is gamma_opt).
SynthesisLmi BuildSynthesisLmi(const lft::StateSpace& P, const Channels& ch,
                              std::optional<double> gamma_fixed = std::nullopt,
                              bool bounded = true);

}  // namespace hinfdob::synth
