// <name>_dob.h: the DOB for the flight code (contract.md), float32-safe.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "io/spec.h"
#include "lft/state_space.h"
#include "synth/dob_parts.h"
#include "synth/generalized_plant.h"

namespace hinfdob::io {

/// Real modal (block-diagonal) realization: 1x1 blocks for real poles, 2x2
/// [s w; -w s] blocks for complex pairs, each state scaled so its input and
/// output couplings have equal norm. Rounding a modal A to float32 moves each
/// pole by about eps_f |pole| (no polynomial coefficients involved), so poles
/// near z = 1 keep their distance to the unit circle.
lft::StateSpace ModalForm(const lft::StateSpace& sys, std::vector<int>* near_integrator = nullptr);

/// Poles within kNearIntegratorDistance of z = 1 are listed as near-integrator
/// states (the flight code may reset or clamp them).
inline constexpr double kNearIntegratorDistance = 1e-2;

/// Second-order sections of a zpk model in scipy's zpk2sos pairing and order
/// (poles nearest the unit circle last, gain in the first section), each row
/// {b0, b1, b2, a1, a2} of b(z)/a(z) with a = 1 + a1 z^-1 + a2 z^-2.
std::vector<std::array<double, 5>> ZpkToSos(const lft::Zpk& z);

struct Float32Check {
  bool stable = false;
  double spectral_radius = 0.0;
  double gamma = 0.0;            ///< closed-loop norm with the float32-rounded DOB
  double gamma_rel_change = 0.0; ///< |gamma_f32 / gamma - 1|
  double max_pole_shift = 0.0;   ///< largest |pole(f32) - pole(f64)| of the DOB
};

/// Rounds the modal DOB to float32 and closes it with the generalized plant in double.
Float32Check CheckFloat32(const synth::GeneralizedPlant& gp, const lft::StateSpace& modal_dob, double gamma);

/// The header text. Deterministic: the same inputs give the same bytes.
/// Identifiers start with <name>_dob (float) or <name>_dob_f64 (f64 = true,
/// literals "%.17g", for flight computers with a double FPU).
std::string GenerateHeader(const Spec& spec, const lft::StateSpace& modal_dob, const std::vector<int>& integrators,
                           const synth::DobParts& parts, double gamma, const Float32Check& f32, bool f64 = false);

/// "%.9g" of v rounded to float, as a C float literal (always a '.' or exponent, 'f' suffix).
std::string F(double v);

/// The self-test input sequence (k = 0..n-1) used in the header and its tests.
void SelfTestInput(int k, double* u, double* y_m);

}  // namespace hinfdob::io
