// Discrete-time H-infinity norm by the level-set method.
#pragma once

#include <string>

#include <vector>

#include "lft/state_space.h"

namespace hinfdob::lft {

struct HinfNormOptions {
  /// Relative accuracy of the result: the true norm lies in [value, value * (1 + rel_tol)].
  double rel_tol = 1e-8;
  /// A pencil eigenvalue lambda counts as on the unit circle when
  /// | |lambda| - 1 | <= unit_circle_tol. Generous on purpose: spurious candidates
  /// cost one evaluation each (a candidate frequency is used only through the
  /// singular values measured there), a missed crossing would stop early.
  double unit_circle_tol = 1e-5;
  int max_iterations = 60;
};

struct HinfNormResult {
  double value = 0.0;          ///< ||G||_inf, attained at `peak_theta` (a lower bound within rel_tol)
  double upper_bound = 0.0;    ///< level with no unit-circle crossing: the norm is below it
  double peak_theta = 0.0;     ///< rad/sample in [0, pi]
  double peak_w = 0.0;         ///< rad/s = peak_theta / Ts
  bool stable = true;          ///< all poles strictly inside the unit circle
  bool finite = true;          ///< false when a pole lies on the unit circle (norm = inf)
  int iterations = 0;
};

/// ||G||_inf = max_theta sigma_max(G(e^{j theta})) of a discrete model, by the
/// Bruinsma-Steinbuch level-set iteration on the symplectic pencil: gamma is a
/// singular value of G(e^{j theta}) iff e^{j theta} is a generalized eigenvalue of
///
///   z [I, 0; -C^T C - C^T D R^-1 D^T C, -(A + B R^-1 D^T C)^T] - [A + B R^-1 D^T C, B R^-1 B^T; 0, -I],
///   R = gamma^2 I - D^T D  (gamma > sigma_max(D)).
///
/// Each level gamma = (1 + 2 tol) * lower bound; the midpoints of consecutive
/// crossing frequencies give the next lower bound (quadratic convergence); a
/// golden-section search polishes the peak. For an unstable model the value is
/// the L-infinity norm (the supremum on the unit circle) and `stable` is false.
/// Throws (never underestimates) when the crossings cannot be computed, and
/// std::domain_error on a model with a non-finite entry.
HinfNormResult HinfNorm(const StateSpace& sys, const HinfNormOptions& options = {});

/// The frequencies theta in [0, pi] (rad/sample, sorted) where gamma is a singular
/// value of G(e^{j theta}): the generalized eigenvalues of the pencil above with
/// ||lambda| - 1| <= uc_tol. Requires gamma > sigma_max(D). Eigenvalue accuracy
/// only: callers that need a crossing to rounding polish it on G itself.
///
/// The eigenvalues come from QZ; when QZ does not converge, from Francis QR on
/// the shift-and-inverted pencil (F - sigma E)^-1 E; when neither converges it
/// throws std::runtime_error (a crossing is never dropped silently: a missed
/// crossing would make HinfNorm stop below the norm). Non-finite data throw
/// std::domain_error. kShiftInvert skips QZ (to test the fallback).
enum class CrossingMethod { kQz, kShiftInvert };
std::vector<double> SingularValueCrossings(const StateSpace& s, double gamma, double uc_tol,
                                           CrossingMethod method = CrossingMethod::kQz);

}  // namespace hinfdob::lft
