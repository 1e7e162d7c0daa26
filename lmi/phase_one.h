// Internal: the problem transformations of a solve (the variable box, phase I's
// problem) and phase I, which finds a strictly feasible start on the barrier
// path or a Farkas certificate of infeasibility.
#pragma once

#include <limits>

#include <Eigen/Dense>

#include "lmi/ipopt_stage.h"
#include "lmi/sdp_options.h"
#include "lmi/sdp_problem.h"

namespace hinfdob::lmi::internal {

/// p with a box |x_i| <= B appended as one diagonal block of size 2m (see phase_one.cpp).
SdpProblem WithBox(const SdpProblem& p, double B);

/// Phase I's problem: variables (x, t), minimize t subject to X(x) + t I PSD and t + T >= 0.
SdpProblem PhaseOneProblem(const SdpProblem& p, double T);

struct PhaseOneOutcome {
  bool found = false;                 ///< x is strictly feasible for p
  bool certified_infeasible = false;  ///< certificate is a Farkas matrix of orig
  bool box_limited = false;           ///< infeasible within the box only
  Eigen::VectorXd x;
  BlockMatrix certificate;
  double certificate_bound = -std::numeric_limits<double>::infinity();
  double last_t = 0.0;  ///< phase I's t where it stopped
  int iterations = 0;
};

/// Phase I from x on p = WithBox(orig, ...), at most `budget` Newton iterations.
PhaseOneOutcome RunPhaseOne(const SdpProblem& orig, const SdpProblem& p, const Eigen::VectorXd& x, PathRunner& runner,
                            const SdpSolverOptions& opt, int budget);

}  // namespace hinfdob::lmi::internal
