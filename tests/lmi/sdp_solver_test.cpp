#include "lmi/sdp_solver.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "lft/hinf_norm.h"
#include "lmi/lmi_model.h"
#include "lmi/sdpa_io.h"
#include "csdp_util.h"
#include "sdp_examples.h"
#include "test_util.h"

namespace hinfdob::lmi {
namespace {

using Eigen::MatrixXd;
// A certified pair with relative gap <= gap_tol (1e-8) pins the objective to about that.
constexpr double kKnownOptimumRelTol = 1e-7;

const IpoptSdpSolver kSolver;

TEST(SdpSolver, StatusStartsAsNotRun) {
  SdpResult r;
  EXPECT_EQ(ToString(r.status), "not run");
}

TEST(SdpSolver, KnownAnswers) {
  for (const auto& k : {testing::TrivialSdp(), testing::TwoByTwoSdp()}) {
    const SdpResult r = kSolver.Solve(k.problem);
    EXPECT_EQ(r.status, SdpStatus::kOptimal) << k.name << ": " << r.message;
    EXPECT_NEAR(r.primal_objective, k.optimum, kKnownOptimumRelTol * (1 + std::abs(k.optimum))) << k.name;
    EXPECT_LE(r.dual_objective, r.primal_objective + 1e-9) << k.name;
    ASSERT_EQ(r.dimacs.size(), 6u);
    for (double e : r.dimacs) EXPECT_LE(std::abs(e), 1e-7) << k.name;
  }
}

TEST(SdpSolver, LyapunovInequalityHasTheLyapunovSolution) {
  // min trace P  s.t.  P - A^T P A - I >= 0: the minimal element of the feasible
  // set is the solution of P - A^T P A = I (P = sum (A^T)^k A^k).
  MatrixXd A(3, 3);
  A << 0.5, 0.2, 0.0, -0.3, 0.7, 0.1, 0.0, 0.2, -0.4;
  LmiProblem lmi;
  const Variable P = lmi.Symmetric(3, "P");
  lmi.AddLmi(Expr(P) - A.transpose() * Expr(P) * A - Expr(MatrixXd::Identity(3, 3)), "lyap");
  lmi.Minimize(Trace(Expr(P)));
  const SdpResult r = kSolver.Solve(lmi.ToSdp());
  ASSERT_EQ(r.status, SdpStatus::kOptimal) << r.message;
  const MatrixXd Pref = testing::DiscreteLyapunov(A, MatrixXd::Identity(3, 3));
  EXPECT_LE((lmi.Value(P, r.x) - Pref).norm(), 1e-6 * Pref.norm());
  EXPECT_NEAR(r.primal_objective, Pref.trace(), 1e-7 * Pref.trace());
}

TEST(SdpSolver, InfeasibleLmiHasCertificate) {
  // x >= 1 and -x >= 0
  SdpProblem p;
  p.block_sizes = {-2};
  p.c = Eigen::VectorXd::Ones(1);
  p.F = {{{0, 0, 0, 1.0}}, {{0, 0, 0, 1.0}, {0, 1, 1, -1.0}}};
  const SdpResult r = kSolver.Solve(p);
  ASSERT_EQ(r.status, SdpStatus::kInfeasible) << r.message;
  ASSERT_EQ(r.infeasibility_certificate.size(), 1u);
  SdpProblem pv = p;
  pv.Validate();
  // Farkas: F_1 . Y = 0, Y PSD, F_0 . Y > 0
  EXPECT_NEAR(ApplyAdjoint(pv, r.infeasibility_certificate)[0], 0.0, 1e-8);
  EXPECT_GT(InnerWithF(pv, 0, r.infeasibility_certificate), 1e-3);
  EXPECT_GE(MinEigenvalue(pv, r.infeasibility_certificate), -1e-12);
}

TEST(SdpSolver, InfeasibleMatrixLmi) {
  // P >= I and P <= 0.5 I cannot both hold.
  LmiProblem lmi;
  const Variable P = lmi.Symmetric(2, "P");
  lmi.AddLmi(Expr(P) - Expr(MatrixXd::Identity(2, 2)), "lower");
  lmi.AddLmi(Expr(0.5 * MatrixXd::Identity(2, 2)) - Expr(P), "upper");
  lmi.Minimize(Trace(Expr(P)));
  const SdpResult r = kSolver.Solve(lmi.ToSdp());
  EXPECT_EQ(r.status, SdpStatus::kInfeasible) << r.message;
}

TEST(SdpSolver, UnboundedIsReported) {
  // min -x s.t. x >= 0
  SdpProblem p;
  p.block_sizes = {-1};
  p.c = -Eigen::VectorXd::Ones(1);
  p.F = {{}, {{0, 0, 0, 1.0}}};
  const SdpResult r = kSolver.Solve(p);
  EXPECT_EQ(r.status, SdpStatus::kUnbounded) << r.message;
}

TEST(SdpSolver, BoundedRealLemmaMatchesHinfNorm) {
  // min g s.t. [P - A'PA - C'C, -(A'PB + C'D); *, g I - B'PB - D'D] >= 0, P >= 0:
  // g* = ||G||_inf^2 (discrete bounded real lemma), checked against lft's level-set norm.
  std::mt19937 rng(99);
  for (int trial = 0; trial < 3; ++trial) {
    const lft::StateSpace s = testing::RandomStable(3 + trial, 1, 1, rng, 0.9);
    const MatrixXd &A = s.A, &B = s.B, &C = s.C, &D = s.D;
    const int n = static_cast<int>(A.rows());
    LmiProblem lmi;
    const Variable P = lmi.Symmetric(n, "P");
    const Variable g = lmi.Scalar("g");
    const Expr P11 = Expr(P) - A.transpose() * Expr(P) * A - Expr(MatrixXd(C.transpose() * C));
    const Expr P12 = -1.0 * (A.transpose() * Expr(P) * B) - Expr(MatrixXd(C.transpose() * D));
    const Expr P22 = g * MatrixXd::Identity(1, 1) - B.transpose() * Expr(P) * B - Expr(MatrixXd(D.transpose() * D));
    lmi.AddLmi(SymBlock({{P11, P12}, {Expr(), P22}}), "brl");
    lmi.AddLmi(Expr(P), "P");
    lmi.Minimize(Expr(g));
    const SdpResult r = kSolver.Solve(lmi.ToSdp());
    ASSERT_TRUE(r.status == SdpStatus::kOptimal || r.status == SdpStatus::kInaccurate) << r.message;
    const double norm = lft::HinfNorm(s).value;
    EXPECT_NEAR(std::sqrt(r.primal_objective), norm, 1e-5 * norm) << "trial " << trial;
    EXPECT_LE(r.dual_objective, norm * norm * (1 + 1e-9));  // a certified lower bound
  }
}

// ---- SDPLIB: published optima (digits as published) and DIMACS errors.
struct Sdplib {
  const char* name;
  double optimum;
  double rel_tol;   // from the published digits
  double dimacs;    // bound on every DIMACS error where the problem allows it
};
const Sdplib kSdplib[] = {
    {"control1", 17.78463, 1e-6, 1e-7}, {"control2", 8.300000, 1e-6, 1e-7},
    {"truss1", -8.999996, 1e-6, 1e-7},  {"theta1", 23.00000, 1e-6, 1e-7},
    // The hinf problems are degenerate (solvers stall); SDPLIB gives 5 digits.
    // CSDP reaches gap 4.7e-6 on hinf1 and stalls on hinf2, hinf9 (README of the data):
    // we ask for a relative gap below 1e-6 and DIMACS errors below 1e-6.
    {"hinf1", 2.0326, 5e-5, 1e-6},      {"hinf2", 10.967, 5e-5, 1e-6},
    {"hinf4", 274.764, 5e-6, 1e-6},     {"hinf9", 236.25, 5e-5, 1e-6},
};

TEST(SdpSolver, Sdplib) {
  const std::string dir = std::string(HINFDOB_SDPLIB_DIR);
  ASSERT_TRUE(std::filesystem::exists(dir)) << "the SDPLIB subset is part of the repository: " << dir;
  for (const auto& k : kSdplib) {
    const SdpProblem p = ReadSdpaFile(dir + "/" + k.name + ".dat-s");
    const SdpResult r = kSolver.Solve(p);
    EXPECT_TRUE(r.status == SdpStatus::kOptimal || (k.dimacs > 1e-7 && r.status == SdpStatus::kInaccurate))
        << k.name << ": " << r.message;
    EXPECT_NEAR(r.primal_objective, k.optimum, k.rel_tol * std::abs(k.optimum)) << k.name;
    ASSERT_EQ(r.dimacs.size(), 6u) << k.name;
    for (int e = 0; e < 6; ++e) EXPECT_LE(std::abs(r.dimacs[e]), k.dimacs) << k.name << " err" << e + 1;
  }
}

// The SDPLIB H-infinity problems, including hinf7 (unbounded optimal face, no
// dual interior: CSDP stops "at edge of primal feasibility", SDPA "pFEAS"):
// each is optimal within its published digits, or inaccurate with a certified
// pair (gap <= 1e-4), a reason, and an objective within 1e-3 of the published one.
TEST(SdpSolver, SdplibHinfAnswersHonestly) {
  const std::string dir = std::string(HINFDOB_SDPLIB_DIR);
  const struct {
    const char* name;
    double optimum, published_rel;  // half a unit of the last published digit, relative
  } cases[] = {{"hinf1", 2.0326, 2.5e-5}, {"hinf2", 10.967, 4.6e-5}, {"hinf3", 56.9, 8.8e-4},
               {"hinf4", 274.764, 1.9e-6}, {"hinf7", 391.0, 1.3e-3}, {"hinf9", 236.25, 2.2e-5}};
  for (const auto& k : cases) {
    const SdpResult r = kSolver.Solve(ReadSdpaFile(dir + "/" + k.name + ".dat-s"));
    const double rel = std::abs(r.primal_objective - k.optimum) / std::abs(k.optimum);
    if (r.status == SdpStatus::kOptimal) {
      EXPECT_LE(rel, k.published_rel) << k.name << ": " << r.message;
    } else {
      ASSERT_EQ(r.status, SdpStatus::kInaccurate) << k.name << ": " << r.message;
      EXPECT_LE(rel, std::max(k.published_rel, 1e-3)) << k.name << ": " << r.message;
      EXPECT_FALSE(r.reason.empty()) << k.name;
    }
    EXPECT_TRUE(r.has_pair) << k.name;
    EXPECT_LE(r.gap, 1e-4) << k.name;
    ASSERT_EQ(r.dimacs.size(), 6u) << k.name;
    EXPECT_LE(r.dimacs[3], 1e-9) << k.name;  // X(x) PSD to rounding (its Cholesky succeeded in the solver)
  }
}

// The predictor-corrector path (the default) and the long-step path (synth's)
// end at the same optimum: the predictor changes where a stage starts, not
// what it centers on.
TEST(SdpSolver, PredictorAndLongStepPathsAgree) {
  SdpSolverOptions predictor, long_step;
  predictor.algorithm = SdpAlgorithm::kBarrierPredictor;
  long_step.algorithm = SdpAlgorithm::kBarrierLongStep;
  for (const char* name : {"control1", "theta1", "hinf4", "truss1"}) {
    const SdpProblem p = testing::SdplibProblem(name);
    const SdpResult a = kSolver.Solve(p, predictor), b = kSolver.Solve(p, long_step);
    EXPECT_EQ(a.primal_dual_iterations, 0) << name;
    ASSERT_EQ(a.status, SdpStatus::kOptimal) << name << ": " << a.message;
    ASSERT_EQ(b.status, SdpStatus::kOptimal) << name << ": " << b.message;
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-6 * (1 + std::abs(b.primal_objective))) << name;
    EXPECT_NE(a.iterations, b.iterations) << name << ": the algorithm chosen is the one run";
  }
}

TEST(SdpSolver, AlgorithmIsValidatedAndNamed) {
  SdpSolverOptions o;
  EXPECT_EQ(o.algorithm, SdpAlgorithm::kPrimalDual);
  EXPECT_EQ(ToString(SdpAlgorithm::kBarrierLongStep), "barrier-long-step");
  EXPECT_DOUBLE_EQ(o.MuFactor(), 0.3);
  o.algorithm = SdpAlgorithm::kBarrierLongStep;
  EXPECT_DOUBLE_EQ(o.MuFactor(), 0.02);
  EXPECT_FALSE(o.Predictor());
  EXPECT_NO_THROW(o.Validate());
  o.algorithm = static_cast<SdpAlgorithm>(7);
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

// The centering exponent's floor changes the primal-dual phase's path (its
// iteration count) and not its end: both floors certify the same optimum.
// Outside [1, 3] the options are refused.
TEST(SdpSolver, SigmaExponentFloorChangesThePathNotTheOptimum) {
  SdpSolverOptions sdpt3, floor;
  floor.sigma_exponent_floor = 1.8;
  int differ = 0;
  for (const char* name : {"control1", "hinf2", "hinf9", "truss1"}) {
    const SdpProblem p = testing::SdplibProblem(name);
    const SdpResult a = kSolver.Solve(p, sdpt3), b = kSolver.Solve(p, floor);
    ASSERT_EQ(a.status, SdpStatus::kOptimal) << name << ": " << a.message;
    ASSERT_EQ(b.status, SdpStatus::kOptimal) << name << ": " << b.message;
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-6 * (1 + std::abs(a.primal_objective))) << name;
    differ += a.iterations != b.iterations;
  }
  EXPECT_GT(differ, 0) << "the floor is the one used";
  for (double bad : {0.5, 3.5, std::nan("")}) {
    SdpSolverOptions o;
    o.sigma_exponent_floor = bad;
    EXPECT_THROW(o.Validate(), std::invalid_argument) << bad;
  }
}

// The primal-dual phase (the default) against the barrier path, an
// independent algorithm on the same problem: where the phase converges it is
// the whole solve (no phase I, no barrier stage), its pair is certified (Z
// positive definite, F_i . Z = c_i to rounding), and both optima agree.
TEST(SdpSolver, PrimalDualPhaseAgreesWithTheBarrierPath) {
  SdpSolverOptions barrier;
  barrier.algorithm = SdpAlgorithm::kBarrierPredictor;
  for (const char* name : {"control1", "control2", "hinf9", "truss1", "theta1"}) {
    const SdpProblem p = testing::SdplibProblem(name);
    const SdpResult a = kSolver.Solve(p), b = kSolver.Solve(p, barrier);
    ASSERT_EQ(a.status, SdpStatus::kOptimal) << name << ": " << a.message;
    ASSERT_EQ(b.status, SdpStatus::kOptimal) << name << ": " << b.message;
    EXPECT_EQ(a.stages, 0) << name;
    EXPECT_EQ(a.phase1_iterations, 0) << name;
    EXPECT_EQ(a.iterations, a.primal_dual_iterations) << name;
    // CSDP takes 13-24 iterations on these; the barrier path 65-143.
    EXPECT_LE(a.iterations, 30) << name;
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-7 * (1 + std::abs(b.primal_objective))) << name;
    ASSERT_TRUE(a.has_pair) << name;
    // Z and X positive semidefinite to rounding (both passed a Cholesky test in
    // the solver; the eigenvalue solver here can see -1e-12).
    ASSERT_EQ(a.dimacs.size(), 6u) << name;
    EXPECT_LE(a.dimacs[1], 1e-10) << name;
    EXPECT_LE(a.dimacs[3], 1e-10) << name;
    const double cinf = p.c.cwiseAbs().maxCoeff();
    EXPECT_LE((ApplyAdjoint(p, a.Z) - p.c).norm(), 1e-8 * (1 + cinf)) << name;
    EXPECT_LE(a.dual_objective, a.primal_objective + 1e-8 * (1 + std::abs(a.primal_objective))) << name;
  }
}

