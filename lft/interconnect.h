// Interconnections of discrete state-space models. All models must share Ts.
//
// Everything is built on Connect(): static wiring around a block-diagonal
// (appended) system, with a well-posedness check on the algebraic loop.
#pragma once

#include <vector>

#include "lft/state_space.h"

namespace hinfdob::lft {

/// Smallest reciprocal condition number (1-norm estimate) accepted for the
/// algebraic-loop matrix I - Hy D of an interconnection. Below it the loop is
/// ill-posed: its solution amplifies rounding by more than 1e10.
inline constexpr double kWellPosedRcond = 1e-10;

/// y = b(a(u)): a's outputs feed b's inputs.
StateSpace Series(const StateSpace& a, const StateSpace& b);
/// y = a(u) + b(u).
StateSpace Parallel(const StateSpace& a, const StateSpace& b);
/// Block diagonal: inputs [u_a; u_b], outputs [y_a; y_b].
StateSpace Append(const StateSpace& a, const StateSpace& b);
/// Closed loop u_g = r + sign * k(y_g), output y_g. sign = -1 is negative feedback
/// (G/(1+GK) for SISO). Throws std::domain_error when ill-posed.
StateSpace Feedback(const StateSpace& g, const StateSpace& k, int sign = -1);
/// Rows/columns picked by index: outputs `out`, inputs `in` (in that order).
StateSpace Select(const StateSpace& sys, const std::vector<int>& out, const std::vector<int>& in);
/// Selects all outputs and the listed inputs (or all inputs and the listed outputs).
StateSpace SelectInputs(const StateSpace& sys, const std::vector<int>& in);
StateSpace SelectOutputs(const StateSpace& sys, const std::vector<int>& out);

/// Static wiring. `s` has inputs v and outputs y; v = Hy y + Hw w, and the result
/// maps w to Ky y + Kw w. Throws std::domain_error if I - Hy D is singular
/// (rcond < kWellPosedRcond), std::invalid_argument on shape mismatch.
StateSpace Connect(const StateSpace& s, const Eigen::MatrixXd& Hy, const Eigen::MatrixXd& Hw,
                   const Eigen::MatrixXd& Ky, const Eigen::MatrixXd& Kw);

/// Lower LFT F_l(P, K): P's last nu inputs are driven by K's outputs and P's last
/// ny outputs drive K's inputs (K is nu x ny). Result: w -> z.
StateSpace LftLower(const StateSpace& p, const StateSpace& k);
/// Upper LFT F_u(P, Delta): P's first Delta.outputs() inputs are driven by Delta,
/// and P's first Delta.inputs() outputs drive Delta. Result: remaining inputs ->
/// remaining outputs.
StateSpace LftUpper(const StateSpace& p, const StateSpace& delta);
/// Redheffer star product. P = [P11 P12; P21 P22] with P22 of size ny x nu;
/// Q = [Q11 Q12; Q21 Q22] with Q11 of size nu x ny. P's last ny outputs feed Q's
/// first ny inputs; Q's first nu outputs feed P's last nu inputs. Result inputs
/// [w_P; w_Q], outputs [z_P; z_Q].
StateSpace StarProduct(const StateSpace& p, const StateSpace& q, int nu, int ny);

}  // namespace hinfdob::lft
