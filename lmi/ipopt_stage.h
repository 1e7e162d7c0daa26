// Internal: the Ipopt stage of IpoptSdpSolver. One centering problem
//   minimize c^T x / mu - log det X(x)
// is one Ipopt solve (exact dense Hessian from the barrier oracle, Jacobi-scaled
// variables, MUMPS), stopped by our own Newton-decrement test; PathRunner keeps
// one Ipopt application for all the stages of a solve.
#pragma once

#include <chrono>
#include <memory>

#include <Eigen/Dense>

#include "lmi/barrier_oracle.h"
#include "lmi/sdp_options.h"

namespace hinfdob::lmi::internal {

using Clock = std::chrono::steady_clock;

struct StageOutcome {
  Eigen::VectorXd x;  ///< the centered point (x0 if Ipopt returned none)
  int iterations = 0;
  bool diverged = false;
};

class PathRunner {
 public:
  PathRunner(const SdpSolverOptions& o, Clock::time_point start);
  ~PathRunner();
  PathRunner(const PathRunner&) = delete;
  PathRunner& operator=(const PathRunner&) = delete;

  /// Seconds left of the solve's time limit.
  double Remaining() const;

  /// Centers from x0 at mu until the Newton decrement is at most delta_stop;
  /// with stop_var >= 0 (phase I) also stops as soon as x[stop_var] < stop_below.
  StageOutcome Center(BarrierOracle& o, const Eigen::VectorXd& c, double mu, const Eigen::VectorXd& x0,
                      double delta_stop, int stop_var = -1, double stop_below = 0.0);

 private:
  void Initialize();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const SdpSolverOptions& opt_;
  Clock::time_point start_;
};

}  // namespace hinfdob::lmi::internal