// Where the phase stops short (hinf3: the box |x_i| <= 1e6 leaves its pair at
// a relative gap of ~1.3e-7, above DIMACS 1e-7), phase I and the barrier path
// run afresh and the better of the two pairs is the answer.
TEST(SdpSolver, PrimalDualPhaseFallsBackToTheBarrierPath) {
  const SdpProblem p = testing::SdplibProblem("hinf3");
  SdpSolverOptions phase_only, barrier;
  phase_only.primal_dual_fallback = false;
  barrier.algorithm = SdpAlgorithm::kBarrierPredictor;
  const SdpResult r = kSolver.Solve(p), a = kSolver.Solve(p, phase_only), b = kSolver.Solve(p, barrier);
  ASSERT_EQ(r.status, SdpStatus::kInaccurate) << r.message;
  EXPECT_GT(r.primal_dual_iterations, 0);
  EXPECT_GT(r.phase1_iterations, 0);
  EXPECT_GT(r.stages, 0);
  EXPECT_GT(r.iterations, r.primal_dual_iterations + r.phase1_iterations);
  ASSERT_TRUE(a.has_pair) << a.message;
  ASSERT_TRUE(b.has_pair) << b.message;
  EXPECT_LE(r.gap, std::min(a.gap, b.gap)) << "phase " << a.gap << ", barrier path " << b.gap;
  EXPECT_LE(r.gap, 1e-6);
  EXPECT_NEAR(r.primal_objective, 56.9, 8.8e-4 * 56.9);
}

