// SISO transfer functions in z: polynomial (tf) and zero-pole-gain (zpk) forms,
// and conversions to and from state space.
#pragma once

#include <Eigen/Dense>

#include "lft/polynomial.h"
#include "lft/state_space.h"

namespace hinfdob::lft {

/// H(z) = num(z) / den(z), coefficients in descending powers of z.
struct Tf {
  Eigen::VectorXd num;
  Eigen::VectorXd den;
  double Ts = 0.0;
};

/// H(z) = gain * prod(z - zeros) / prod(z - poles). Complex roots in exact conjugate pairs.
struct Zpk {
  Roots zeros;
  Roots poles;
  double gain = 0.0;
  double Ts = 0.0;
};

Complex Evaluate(const Tf& h, Complex z);
Complex Evaluate(const Zpk& h, Complex z);

/// Roots of numerator and denominator; leading zeros of num are dropped (num == 0
/// gives gain 0 and no zeros). Throws std::invalid_argument if den is empty or zero.
Zpk TfToZpk(const Tf& h);

/// Expands the factors; den is monic.
Tf ZpkToTf(const Zpk& h);

/// State-space realization of a proper zpk model as a cascade of first- and
/// second-order sections (real modal 2x2 blocks for complex pole pairs, each
/// section carrying the zeros nearest its poles), diagonally balanced. No
/// companion form of the whole polynomial is ever built, so high orders and
/// poles near z = 1 stay well conditioned. Throws std::invalid_argument if improper.
StateSpace ZpkToSs(const Zpk& h);

/// ZpkToSs(TfToZpk(h)).
StateSpace TfToSs(const Tf& h);

/// Zeros, poles and gain of a SISO state-space model: the model is first reduced
/// to a minimal realization (MinimalRealization's default tolerance), the poles
/// are eig(A), the zeros the finite invariant zeros up to kZeroAtInfinityRatio
/// times max(1, |poles|) (larger ones are zeros at infinity: they come from a
/// numerically zero Markov parameter), the gain a least-squares match of the
/// response at kGainMatchPoints points on the unit circle. Throws
/// std::invalid_argument if the model is not SISO.
Zpk SsToZpk(const StateSpace& sys);
/// A zero at |z| = R beyond this ratio changes the response on the unit circle by
/// less than 1/R relative against a zero at infinity with -R in the gain: below
/// 1e-8, i.e. under float32 resolution, while genuine zeros of identified plants
/// and DOBs lie within 1e3 of the unit circle.
inline constexpr double kZeroAtInfinityRatio = 1e8;
/// Points theta = pi (i + 1/2) / N, i < N, of the gain match (off z = +-1, where
/// integrators and differentiators put their roots).
inline constexpr int kGainMatchPoints = 16;

/// ZpkToTf(SsToZpk(sys)).
Tf SsToTf(const StateSpace& sys);

/// Tustin (bilinear) discretization of a proper continuous-time H(s) = num(s)/den(s)
/// (descending powers of s): s = (2/ts) (z - 1)/(z + 1). Stable poles map inside the
/// unit circle, DC gain is kept. Throws std::invalid_argument if improper.
Tf Bilinear(const Eigen::VectorXd& num_s, const Eigen::VectorXd& den_s, double ts);

}  // namespace hinfdob::lft
