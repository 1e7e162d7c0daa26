// A certified lower bound on the optimal H-infinity norm, valid for every
// causal controller: the finite-horizon zero-output disturbance.
//
// Take P with inputs [w (nw), u (nu)] and outputs [z (nz), y (ny)], and a
// disturbance w on [0, k) that keeps the measured outputs identically zero on
// [0, k) while u = 0. A causal controller starting at rest sees y = 0, so it
// outputs u = 0 there: the closed loop follows the open loop on [0, k), and
//
//   ||T_K||_inf >= ||z_[0,k)|| / ||w||      for EVERY causal K (any order, even
//                                           time-varying; stabilizing or not).
//
// The best such w for a horizon k is the top right singular vector of Tz N,
// N an orthonormal basis of null(Ty) (Tz, Ty the block lower-triangular
// Toeplitz maps w -> z, w -> y on [0, k)). By the Arveson distance formula
// (Davis-Kahan-Weinberger for the staircase pattern), the largest such ratio
// over k is the finite-horizon causal optimum, which increases to gamma_opt
// as k grows: the bound is tight, not only valid (docs/design/lower_bound.md has
// the values reached against CSDP's optima).
//
// Why not the LMI's dual: on the DOB problem it has no interior (P21 has normal
// rank 1 since u_e = -C y_m when d_hat = 0), so an approximate dual point cannot
// be rounded to a feasible one. This bound is the dual of the finite-horizon
// problem min over causal F of ||Tz - F Ty||, whose dual (Z = 0 is interior)
// is well posed.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lft/state_space.h"
#include "synth/channels.h"

namespace hinfdob::synth {

/// Horizon schedule and stopping rule of ZeroOutputLowerBound.
struct ZeroOutputOptions {
  int initial_horizon = 96;
  int max_horizon = 768;  ///< the dense step costs O(k^3) (docs/benchmarks.md has its times)
  /// Stop when the certificate's energy in the first quarter of the window is
  /// below this fraction of its total: the worst-case disturbance then lives
  /// well inside the window and a longer one gains about as little.
  double head_energy_tol = 1e-8;
  /// ... or when a horizon 1.5x longer raised the bound by less than this
  /// (relative): a worst case that is stationary rather than a transient (the
  /// norm peaks at a frequency the window must resolve) spreads over the whole
  /// window and the bound converges slowly, from below (about 1/k^2).
  double gain_tol = 1e-6;
};

/// How the best certificate of a horizon is found (ZeroOutputLowerBoundAt):
/// kHouseholder: an orthonormal basis of null(Ty) by QR (any number of zeroed
/// outputs); kZeroDynamics: one zeroed output, through its output-zeroing
/// system (a third of the flops); kAuto: kZeroDynamics where it applies and certifies, else kHouseholder.
enum class ZeroOutputRoute { kAuto, kHouseholder, kZeroDynamics };

struct ZeroOutputBound {
  bool ok = false;
  std::string route;           ///< "zero_dynamics" or "householder": the route that produced it
  std::string why;             ///< when !ok
  double gamma = 0.0;          ///< ||z|| / ||w|| of `disturbance`, from the step-by-step simulation
  int horizon = 0;             ///< k, samples
  double residual = 0.0;       ///< ||y|| / ||w|| on [0, k), all ny measured outputs (0 in exact arithmetic)
  double head_energy = 0.0;    ///< fraction of ||w||^2 in [0, k/4)
  double gamma_shorter = 0.0;  ///< the bound at the previous horizon of the schedule (0 when none)
  Eigen::MatrixXd disturbance; ///< k x nw, the certificate w
  Eigen::MatrixXd response;    ///< k x (nz + ny), [z, y] of the open loop (u = 0) driven by w
  double time_s = 0.0;
};

/// Largest measured output residual ||y|| / ||w|| a certificate may have. A DOB
/// responds to a residual, so it must be rounding-level; measured 1e-16..1e-15
/// on the example and orders 14-44.
inline constexpr double kZeroOutputResidualTol = 1e-10;
/// Relative threshold on the diagonal of R in the QR of Ty^T: the rows kept at
/// zero must be independent (else they are not a valid parametrization of null(Ty)).
inline constexpr double kZeroOutputRankTol = 1e-12;

/// The zero-output bound for P (layout above). `zeroed` lists the rows of y
/// (0-based within y) whose Toeplitz map is nulled; it must have full row rank
/// on the horizon. Rows left out must vanish with them exactly (for the DOB:
/// u_e = -C y_m once y_m = 0 and d_hat = 0), which the simulation checks: every
/// one of the ny outputs enters `residual`.
ZeroOutputBound ZeroOutputLowerBound(const lft::StateSpace& P, const Channels& ch,
                                     const std::vector<int>& zeroed, const ZeroOutputOptions& options = {});

/// The bound for one horizon k (no schedule). For tests and the schedule.
/// `start` (optional): a certificate of a horizon <= k (its `disturbance`),
/// where the zero-dynamics route starts its iteration (padded with zeros at
/// the front it is a certificate of this horizon with the same ratio); the
/// result is the same best certificate, reached in fewer steps. Ignored unless
/// it has nw columns and 1..k rows, and by the Householder route.
ZeroOutputBound ZeroOutputLowerBoundAt(const lft::StateSpace& P, const Channels& ch,
                                       const std::vector<int>& zeroed, int k,
                                       ZeroOutputRoute route = ZeroOutputRoute::kAuto,
                                       const Eigen::MatrixXd* start = nullptr);

/// A lower bound on the H-infinity norm of the closed loop for EVERY controller
/// (any order, stabilizing or not): on the unit circle T = P11 + P12 Q P21 for
/// some Q (Q = K (I - P22 K)^-1), so T xi = P11 xi for xi in null(P21) and
/// eta^* T = eta^* P11 for eta in null(P12^*) (Parrott). The bound is the largest
/// of ||P11 xi|| and ||eta^* P11|| over a log grid of `points` frequencies (a grid
/// maximum is a lower bound of the supremum, so the grid is safe, not approximate).
/// Null spaces by SVD with singular values below kNullRankTol * sigma_max.
/// Ignores causality, hence usually far below gamma_opt; it is what can be
/// certified when the LMI's dual has no interior (docs/design/lower_bound.md).
double PointwiseLowerBound(const lft::StateSpace& P, const Channels& ch, int points = 4000,
                           double* peak_w = nullptr);
/// Relative singular-value threshold of PointwiseLowerBound: P21 of the DOB
/// problem has sigma_2 / sigma_1 <= 1.3e-13 at every frequency (its normal rank
/// is 1: u_e = -C y_m when d_hat = 0); regular directions are far above 1e-9.
inline constexpr double kNullRankTol = 1e-9;

}  // namespace hinfdob::synth