// SDPLIB's H-infinity problems have no dual interior: their optimal x runs to
// |x| ~ 1e5..1e6, cond(M) passes 1/eps there, and the normal equations' dual
// step misses its own equation by as much as the residual it removes (the
// phase used to stop at CSDP's accuracy, a relative gap of 3e-7..2e-5, and fall
// back to the barrier path: 80-326 iterations). The least-squares form of the
// Newton system keeps A(dZ) = r_d: the phase alone ends optimal, and agrees
// with the barrier path where that is optimal too.
TEST(SdpSolver, PrimalDualPhaseSolvesProblemsWithoutDualInterior) {
  SdpSolverOptions barrier;
  barrier.algorithm = SdpAlgorithm::kBarrierPredictor;
  const struct {
    const char* name;
    double optimum, published_rel;  // half a unit of the last published digit, relative
  } cases[] = {{"hinf1", 2.0326, 2.5e-5}, {"hinf2", 10.967, 4.6e-5}, {"hinf4", 274.764, 1.9e-6}, {"hinf7", 391.0, 1.3e-3}};
  for (const auto& k : cases) {
    const SdpProblem p = testing::SdplibProblem(k.name);
    const SdpResult a = kSolver.Solve(p), b = kSolver.Solve(p, barrier);
    ASSERT_EQ(a.status, SdpStatus::kOptimal) << k.name << ": " << a.message;
    EXPECT_EQ(a.stages, 0) << k.name;
    EXPECT_EQ(a.phase1_iterations, 0) << k.name;
    EXPECT_LE(a.iterations, 50) << k.name;  // CSDP: 17-21 (docs/benchmarks.md)
    ASSERT_EQ(a.dimacs.size(), 6u) << k.name;
    for (int e = 0; e < 6; ++e) EXPECT_LE(std::abs(a.dimacs[e]), 1e-7) << k.name << " err" << e + 1;
    EXPECT_LE(std::abs(a.primal_objective - k.optimum), k.published_rel * k.optimum) << k.name;
    if (b.status == SdpStatus::kOptimal) {
      EXPECT_NEAR(a.primal_objective, b.primal_objective, 2e-7 * std::abs(b.primal_objective)) << k.name;
    }
  }
}

