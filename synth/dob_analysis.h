// Frequency-domain analysis of a DOB in its loop (paper Figs. 11-13): the loop
// gains at the plant input with and without the DOB, their margins, and the
// disturbance-estimation bandwidth and noise amplification of d_hat.
//
//   y_m = G (u_e + d) + n,  u = -C y_m,  u_e = u - d_hat,  d_hat = D1 u_e + D2 y_m
//
// Broken at the plant input, the controller side maps y_m to -u_e with
//   L0 = C G (baseline),   L_dob = (C + D2) G / (1 + D1)   (negative feedback).
#pragma once

#include <string>

#include "lft/margins.h"
#include "lft/state_space.h"
#include "synth/generalized_plant.h"

namespace hinfdob::synth {

struct DobLoops {
  lft::StateSpace G, C, D1, D2;
  lft::StateSpace L0, L_dob;            ///< loop gains at the plant input
  lft::StateSpace S0, S_dob;            ///< input sensitivities 1 / (1 + L)
  lft::StateSpace d_to_dhat, n_to_dhat; ///< unweighted closed loop, d and n to d_hat
};

/// L_dob alone (what the conventional DOB's tuning loop needs, without the rest).
lft::StateSpace DobLoopGain(const lft::StateSpace& G, const lft::StateSpace& C, const lft::StateSpace& dob);

/// Builds the loops of `dob` (inputs [u_e, y_m], output d_hat) around m.plant
/// and m.baseline (the weights are not used). Throws std::domain_error if an
/// interconnection is ill-posed (1 + D1(inf) = 0).
DobLoops BuildDobLoops(const DobModels& m, const lft::StateSpace& dob);

/// The band where |d -> d_hat| stays within +-kBandDb of 0 dB, from the lowest
/// frequency up (low = 0 when it starts inside the band), its -3 dB bandwidth
/// (the first frequency where it falls below -3 dB) and the peaks of both
/// channels. Frequencies in Hz; NaN where there is no such frequency.
inline constexpr double kBandDb = 1.0;
struct EstimationBandwidth {
  double band_low_hz = 0.0, band_high_hz = 0.0;
  double bw_3db_hz = 0.0;
  /// |d -> d_hat| at DC (z = 1) in dB: 0 for an unbiased estimate of a constant d.
  double dc_gain_db = 0.0;
  /// Why band_low_hz/band_high_hz or bw_3db_hz are NaN, in words ("" when both exist).
  std::string band_why, bw_3db_why;
  double d_peak_db = 0.0, d_peak_hz = 0.0;
  double n_peak_db = 0.0, n_peak_hz = 0.0;
};

struct DobAnalysis {
  lft::LoopMargins baseline, with_dob;
  EstimationBandwidth bandwidth;
};

DobAnalysis AnalyzeDob(const DobModels& m, const lft::StateSpace& dob);
/// The same from loops already built (synth and bode also write their Bode data).
DobAnalysis Analyze(const DobLoops& loops);
EstimationBandwidth Bandwidth(const DobLoops& loops);

}  // namespace hinfdob::synth
