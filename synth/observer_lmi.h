// The observer-form LMI of an output-estimation problem (the DOB problem):
// smaller than the change of variables and with nothing to invert.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Dense>

#include "lft/state_space.h"
#include "lmi/lmi_model.h"
#include "synth/channels.h"

namespace hinfdob::synth {

/// The observer-form LMI of an output-estimation problem (D12 square and
/// invertible, A - B2 D12^-1 C1 stable: the DOB problem, where z = d - d_hat
/// and P12's zeros are stable). The controller is an observer of the plant,
///   x^+ = A x^ + B2 u + L (y - C2 x^ - D22 u),
///   (D12 - M D22) u = -C1 x^ - M (y - C2 x^),
/// and the closed loop from w to z is exactly the estimation error system
///   (A - L C2, B1 - L D21, C1 - M C2, D11 - M D21)
/// (the other closed-loop modes are those of A - B2 D12^-1 C1). Bounded real
/// lemma with W = P L:
///   [P, PA - W C2, PB1 - W D21, 0; *, P, 0, (C1 - M C2)^T; *, *, gI, (D11 - M D21)^T; *, *, *, gI] >= 0.
/// Eliminating (W, M) leaves exactly the filtering condition of FilteringSdp, so
/// its infimum is gamma_opt of the DOB problem (the change-of-variables LMI's
/// X-half is satisfied as X -> inf). Size 2n + nw + nz, n(n+1)/2 + n ny + nz ny
/// (+1) variables instead of ~2n^2, and no I - XY to invert: the LMI's gamma is
/// the closed loop's norm. No gamma_fixed: gamma is the variable to minimize.
/// bounded: adds P <= R I, ||[W; M]|| <= R and W^T P^-1 W <= l2 I. T (optional):
/// P is the plant in state coordinates x = T x~, and the first two bounds stay on
/// the original coordinates' P = T^-T P~ T^-1 and W = T^-T W~, which makes the
/// LMI a congruence of the one in the original coordinates (same feasible set,
/// same barrier up to a constant).
struct ObserverLmi {
  lmi::LmiProblem problem;
  lmi::Variable P, W, M, gamma;
  bool gamma_is_variable = true;
};
ObserverLmi BuildObserverLmi(const lft::StateSpace& P, const Channels& ch,
                             std::optional<double> gamma_fixed = std::nullopt,
                             bool bounded = true, const Eigen::MatrixXd& T = Eigen::MatrixXd());

/// Whether the plant is an output-estimation problem the observer LMI solves:
/// nz == nu, D12 invertible (rcond > lft::kWellPosedRcond) and A - B2 D12^-1 C1
/// Schur stable. `why` says which condition failed.
bool IsOutputEstimation(const lft::StateSpace& P, const Channels& ch, std::string* why = nullptr);

}  // namespace hinfdob::synth