// A strictly feasible x0 starts the phase there, with the most central dual
// (no phase I), and ends at the same optimum as CSDP's start.
TEST(SdpSolver, PrimalDualPhaseStartsFromAStrictlyFeasibleX0) {
  const SdpProblem p = testing::SdplibProblem("control1");
  SdpSolverOptions o;
  o.max_stages = 0;
  const SdpResult start = kSolver.Solve(p, o);
  ASSERT_EQ(start.status, SdpStatus::kNotRun) << start.message;
  ASSERT_GT(MinEigenvalue(p, EvaluateSlack(p, start.x)), 0.0);
  const SdpResult a = kSolver.Solve(p, {}, start.x), b = kSolver.Solve(p);
  ASSERT_EQ(a.status, SdpStatus::kOptimal) << a.message;
  EXPECT_EQ(a.phase1_iterations, 0);
  EXPECT_EQ(a.stages, 0);
  EXPECT_GT(a.primal_dual_iterations, 0);
  EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-7 * (1 + std::abs(b.primal_objective)));
}

// A feasible point without an accurate pair is "feasible" with its objective
// (an upper bound on the optimum), never "failed": control1 cut off after 12
// Newton iterations.
TEST(SdpSolver, CutShortIsFeasibleNotFailed) {
  const SdpProblem p = testing::SdplibProblem("control1");
  SdpSolverOptions o;
  o.max_iterations = 12;
  const SdpResult r = kSolver.Solve(p, o);
  ASSERT_EQ(r.status, SdpStatus::kFeasible) << r.message;
  EXPECT_EQ(r.reason.find("iteration limit"), 0u) << r.reason;
  EXPECT_GT(MinEigenvalue(p, EvaluateSlack(p, r.x)), 0.0);
  EXPECT_NEAR(r.primal_objective, p.c.dot(r.x), 1e-12 * std::abs(r.primal_objective));
  EXPECT_GT(r.primal_objective, 17.78463 * (1 - 1e-6));  // the optimum is a lower bound of any feasible point
}

