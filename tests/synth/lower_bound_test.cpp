#include "synth/lower_bound.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "flexible_spec.h"
#include "io/format/spec.h"
#include "synth/hinf_synthesis.h"

namespace hinfdob::synth {
namespace {

using Eigen::MatrixXd;

// Layout of the toy plants: inputs [w1, w2, u], outputs [z, y].
constexpr int kNw = 2, kNu = 1, kNz = 1, kNy = 1;

// Static: z = w1 - u, y = w1 + s w2. The best estimate of w1 from y is the
// pointwise one, causal or not: gamma_opt = s / sqrt(1 + s^2), at every horizon.
TEST(ZeroOutputLowerBound, StaticFilteringClosedForm) {
  for (double s : {0.1, 1.0, 7.0}) {
    MatrixXd D(2, 3);
    D << 1, 0, -1,  //
        1, s, 0;
    const lft::StateSpace P(MatrixXd(0, 0), MatrixXd(0, 3), MatrixXd(2, 0), D, 0.01);
    for (int k : {1, 5, 40}) {
      const ZeroOutputBound b = ZeroOutputLowerBoundAt(P, {kNw, kNu, kNz, kNy}, {0}, k);
      ASSERT_TRUE(b.ok) << b.why;
      EXPECT_NEAR(b.gamma, s / std::sqrt(1 + s * s), 1e-13) << "s " << s << " k " << k;
      EXPECT_LE(b.residual, 1e-14);
    }
  }
}

// One-step delay: z_k = w1_k - u_k, y_k = w1_(k-1) + s w2_k. An impulse in w1 is
// seen one sample after it must be estimated, so every causal estimator has
// gain >= 1, and u = 0 achieves 1: gamma_opt = 1 for every s. The pointwise bound
// misses it (it ignores causality): s / sqrt(1 + s^2).
TEST(ZeroOutputLowerBound, DelayIsCausalityTheLmiDualMisses) {
  const double s = 0.5;
  MatrixXd B(1, 3), C(2, 1), D(2, 3);
  B << 1, 0, 0;
  C << 0, 1;
  D << 1, 0, -1,  //
      0, s, 0;
  const lft::StateSpace P(MatrixXd::Zero(1, 1), B, C, D, 0.01);
  const ZeroOutputBound b = ZeroOutputLowerBound(P, {kNw, kNu, kNz, kNy}, {0});
  ASSERT_TRUE(b.ok) << b.why;
  EXPECT_NEAR(b.gamma, 1.0, 1e-12);
  // the certificate: w1 at the last sample, nothing else
  const int k = b.horizon;
  EXPECT_NEAR(std::abs(b.disturbance(k - 1, 0)), 1.0, 1e-12);
  EXPECT_NEAR(b.disturbance.norm(), 1.0, 1e-12);
  EXPECT_NEAR(PointwiseLowerBound(P, {kNw, kNu, kNz, kNy}), s / std::sqrt(1 + s * s), 1e-9);
  // the schedule from a horizon of 1 (3k/2 = k there) still grows and ends
  ZeroOutputOptions o;
  o.initial_horizon = 1;
  o.max_horizon = 8;
  o.gain_tol = o.head_energy_tol = -1.0;  // never satisfied: only max_horizon ends it
  const ZeroOutputBound b8 = ZeroOutputLowerBound(P, {kNw, kNu, kNz, kNy}, {0}, o);
  ASSERT_TRUE(b8.ok) << b8.why;
  EXPECT_NEAR(b8.gamma, 1.0, 1e-12);
  EXPECT_EQ(b8.horizon, 8);  // 1, 2, 3, 4, 6, 8: every horizon certifies 1, ties keep the later
  EXPECT_NEAR(b8.gamma_shorter, 1.0, 1e-12);
}

// First-order low-pass disturbance seen through noise, a worst case that is
// stationary (the norm peaks at DC): the bound grows with the horizon (each
// horizon's certificate is valid, a longer one resolves the slow mode better)
// towards the pointwise bound, which is the causal optimum here too (a constant
// needs no prediction). The schedule stops on the gain, not the head energy.
TEST(ZeroOutputLowerBound, StationaryWorstCaseConvergesFromBelow) {
  // x+ = 0.9 x + w1; z = x - u; y = x + 0.3 w2
  MatrixXd A(1, 1), B(1, 3), C(2, 1), D(2, 3);
  A << 0.9;
  B << 1, 0, 0;
  C << 1, 1;
  D << 0, 0, -1,  //
      0, 0.3, 0;
  const lft::StateSpace P(A, B, C, D, 0.01);
  const double pointwise = PointwiseLowerBound(P, {kNw, kNu, kNz, kNy});
  double last = 0.0;
  for (int k : {2, 4, 8, 16, 32, 64, 128, 256}) {  // k = 1: z_0 = 0, nothing to certify
    const ZeroOutputBound b = ZeroOutputLowerBoundAt(P, {kNw, kNu, kNz, kNy}, {0}, k);
    ASSERT_TRUE(b.ok) << b.why;
    EXPECT_GE(b.gamma, last * (1 - 1e-12)) << k;
    EXPECT_LE(b.gamma, pointwise * (1 + 1e-9)) << k;
    std::printf("k %3d  bound %.9f  short of the pointwise bound by %.2e\n", k, b.gamma, 1 - b.gamma / pointwise);
    last = b.gamma;
  }
  const ZeroOutputBound s = ZeroOutputLowerBound(P, {kNw, kNu, kNz, kNy}, {0});
  ASSERT_TRUE(s.ok) << s.why;
  EXPECT_GT(s.head_energy, ZeroOutputOptions().head_energy_tol);  // spread over the window
  EXPECT_LT(s.gamma - s.gamma_shorter, ZeroOutputOptions().gain_tol * s.gamma);
  EXPECT_GE(s.gamma, last * (1 - 1e-12));
  EXPECT_GT(s.gamma, pointwise * (1 - 1e-5));
}

TEST(ZeroOutputLowerBound, RefusesWhatItCannotCertify) {
  MatrixXd D(3, 4);  // inputs [w1, w2, w3, u], outputs [z, y1, y2] with y2 = 2 y1
  D << 1, 0, 0, -1,  //
      1, 1, 0, 0,    //
      2, 2, 0, 0;
  const lft::StateSpace P(MatrixXd(0, 0), MatrixXd(0, 4), MatrixXd(3, 0), D, 0.01);
  ZeroOutputBound b = ZeroOutputLowerBoundAt(P, {3, 1, 1, 2}, {0, 1}, 4);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.why.find("dependent"), std::string::npos) << b.why;
  // nulling y1 alone is fine (y2 vanishes with it, exactly)
  b = ZeroOutputLowerBoundAt(P, {3, 1, 1, 2}, {0}, 4);
  EXPECT_TRUE(b.ok) << b.why;
  // y2 = y1 + w3: nulling y1 leaves y2 free, the residual check refuses
  MatrixXd D2 = D;
  D2(2, 2) = 1.0;
  D2(0, 2) = 1.0;  // and z = w1 + w3 - u, so the worst case uses w3
  const lft::StateSpace P2(MatrixXd(0, 0), MatrixXd(0, 4), MatrixXd(3, 0), D2, 0.01);
  b = ZeroOutputLowerBoundAt(P2, {3, 1, 1, 2}, {0}, 4);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.why.find("not zero"), std::string::npos) << b.why;
  // as many zeroed outputs as disturbances: no null space
  b = ZeroOutputLowerBoundAt(P, {3, 1, 1, 2}, {0, 1, 1}, 4);
  EXPECT_FALSE(b.ok);
}

