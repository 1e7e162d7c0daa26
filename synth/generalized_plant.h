// The generalized plant of the DOB problem (docs/design/problem.md, the letter's Fig. 10).
//
//   y_m = G (u_e + d) + n,  u = -C y_m,  u_e = u - d_hat,  n = Wn n',  d = Wd d',  z = d - d_hat
//
// P maps [n', d', d_hat] to [z, u_e, y_m]; the DOB D = [D1 D2] closes d_hat = D [u_e; y_m].
#pragma once

#include <string>
#include <vector>

#include "lft/polynomial.h"
#include "lft/state_space.h"
#include "synth/channels.h"

namespace hinfdob::synth {

/// The four SISO models of a DOB problem, all with the same Ts.
struct DobModels {
  lft::StateSpace plant;        ///< G, strictly proper
  lft::StateSpace baseline;     ///< C, proper; u = -C y_m
  lft::StateSpace noise_weight;        ///< Wn, stable, proper
  lft::StateSpace disturbance_weight;  ///< Wd, stable, proper
};

/// Channel layout of P.
struct PlantChannels {
  static constexpr int kNoise = 0, kDisturbance = 1, kDhat = 2;  // inputs
  static constexpr int kZ = 0, kUe = 1, kYm = 2;                 // outputs
  static constexpr int nw = 2, nu = 1, nz = 1, ny = 2;
};
/// The DOB problem's layout (PlantChannels): w = [n', d'], u = d_hat, z, y = [u_e, y_m].
inline constexpr Channels kDobChannels{PlantChannels::nw, PlantChannels::nu, PlantChannels::nz, PlantChannels::ny};

/// Relative rank tolerance for the feedthrough blocks D12, D21 (singular values
/// below kRankRelTol * max(1, ||D||) count as zero). The blocks are built from the
/// models' exact feedthroughs, so a structurally zero direction is zero to rounding.
inline constexpr double kRankRelTol = 1e-10;

/// A mode the DOB cannot move: uncontrollable from d_hat or unobservable from
/// [u_e, y_m], and on or near the unit circle.
struct FixedMode {
  lft::Complex pole;
  bool uncontrollable = false;
  bool unobservable = false;
};

struct PlantChecks {
  bool baseline_stable = false;
  double baseline_spectral_radius = 0.0;
  bool stabilizable = false;  ///< (A, B2): every mode with |z| >= 1 controllable from d_hat
  bool detectable = false;    ///< (C2, A): every mode with |z| >= 1 observable from [u_e, y_m]
  int rank_D12 = 0;
  int rank_D21 = 0;
  bool d21_full_row_rank = false;  ///< false = singular problem (Riccati methods do not apply)
  double norm_D22 = 0.0;           ///< != 0: loop shift needed
  std::vector<FixedMode> fixed_modes;  ///< |z| >= 1 - kFixedModeMargin
  std::vector<std::string> notes;      ///< human-readable explanations
};

/// Fixed modes with |z| above 1 - kFixedModeMargin are reported: they bound the
/// closed-loop spectral radius from below whatever the DOB is.
inline constexpr double kFixedModeMargin = 1e-2;

struct GeneralizedPlant {
  lft::StateSpace P;              ///< minimal, balanced; inputs [n', d', d_hat], outputs [z, u_e, y_m]
  lft::StateSpace baseline_loop;  ///< closed loop of G and C (d -> y_m), for its poles
  /// The DOB's estimation problem, without the baseline: states of G, Wn, Wd
  /// (minimal, balanced), inputs [n', d', d_hat, u_e], outputs [z, y_m]. u_e is
  /// what the DOB measures of the plant input, a KNOWN input here (G is driven by
  /// u_e + d), and d_hat moves no state (column kDhat of B is 0): the DOB is an
  /// observer of this plant, and the closed loop with the real P is exactly its
  /// estimation error (synth's "estimator" formulation). Unlike P's, its
  /// measurement y_m carries noise in every direction (D21 = [Wn(inf) 0]), so
  /// its LMI has none of the recession directions P's singular pencil causes.
  lft::StateSpace estimation;
  static constexpr int kUeKnown = 3;  ///< column of u_e in estimation.B / D
  int expected_order = 0;         ///< order(G) + order(C) + order(Wn) + order(Wd)
  PlantChecks checks;
};

/// Builds P from the four models through lft::Connect (append, then the static
/// wiring above), reduces it to a minimal realization and balances it, and runs
/// the checks. Throws std::invalid_argument on mismatched sample times or
/// non-SISO models.
GeneralizedPlant BuildGeneralizedPlant(const DobModels& models);

/// Closed loop of G and C alone: d -> y_m with y_m = G (d - C y_m).
lft::StateSpace BaselineLoop(const DobModels& models);

/// Formats a root as "0.9996" or "0.2+0.1i" (%.6g).
std::string FormatRoot(const lft::Complex& r);

}  // namespace hinfdob::synth