// A path cut into pieces (phase I alone, two stages, the rest from the last
// center at its next mu) ends where the whole path does: how synth goes on
// after changing coordinates.
TEST(SdpSolver, PathContinuesAcrossCalls) {
  const std::string file = std::string(HINFDOB_SDPLIB_DIR) + "/control1.dat-s";
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const SdpProblem p = ReadSdpaFile(file);
  const SdpResult whole = kSolver.Solve(p);
  ASSERT_EQ(whole.status, SdpStatus::kOptimal) << whole.message;
  SdpSolverOptions o;
  o.max_stages = 0;
  const SdpResult r0 = kSolver.Solve(p, o);
  EXPECT_EQ(r0.status, SdpStatus::kNotRun) << r0.message;
  EXPECT_EQ(r0.stages, 0);
  ASSERT_EQ(r0.x.size(), p.num_vars());
  EXPECT_GT(MinEigenvalue(p, EvaluateSlack(p, r0.x)), 0.0);
  o.max_stages = 2;
  const SdpResult r1 = kSolver.Solve(p, o, r0.x);
  EXPECT_EQ(r1.stages, 2);
  EXPECT_EQ(r1.phase1_iterations, 0);  // started strictly feasible
  EXPECT_GT(r1.next_mu, 0.0);
  o.max_stages = -1;
  o.initial_mu = r1.next_mu;
  const SdpResult r2 = kSolver.Solve(p, o, r1.x);
  EXPECT_EQ(r2.status, SdpStatus::kOptimal) << r2.message;
  EXPECT_NEAR(r2.primal_objective, whole.primal_objective, kKnownOptimumRelTol * std::abs(whole.primal_objective));
  // its first stage is at the mu it was given, not at a fresh start's
  EXPECT_LT(r2.primal_objective, r1.primal_objective);
  o.initial_mu = -1.0;
  EXPECT_THROW(kSolver.Solve(p, o), std::invalid_argument);
  o.initial_mu = 0.0;
  o.max_stages = -2;
  EXPECT_THROW(kSolver.Solve(p, o), std::invalid_argument);
}

