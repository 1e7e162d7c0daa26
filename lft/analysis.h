// Poles, zeros, stability, minimal realization and balancing of discrete models.
#pragma once

#include <vector>

#include "lft/polynomial.h"
#include "lft/state_space.h"

namespace hinfdob::lft {

/// Default rank tolerance of MinimalRealization, relative to max(||A||, ||B||)
/// (resp. ||C||): sqrt(machine epsilon), as MATLAB's minreal. Modes whose
/// controllability or observability singular values fall below it are removed;
/// near pole-zero cancellations above it are kept.
inline constexpr double kMinrealRelTol = 1.4901161193847656e-08;

/// Relative tolerance of the PBH rank test in Uncontrollable/UnobservableModes:
/// sigma_min([lambda I - A, B]) <= kPbhRelTol * (1 + ||[A B]||) counts as rank loss.
/// Eigenvalues of a 9th-order plant are accurate to ~1e-12 relative; 1e-8 leaves
/// margin for that and for clustered modes.
inline constexpr double kPbhRelTol = 1e-8;

/// Eigenvalues of A, sorted by SortRoots, conjugate pairs exact.
Roots Poles(const StateSpace& sys);

/// max |eig(A)| (0 for a static gain).
double SpectralRadius(const StateSpace& sys);

/// Schur stability with a margin: spectral radius < 1 - margin.
bool IsStable(const StateSpace& sys, double margin = 0.0);

/// Finite invariant zeros of a square system: finite generalized eigenvalues of
/// the pencil z [I 0; 0 0] - [A B; C D], by QZ on the balanced pencil.
/// A computed pole this close to z = 1 is an integrator: a double pole at 1
/// comes out of eig() split by ~sqrt(eps) = 1.5e-8, so the margin is generous.
inline constexpr double kIntegratorPoleTol = 1e-6;
/// Eigenvalues with |alpha| > kInfiniteEigRatio |beta| count as infinite.
Roots InvariantZeros(const StateSpace& sys);
inline constexpr double kInfiniteEigRatio = 1e10;

/// Squared-Smith doubling stops once the added term A^(2^k) P A^(2^k)' is below
/// this fraction of ||P||: the sum's next terms are then below rounding.
inline constexpr double kH2DoublingRelTol = 1e-17;

/// H2 norm of a stable discrete system: sqrt(trace(C P C' + D D')), P the
/// controllability Gramian (P = A P A' + B B', by squared-Smith doubling).
/// For white noise of unit variance at the inputs it is the RMS of the outputs'
/// stationary response (summed over outputs). Throws std::domain_error for an
/// unstable or non-finite system.
double H2Norm(const StateSpace& sys);

/// Orthogonal staircase (Kalman) reduction to the controllable part of (A, B):
/// ranks are decided by SVD with threshold rel_tol * max(||A||, ||B||, 1).
StateSpace ControllablePart(const StateSpace& sys, double rel_tol = kMinrealRelTol);
/// The observable part, by duality.
StateSpace ObservablePart(const StateSpace& sys, double rel_tol = kMinrealRelTol);
/// Controllable and observable part (orthogonal transformations only).
StateSpace MinimalRealization(const StateSpace& sys, double rel_tol = kMinrealRelTol);

/// Diagonal state scaling T = diag(2^k) (exact in floating point) that balances
/// the 1-norms of the rows and columns of [A B; C 0] belonging to each state,
/// as LAPACK's gebal does for A alone. Poles and transfer function are unchanged.
StateSpace Balance(const StateSpace& sys);

/// Eigenvalues lambda of A with |lambda| >= 1 - margin (i.e. unstable or close to
/// it) that are uncontrollable from B (PBH test, kPbhRelTol).
Roots UncontrollableModes(const StateSpace& sys, double margin = 0.0);
/// Same for unobservable modes of (C, A).
Roots UnobservableModes(const StateSpace& sys, double margin = 0.0);

/// PBH measure: sigma_min([lambda I - A, B]) / (1 + ||[A B]||) for one eigenvalue;
/// small values mean lambda is (nearly) uncontrollable.
double ControllabilityMeasure(const StateSpace& sys, Complex lambda);
double ObservabilityMeasure(const StateSpace& sys, Complex lambda);

}  // namespace hinfdob::lft