// The two routes to a horizon's best certificate (an orthonormal null-space
// basis by Householder QR; the output-zeroing system) maximize the same ratio,
// so they must agree, on the DOB problem of the example's plant with flexible
// modes (order 14) and on a toy with two free disturbances.
TEST(ZeroOutputLowerBound, ZeroDynamicsRouteAgreesWithHouseholder) {
  using Ch = PlantChannels;
  const io::Spec spec = io::ParseSpec(testing::FlexibleSpec(14));
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  for (int k : {50, 200}) {
    const ZeroOutputBound h =
        ZeroOutputLowerBoundAt(gp.P, kDobChannels, {Ch::kYm - Ch::nz}, k, ZeroOutputRoute::kHouseholder);
    const ZeroOutputBound z =
        ZeroOutputLowerBoundAt(gp.P, kDobChannels, {Ch::kYm - Ch::nz}, k, ZeroOutputRoute::kZeroDynamics);
    ASSERT_TRUE(h.ok) << h.why;
    ASSERT_TRUE(z.ok) << z.why;
    EXPECT_EQ(h.route, "householder");
    EXPECT_EQ(z.route, "zero_dynamics");
    EXPECT_NEAR(z.gamma, h.gamma, 1e-12 * h.gamma) << "k " << k;
    EXPECT_LE(z.residual, 1e-13);
    // the worst-case disturbances are the same up to sign
    const double c = (z.disturbance.array() * h.disturbance.array()).sum() / (z.disturbance.norm() * h.disturbance.norm());
    EXPECT_NEAR(std::abs(c), 1.0, 1e-8) << "k " << k;
    // kAuto takes the zero-dynamics route here
    EXPECT_EQ(ZeroOutputLowerBoundAt(gp.P, kDobChannels, {Ch::kYm - Ch::nz}, k).route, "zero_dynamics");
  }
  // inputs [w1, w2, w3, u], outputs [z, y]: x+ = 0.5 x + w1 - w3, z = x + w2 - u,
  // y = x + 0.2 w1 + w3 (pivot w3, two free channels)
  Eigen::MatrixXd A(1, 1), B(1, 4), C(2, 1), D(2, 4);
  A << 0.5;
  B << 1, 0, -1, 0;
  C << 1, 1;
  D << 0, 1, 0, -1,  //
      0.2, 0, 1, 0;
  const lft::StateSpace P(A, B, C, D, 0.01);
  const ZeroOutputBound h = ZeroOutputLowerBoundAt(P, {3, 1, 1, 1}, {0}, 30, ZeroOutputRoute::kHouseholder);
  const ZeroOutputBound z = ZeroOutputLowerBoundAt(P, {3, 1, 1, 1}, {0}, 30, ZeroOutputRoute::kZeroDynamics);
  ASSERT_TRUE(h.ok && z.ok) << h.why << z.why;
  EXPECT_NEAR(z.gamma, h.gamma, 1e-12 * h.gamma);
  // two zeroed outputs: only the Householder route applies, and kAuto uses it
  MatrixXd D3(3, 4);
  D3 << 1, 0, 0, -1,  //
      1, 1, 0, 0,     //
      0, 0, 1, 0;
  const lft::StateSpace P3(MatrixXd(0, 0), MatrixXd(0, 4), MatrixXd(3, 0), D3, 0.01);
  const ZeroOutputBound z3 = ZeroOutputLowerBoundAt(P3, {3, 1, 1, 2}, {0, 1}, 4, ZeroOutputRoute::kZeroDynamics);
  EXPECT_FALSE(z3.ok);
  EXPECT_NE(z3.why.find("does not apply"), std::string::npos) << z3.why;
  const ZeroOutputBound a3 = ZeroOutputLowerBoundAt(P3, {3, 1, 1, 2}, {0, 1}, 4);
  ASSERT_TRUE(a3.ok) << a3.why;
  EXPECT_EQ(a3.route, "householder");
}