// The primal-dual phase paused by the caller (primal_dual_stop) and continued
// from its iterate (x, X, Z) runs the same iterations as one uninterrupted
// phase: without the solver's box the iterate is the whole state, so the
// pieces end where the whole phase does, in as many Newton iterations.
TEST(SdpSolver, PrimalDualPhaseContinuesFromItsIterate) {
  for (const char* name : {"control1", "truss1"}) {
    const SdpProblem p = testing::SdplibProblem(name);
    SdpSolverOptions o;
    o.variable_bound = kNoVariableBound;
    o.primal_dual_fallback = false;
    const SdpResult whole = kSolver.Solve(p, o);
    ASSERT_EQ(whole.status, SdpStatus::kOptimal) << name << ": " << whole.message;
    EXPECT_FALSE(whole.primal_dual_paused) << name;
    EXPECT_EQ(whole.stages, 0) << name;
    SdpIterate it;
    int total = 0, pieces = 0;
    SdpResult r;
    for (; pieces < 50; ++pieces) {
      int seen = 0;  // pause at the third strictly feasible iterate of each piece
      o.primal_dual_stop = [&seen](const Eigen::VectorXd&, const PrimalDualBestPair&) { return ++seen == 3; };
      r = kSolver.Solve(p, o, it);
      total += r.iterations;
      if (!r.primal_dual_paused) break;
      ASSERT_EQ(r.iterate.x.size(), p.num_vars()) << name;
      ASSERT_EQ(r.iterate.X.size(), static_cast<size_t>(p.num_blocks())) << name;
      ASSERT_EQ(r.iterate.Z.size(), static_cast<size_t>(p.num_blocks())) << name;
      it = r.iterate;
    }
    EXPECT_GT(pieces, 1) << name;  // it did pause
    ASSERT_EQ(r.status, SdpStatus::kOptimal) << name << ": " << r.message;
    EXPECT_EQ(total, whole.iterations) << name;
    EXPECT_NEAR(r.primal_objective, whole.primal_objective, 1e-10 * (1 + std::abs(whole.primal_objective))) << name;
    EXPECT_NEAR(r.dual_objective, whole.dual_objective, 1e-10 * (1 + std::abs(whole.dual_objective))) << name;
  }
}

