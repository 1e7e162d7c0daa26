// The damped Newton centering of the barrier (lmi/newton.h) on analytic
// centers known in closed form, and where there is none.
#include "lmi/newton.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lmi/sdp_solver.h"

namespace hinfdob::lmi {
namespace {

// {x : [1 x1; x1 1] PSD, 0 <= x2 <= 3}: -log det = -log(1 - x1^2) - log x2 -
// log(3 - x2), whose minimizer (the analytic center) is x1 = 0, x2 = 3/2.
SdpProblem DiskAndInterval() {
  SdpProblem p;
  p.block_sizes = {2, -2};
  p.c = Eigen::VectorXd::Zero(2);
  p.F = {{{0, 0, 0, -1.0}, {0, 1, 1, -1.0}, {1, 1, 1, -3.0}},  // -F_0
         {{0, 0, 1, 1.0}},
         {{1, 0, 0, 1.0}, {1, 1, 1, -1.0}}};
  p.Validate();
  return p;
}

TEST(CenterByNewton, ReachesTheAnalyticCenterFromFarAway) {
  const SdpProblem p = DiskAndInterval();
  internal::BarrierOracle o(p);
  Eigen::VectorXd x0(2);
  x0 << 0.99, 0.001;  // near two faces: the damped phase first, then full steps
  const internal::NewtonCentering nc = internal::CenterByNewton(o, p.c, 1.0, x0, 1e-10, 100, 1e6);
  ASSERT_TRUE(nc.centered);
  EXPECT_LE(nc.delta, 1e-10);
  EXPECT_NEAR(nc.x[0], 0.0, 1e-9);
  EXPECT_NEAR(nc.x[1], 1.5, 1e-9);
  EXPECT_LE(nc.iterations, 25);
  EXPECT_GE(nc.iterations, 3);
  // the oracle is left at the returned point
  Eigen::VectorXd g = o.grad();
  EXPECT_LE(g.norm(), 1e-8);
  // and the solver's answer to the feasibility problem is the same center
  // (centered to a decrement of 1e-8: within about that of it in H's norm)
  SdpSolverOptions so;
  so.centering_delta = 1e-8;
  const SdpResult r = IpoptSdpSolver().Solve(p, so);
  ASSERT_EQ(r.status, SdpStatus::kOptimal) << r.message;
  EXPECT_NEAR(r.x[0], 0.0, 1e-7);
  EXPECT_NEAR(r.x[1], 1.5, 1e-7);
}

// On an interval the Newton direction points at the center, so the exact
// minimizer along it (the damped phase's step) is the center itself: one
// step where Nesterov's damped 1 / (1 + delta) creeps away from the face by
// about 1.5x per step (about 30 steps from 1e-6).
TEST(CenterByNewton, TakesTheExactMinimizerAlongTheNewtonDirection) {
  SdpProblem p;  // {x : 0 <= x <= 1}, center 1/2
  p.block_sizes = {-2};
  p.c = Eigen::VectorXd::Zero(1);
  p.F = {{{0, 1, 1, -1.0}}, {{0, 0, 0, 1.0}, {0, 1, 1, -1.0}}};
  p.Validate();
  internal::BarrierOracle o(p);
  const internal::NewtonCentering nc =
      internal::CenterByNewton(o, p.c, 1.0, Eigen::VectorXd::Constant(1, 1e-6), 1e-8, 100, 1e6);
  ASSERT_TRUE(nc.centered);
  EXPECT_NEAR(nc.x[0], 0.5, 1e-12);
  EXPECT_LE(nc.iterations, 3);
}

// Once the decrement is within delta_stop, one full step more: the point ends
// at about delta_stop^2 (quadratic convergence), not anywhere within delta_stop.
TEST(CenterByNewton, EndsWellInsideItsTolerance) {
  const SdpProblem p = DiskAndInterval();
  internal::BarrierOracle o(p);
  Eigen::VectorXd x0(2);
  x0 << 0.3, 1.0;
  const internal::NewtonCentering nc = internal::CenterByNewton(o, p.c, 1.0, x0, 1e-2, 100, 1e6);
  ASSERT_TRUE(nc.centered);
  EXPECT_LE(nc.delta, 1e-4);
  EXPECT_NEAR(nc.x[0], 0.0, 1e-4);
  EXPECT_NEAR(nc.x[1], 1.5, 1e-4);
}

TEST(CenterByNewton, ReportsNoCenterOnAnUnboundedSetOrAtTheIterationLimit) {
  // {x : x >= 0}: -log x has no minimizer; each Newton step doubles x.
  SdpProblem p;
  p.block_sizes = {-1};
  p.c = Eigen::VectorXd::Zero(1);
  p.F = {{}, {{0, 0, 0, 1.0}}};
  p.Validate();
  internal::BarrierOracle o(p);
  const internal::NewtonCentering nc =
      internal::CenterByNewton(o, p.c, 1.0, Eigen::VectorXd::Ones(1), 1e-6, 1000, 1e6);
  EXPECT_FALSE(nc.centered);
  EXPECT_GE(nc.x[0], 1e6);
  EXPECT_LE(nc.iterations, 60);
  // a bounded set with too few iterations allowed
  const SdpProblem q = DiskAndInterval();
  internal::BarrierOracle oq(q);
  Eigen::VectorXd x0(2);
  x0 << 0.99, 0.001;
  const internal::NewtonCentering short_run = internal::CenterByNewton(oq, q.c, 1.0, x0, 1e-10, 2, 1e6);
  EXPECT_FALSE(short_run.centered);
  EXPECT_EQ(short_run.iterations, 2);
  EXPECT_GT(short_run.delta, 1e-10);
  // not strictly feasible at the start
  Eigen::VectorXd bad(2);
  bad << 2.0, 1.0;
  EXPECT_FALSE(internal::CenterByNewton(oq, q.c, 1.0, bad, 1e-10, 100, 1e6).centered);
}

}  // namespace
}  // namespace hinfdob::lmi