// A horizon's iteration started from a shorter horizon's certificate (zero-
// padded at the front: the same ratio on the longer window) reaches the same
// best certificate as the cold start, and the schedule (which starts each
// horizon from the best so far) the same bound as horizons solved one by one.
TEST(ZeroOutputLowerBound, WarmStartFromAShorterHorizonReachesTheSameCertificate) {
  using Ch = PlantChannels;
  const io::Spec spec = io::ParseSpec(testing::FlexibleSpec(14));
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  const std::vector<int> zeroed = {Ch::kYm - Ch::nz};
  const ZeroOutputBound shorter = ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, 144);
  ASSERT_TRUE(shorter.ok) << shorter.why;
  const ZeroOutputBound cold = ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, 216);
  const ZeroOutputBound warm =
      ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, 216, ZeroOutputRoute::kAuto, &shorter.disturbance);
  ASSERT_TRUE(cold.ok && warm.ok) << cold.why << warm.why;
  EXPECT_EQ(warm.route, "zero_dynamics");
  EXPECT_GT(cold.gamma, shorter.gamma);
  EXPECT_NEAR(warm.gamma, cold.gamma, 1e-13 * cold.gamma);
  const double c = (warm.disturbance.array() * cold.disturbance.array()).sum() /
                   (warm.disturbance.norm() * cold.disturbance.norm());
  EXPECT_NEAR(std::abs(c), 1.0, 1e-8);
  // a start of the wrong shape is ignored
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Ones(300, kDobChannels.nw);
  const ZeroOutputBound ignored =
      ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, 216, ZeroOutputRoute::kAuto, &wrong);
  EXPECT_NEAR(ignored.gamma, cold.gamma, 1e-13 * cold.gamma);
  // the schedule's bound is the largest of its horizons' cold-start bounds
  ZeroOutputOptions o;
  o.initial_horizon = 96;
  o.max_horizon = 324;
  const ZeroOutputBound s = ZeroOutputLowerBound(gp.P, kDobChannels, zeroed, o);
  ASSERT_TRUE(s.ok) << s.why;
  double best = 0.0;
  for (int k = 96; k <= s.horizon; k = std::min(o.max_horizon, std::max(k + 1, 3 * k / 2))) {
    best = std::max(best, ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, k).gamma);
    if (k == o.max_horizon) break;
  }
  EXPECT_NEAR(s.gamma, best, 1e-13 * best);
}

