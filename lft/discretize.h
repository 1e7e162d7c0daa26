// Continuous-time SISO models made discrete: zero-order hold (exact, with a
// fractional input delay by the modified z-transform, as MATLAB's c2d does
// with an InputDelay), Tustin (optionally prewarped) and matched pole-zero;
// and the check of a discrete model against the continuous response it came from.
#pragma once

#include <Eigen/Dense>

#include "lft/state_space.h"
#include "lft/transfer_function.h"

namespace hinfdob::lft {

/// x' = A x + B u, y = C x + D u (SISO; A may be 0 x 0: a static gain).
struct ContinuousModel {
  Eigen::MatrixXd A, B, C, D;
};

/// C (s I - A)^-1 B + D at s.
Complex ContinuousResponse(const ContinuousModel& c, Complex s);

/// The realization of a zpk in s (the same algebra as ZpkToSs, in s).
ContinuousModel ContinuousFromZpk(const Zpk& zpk_s);

/// MATLAB's makeweight: W(s) = (hf s + dc w) / (s + w) with |W(0)| = dc,
/// |W(inf)| = hf and |W(j 2 pi freq_hz)| = mag, w = 2 pi f sqrt((mag^2 - hf^2) /
/// (dc^2 - mag^2)); mag strictly between dc and hf (hf = 0: a low-pass), as zpk in s.
Zpk MakeWeight(double dc, double hf, double freq_hz, double mag);

/// Zero-order hold at ts with the input delayed by delay_s >= 0 seconds: with
/// delay_s = N ts + eps (0 <= eps < ts) the held input reaches the plant eps
/// into each period, so x[k+1] = Phi x[k] + Gamma1 v[k-1] + Gamma0 v[k] with
/// v[k] = u[k - N], Gamma0 = int_0^{ts-eps} e^{A s} ds B and Gamma1 =
/// int_{ts-eps}^{ts} e^{A s} ds B, both from one matrix exponential of
/// [[A, B], [0, 0]] each (exact, not a series). States: the model's, one
/// more when eps > 0, N for the whole samples.
StateSpace DiscretizeZoh(const ContinuousModel& c, double ts, double delay_s = 0.0);

/// Tustin's bilinear map s = alpha (z - 1)/(z + 1), alpha = 2/ts, or with a
/// prewarp frequency f > 0, alpha = w / tan(w ts / 2) (w = 2 pi f), so that
/// the response at f is exact. Ad = (alpha I - A)^-1 (alpha I + A),
/// Bd = sqrt(2 alpha) (alpha I - A)^-1 B, Cd = sqrt(2 alpha) C (alpha I - A)^-1,
/// Dd = D + C (alpha I - A)^-1 B.
StateSpace DiscretizeTustin(const ContinuousModel& c, double ts, double prewarp_hz = 0.0);

/// Matched pole-zero: poles and finite zeros map by z = e^{s ts}; of r zeros
/// at infinity, r - 1 go to z = -1 (a strictly proper model keeps one sample
/// of delay, a proper one none); the gain matches |H| at s = j w0, w0 =
/// kMatchedGainTheta / ts (a low frequency defined with poles or zeros at s = 0).
inline constexpr double kMatchedGainTheta = 1e-3;
Zpk DiscretizeMatched(const Zpk& zpk_s, double ts);

/// The check of a discretization: the largest difference between Hd(e^{j w ts})
/// and Hc(j w) e^{-j w delay_s}, relative to |Hc| there (floored at 1e-6 of
/// its peak, for zeros), over kDiscretizationCheckPoints log-spaced w ts in
/// [kDiscretizationCheckThetaMin, kDiscretizationCheckTheta], divided by the
/// allowance kDiscretizationTol w ts: every method here agrees with the
/// continuous model to first order in w ts well below Nyquist (the zero-order
/// hold's half-sample lag is w ts / 2 for an integrator, Tustin's and the
/// matched map's error is second order), so a value above 1 is a wrong model
/// (a pole beyond Nyquist, a unit error), not the method.
inline constexpr int kDiscretizationCheckPoints = 64;
inline constexpr double kDiscretizationCheckThetaMin = 1e-4;
inline constexpr double kDiscretizationCheckTheta = 0.3;
inline constexpr double kDiscretizationTol = 2.0;
double DiscretizationMismatch(const ContinuousModel& c, const StateSpace& d, double delay_s);

}  // namespace hinfdob::lft