// The pause rule sees the phase's best certified pair so far: none (gap
// infinity) before the first, its gap never rising, and at the pause the pair
// the paused result reports (the paused iterate itself is not certified).
TEST(SdpSolver, PrimalDualStopSeesTheBestCertifiedGap) {
  const SdpProblem p = testing::SdplibProblem("control1");
  SdpSolverOptions o;
  o.variable_bound = kNoVariableBound;
  o.primal_dual_fallback = false;
  std::vector<double> seen;
  PrimalDualBestPair last;
  o.primal_dual_stop = [&seen, &last](const Eigen::VectorXd&, const PrimalDualBestPair& best) {
    EXPECT_EQ(best.has_pair, std::isfinite(best.gap));
    seen.push_back(best.gap);
    last = best;
    return best.gap < 1e-4;
  };
  const SdpResult r = kSolver.Solve(p, o);
  ASSERT_TRUE(r.primal_dual_paused) << r.message;
  ASSERT_GE(seen.size(), 3u);
  EXPECT_TRUE(std::isinf(seen.front()));
  for (size_t k = 1; k < seen.size(); ++k) EXPECT_LE(seen[k], seen[k - 1]) << k;
  ASSERT_TRUE(r.has_pair) << r.message;
  EXPECT_EQ(r.gap, seen.back());
  EXPECT_EQ(r.primal_objective, last.primal_objective);
  EXPECT_EQ(r.dual_objective, last.dual_objective);
  EXPECT_LT(r.gap, 1e-4);
  EXPECT_GE(seen[seen.size() - 2], 1e-4);
}

// Without the fallback a phase cut short reports its own result: the best
// certified pair graded as usual, or its strictly feasible iterate; never
// phase I or barrier stages.
TEST(SdpSolver, PrimalDualPhaseWithoutFallbackReportsItsOwnResult) {
  const SdpProblem p = testing::SdplibProblem("control1");
  SdpSolverOptions o;
  o.primal_dual_fallback = false;
  o.max_iterations = 8;
  const SdpResult r = kSolver.Solve(p, o);
  EXPECT_EQ(r.stages, 0);
  EXPECT_EQ(r.phase1_iterations, 0);
  EXPECT_EQ(r.iterations, r.primal_dual_iterations);
  EXPECT_LE(r.iterations, 8);
  ASSERT_TRUE(r.status == SdpStatus::kFeasible || r.status == SdpStatus::kInaccurate) << r.message;
  EXPECT_GT(MinEigenvalue(p, EvaluateSlack(p, r.x)), 0.0);
  EXPECT_GT(r.primal_objective, 17.78463 * (1 - 1e-6));
  EXPECT_FALSE(r.primal_dual_paused);
  EXPECT_EQ(r.iterate.x.size(), p.num_vars());
  // With the fallback the same budget goes on to phase I and the path.
  o.primal_dual_fallback = true;
  o.max_iterations = 60;
  const SdpResult f = kSolver.Solve(p, o);
  EXPECT_EQ(f.status, SdpStatus::kOptimal) << f.message;
}