// The schedule's horizons share one Riccati recursion of the Gram solver (its
// gains depend on the samples to the window's end alone): the schedule's
// certificate is exactly the one-horizon call's at its horizon, started from the
// certificate of the horizon before (each call there runs its own recursion).
TEST(ZeroOutputLowerBound, ScheduleSharingTheRecursionGivesTheSameNumbers) {
  using Ch = PlantChannels;
  const io::Spec spec = io::ParseSpec(testing::FlexibleSpec(14));
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  const std::vector<int> zeroed = {Ch::kYm - Ch::nz};
  ZeroOutputOptions o;
  o.initial_horizon = 96;
  o.max_horizon = 216;
  o.gain_tol = 0.0;  // every horizon of the schedule: 96, 144, 216
  o.head_energy_tol = 0.0;
  const ZeroOutputBound s = ZeroOutputLowerBound(gp.P, kDobChannels, zeroed, o);
  ASSERT_TRUE(s.ok) << s.why;
  ASSERT_EQ(s.horizon, 216);
  ASSERT_EQ(s.route, "zero_dynamics");
  ZeroOutputBound at = ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, 96);
  for (int k : {144, 216}) {
    const ZeroOutputBound next = ZeroOutputLowerBoundAt(gp.P, kDobChannels, zeroed, k, ZeroOutputRoute::kAuto, &at.disturbance);
    if (next.gamma >= at.gamma) at = next;
  }
  EXPECT_EQ(s.gamma, at.gamma);
  EXPECT_EQ(s.gamma_shorter > 0.0, true);
  EXPECT_TRUE(s.disturbance == at.disturbance);
}

}  // namespace
}  // namespace hinfdob::synth