// A start is x with both X and Z (one matrix per block, of its size) or x alone.
TEST(SdpSolver, StartIsValidated) {
  const SdpProblem p = testing::SdplibProblem("control1");
  SdpSolverOptions o;
  o.max_iterations = 3;
  o.primal_dual_fallback = false;
  const SdpResult r = kSolver.Solve(p, o);
  ASSERT_EQ(r.iterate.Z.size(), static_cast<size_t>(p.num_blocks()));
  SdpIterate bad = r.iterate;
  bad.X.clear();
  EXPECT_THROW(kSolver.Solve(p, o, bad), std::invalid_argument);
  bad = r.iterate;
  bad.Z.pop_back();
  EXPECT_THROW(kSolver.Solve(p, o, bad), std::invalid_argument);
  bad = r.iterate;
  bad.Z[0] = Eigen::MatrixXd::Identity(bad.Z[0].rows() + 1, bad.Z[0].rows() + 1);
  EXPECT_THROW(kSolver.Solve(p, o, bad), std::invalid_argument);
  bad = r.iterate;
  bad.x.resize(0);
  EXPECT_THROW(kSolver.Solve(p, o, bad), std::invalid_argument);
  EXPECT_NO_THROW(kSolver.Solve(p, o, r.iterate));
}

// kNoVariableBound drops the solver's box: a bounded problem has the same
// optimum; anything else that is not a bound is refused.
TEST(SdpSolver, NoVariableBound) {
  SdpSolverOptions o;
  o.variable_bound = kNoVariableBound;
  for (const char* name : {"control1", "hinf9"}) {
    const SdpProblem p = testing::SdplibProblem(name);
    const SdpResult a = kSolver.Solve(p, o), b = kSolver.Solve(p);
    ASSERT_EQ(a.status, SdpStatus::kOptimal) << name << ": " << a.message;
    ASSERT_EQ(b.status, SdpStatus::kOptimal) << name << ": " << b.message;
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-7 * (1 + std::abs(b.primal_objective))) << name;
    EXPECT_EQ(a.Z.size(), static_cast<size_t>(p.num_blocks())) << name;
  }
  const SdpProblem p = testing::SdplibProblem("control1");
  o.variable_bound = std::nan("");
  EXPECT_THROW(kSolver.Solve(p, o), std::invalid_argument);
  o.variable_bound = -kNoVariableBound;
  EXPECT_THROW(kSolver.Solve(p, o), std::invalid_argument);
}

TEST(SdpSolver, AgreesWithCsdpWhenInstalled) {
  const std::string dir = std::string(HINFDOB_SDPLIB_DIR);
  ASSERT_TRUE(std::filesystem::exists(dir)) << dir;
  if (!testing::HaveCsdp()) GTEST_SKIP() << "csdp not installed (make deps installs coinor-csdp)";
  for (const char* name : {"control1", "theta1", "truss1"}) {
    const double csdp = testing::RunCsdp(dir + "/" + name + ".dat-s").objective;  // its dual is our primal
    ASSERT_FALSE(std::isnan(csdp)) << name;
    const SdpResult r = kSolver.Solve(ReadSdpaFile(dir + "/" + name + ".dat-s"));
    EXPECT_NEAR(r.primal_objective, csdp, 1e-6 * (1 + std::abs(csdp))) << name;
  }
}

}  // namespace
}  // namespace hinfdob::lmi
