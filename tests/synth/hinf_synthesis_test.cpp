#include "synth/hinf_synthesis.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include <fstream>
#include <random>

#include "io/format/spec.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "lmi/sdpa_io.h"
#include "synth/dob_parts.h"
#include "synth/observer_lmi.h"
#include "csdp_util.h"
#include "scratch.h"
#include "test_util.h"
#include "random_spec.h"
#include "synth/filtering_sdp.h"

namespace hinfdob::synth {
namespace {

using nlohmann::json;
using Ch = PlantChannels;
// Relative spread of the verified gamma over realizations of one plant: issue 4
// asks for 1e-4 (measured 1.1e-5 on the four bases of SameAnswerForEveryRealization).
constexpr double kRealizationSpread = 1e-4;

json ExampleJson() {
  std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  return json::parse(in);
}

SynthesisResult Synth(const json& doc, double backoff = -1) {
  io::Spec spec = io::ParseSpec(doc);
  if (backoff >= 0) spec.synthesis.backoff = backoff;
  return SynthesizeDob(BuildGeneralizedPlant(spec.Models()), spec.synthesis);
}

// Independent check of the verified gamma: close the loop from the scalar
// transfer functions (not lft's LFT) and sweep the frequency axis densely.
double SweepClosedLoop(const DobModels& m, const lft::StateSpace& dob) {
  double best = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double th = 3.14159265358979 * std::pow(10.0, -6.0 + 6.0 * i / 20000.0);
    const lft::Complex z = std::polar(1.0, th);
    const lft::Complex G = testing::DirectEval(m.plant, z)(0, 0), C = testing::DirectEval(m.baseline, z)(0, 0);
    const lft::Complex Wn = testing::DirectEval(m.noise_weight, z)(0, 0);
    const lft::Complex Wd = testing::DirectEval(m.disturbance_weight, z)(0, 0);
    const Eigen::MatrixXcd D = testing::DirectEval(dob, z);
    const lft::Complex D1 = D(0, 0), D2 = D(0, 1);
    // y = G(u_e + d) + n, u_e = -C y - dh, dh = D1 u_e + D2 y  -> solve the 3x3 linear loop for dh
    Eigen::Matrix3cd M;
    Eigen::Vector3cd rhs_n, rhs_d;
    // unknowns [y, u_e, dh]
    M << 1.0, -G, 0.0, C, 1.0, 1.0, -D2, -D1, 1.0;
    rhs_n << Wn, 0.0, 0.0;
    rhs_d << G * Wd, 0.0, 0.0;
    const lft::Complex zn = -(M.lu().solve(rhs_n))(2);
    const lft::Complex zd = Wd - (M.lu().solve(rhs_d))(2);
    best = std::max(best, std::sqrt(std::norm(zn) + std::norm(zd)));
  }
  return best;
}

TEST(HinfSynthesis, ExampleMeetsTheTargetsAndVerifies) {
  const json doc = ExampleJson();
  const SynthesisResult r = Synth(doc);  // default backoff 1e-3
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE(r.gamma, 0.9535);
  EXPECT_LE(r.gamma, r.gamma_lmi * (1 + 1e-6));
  EXPECT_TRUE(r.closed_loop_stable);
  EXPECT_NEAR(r.closed_loop_spectral_radius, 0.9996, 1e-9);  // the fixed Wd pole
  // the verified norm agrees with an independent sweep of the scalar loop
  const io::Spec spec = io::ParseSpec(doc);
  const double sweep = SweepClosedLoop(spec.Models(), r.dob);
  EXPECT_LE(sweep, r.gamma * (1 + 1e-9));
  EXPECT_GE(sweep, r.gamma * (1 - 1e-4));
  // The zero-output certificate: below everything achieved, and tight (measured
  // 0.9521504 against gamma_min 0.952175; the pointwise bound is 0.427).
  EXPECT_EQ(r.gamma_lower_bound_method, "finite_horizon_zero_output");
  ASSERT_TRUE(r.lower_bound.ok) << r.lower_bound.why;
  EXPECT_LE(r.gamma_lower_bound.value(), r.gamma_min_lmi);
  EXPECT_GT(r.gamma_lower_bound.value(), r.gamma_min_lmi * (1 - 1e-4));
  EXPECT_LT(r.lower_bound.head_energy, ZeroOutputOptions().head_energy_tol);
  EXPECT_LE(r.lower_bound.residual, kZeroOutputResidualTol);
  // The filtering LMI (a necessary condition: its optimum is <= gamma_opt) is
  // tight for this output-estimation problem: just below the full LMI's
  // gamma_min (measured 0.952151 vs 0.952178), from a quarter of the variables.
  {
    const io::Spec spec = io::ParseSpec(doc);
    const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
    const lmi::SdpResult f = lmi::IpoptSdpSolver().Solve(FilteringSdp(gp.P, kDobChannels, nullptr));
    ASSERT_TRUE(f.status == lmi::SdpStatus::kOptimal || f.status == lmi::SdpStatus::kInaccurate) << f.message;
    // both are upper estimates of gamma_opt from different LMIs: above the
    // certified lower bound, and within 1e-4 of each other
    EXPECT_GE(f.primal_objective, r.gamma_lower_bound.value() * (1 - 1e-9));
    EXPECT_NEAR(f.primal_objective, r.gamma_min_lmi, 1e-4 * r.gamma_min_lmi);
  }
  const SynthesisResult r4 = Synth(doc, 1e-4);
  ASSERT_TRUE(r4.ok()) << r4.message;
  EXPECT_LE(r4.gamma, 0.9527);
}

// The gamma path runs on the primal-dual method to kPathEndGapTol: its pair is
// optimal (every DIMACS error <= 1e-7) and gamma_min sits on the certified lower
// bound to 3e-8 relative (barrier stages there ended inaccurate, 1.1e-7..2.6e-7
// above it), on the example and on airframes with other Ts and channels. (On
// quad250_vx, with two samples of delay, gamma_min stays 4.6e-7 above its bound:
// there the finite-horizon bound is the looser of the two.)
TEST(HinfSynthesis, PathEndOnThePrimalDualPathReachesTheBound) {
  std::vector<json> docs = {ExampleJson()};
  for (const char* a : {"quad_vz", "hexa_vx", "quad_vz_biased"}) {
    std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/tests/data/airframes/" + a + ".json");
    docs.push_back(json::parse(in));
  }
  for (const json& doc : docs) {
    const SynthesisResult r = Synth(doc);
    const std::string name = doc["name"];
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    EXPECT_EQ(r.gamma_solve.status, lmi::SdpStatus::kOptimal) << name << ": " << r.gamma_solve.message;
    EXPECT_GT(r.gamma_solve.primal_dual_iterations, 0) << name;
    ASSERT_TRUE(r.gamma_lower_bound) << name;
    EXPECT_LE(*r.gamma_lower_bound, r.gamma_min_lmi) << name;
    EXPECT_LT(r.gamma_min_lmi / *r.gamma_lower_bound - 1.0, 3e-8) << name;
  }
}

// Closed form: static P with P11 = [a b], P12 = 1, P21 = [1 1; 1 1] (rank 1),
// so T xi = P11 xi for xi = [1 -1]/sqrt(2) whatever the controller: |a - b|/sqrt(2).
// With P21 = I instead (full rank) and P12 = 1 there is no constraint: 0.
TEST(HinfSynthesis, PointwiseLowerBoundClosedForm) {
  const double a = 0.7, b = -0.5, ts = 0.01;
  Eigen::MatrixXd D(3, 3);
  D << a, b, 1, 1, 1, 0, 1, 1, 0;
  // one decoupled state (the evaluator needs an A); it does not reach the outputs
  const lft::StateSpace P(Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Zero(1, 3),
                          Eigen::MatrixXd::Zero(3, 1), D, ts);
  EXPECT_NEAR(PointwiseLowerBound(P, {2, 1, 1, 2}), std::abs(a - b) / std::sqrt(2.0), 1e-12);
  Eigen::MatrixXd D2 = D;
  D2.block(1, 0, 2, 2).setIdentity();
  const lft::StateSpace P2(P.A, P.B, P.C, D2, ts);
  EXPECT_EQ(PointwiseLowerBound(P2, {2, 1, 1, 2}), 0.0);
}

TEST(HinfSynthesis, SameAnswerForEveryRealization) {
  json base = ExampleJson();
  const double g0 = Synth(base).gamma;
  // zpk
  json z = base;
  z["plant"] = json::parse(R"({"zpk": {"zeros": [-3.184, 0.5806, -0.2115],
      "poles": [0.412, 0.929, 1, [-0.01535, 0.22195580], [-0.01535, -0.22195580]], "gain": 0.0055547}})");
  // tf, expanded from the factors
  const io::Spec s0 = io::ParseSpec(base);
  const lft::Tf tf = lft::ZpkToTf(s0.plant.zpk);
  json t = base;
  t["plant"] = {{"tf", {{"num", std::vector<double>(tf.num.data(), tf.num.data() + tf.num.size())},
                        {"den", std::vector<double>(tf.den.data(), tf.den.data() + tf.den.size())}}}};
  // ss in a permuted, badly scaled basis
  const lft::StateSpace g = s0.plant.ss;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(5, 5);
  const int perm[5] = {3, 0, 4, 1, 2};
  const double sc[5] = {1e3, 1e-2, 7.0, 1e-3, 50.0};
  for (int i = 0; i < 5; ++i) T(i, perm[i]) = sc[i];
  const lft::StateSpace gs = lft::SimilarityTransform(g, T);
  json ss = base;
  ss["plant"] = {{"ss", {{"A", testing::JsonMatrix(gs.A)}, {"B", testing::JsonMatrix(gs.B)}, {"C", testing::JsonMatrix(gs.C)}, {"D", testing::JsonMatrix(gs.D)}}}};
  for (const auto& [label, doc] : std::vector<std::pair<std::string, json>>{{"zpk", z}, {"tf", t}, {"ss", ss}}) {
    const SynthesisResult r = Synth(doc);
    ASSERT_TRUE(r.ok()) << label << ": " << r.message;
    // every basis meets the 0.9535 target and agrees to kRealizationSpread
    std::printf("realization %s: gamma %.7f (factors %.7f), gamma_min %.7f\n", label.c_str(), r.gamma, g0, r.gamma_min_lmi);
    EXPECT_LE(r.gamma, 0.9535) << label;
    EXPECT_NEAR(r.gamma, g0, kRealizationSpread * g0) << label << " gamma_min " << r.gamma_min_lmi;
  }
}

// CSDP's objective on an SDPA file, or NaN when CSDP is absent or did not solve
// it (codes other than 0 / 3, or a relative gap above 1e-3).
double CsdpObjective(const std::string& file) {
  if (!testing::HaveCsdp()) return std::nan("");
  const testing::CsdpRun r = testing::RunCsdp(file);
  const double gap = std::isnan(r.relative_gap) ? 1.0 : r.relative_gap;
  if ((r.code != 0 && r.code != 3) || std::isnan(r.objective) || std::abs(gap) > 1e-3) return std::nan("");
  return r.objective;
}

// CSDP's optimum of the gamma LMI as synth solves it (bounded variables, the
// file export-sdpa writes) or, where CSDP fails on that one (it usually ends in
// partial success with a gap of order 1), of the same LMI without the bounds,
// whose infimum is the true gamma_opt and so is a harder comparison for us.
double CsdpGamma(const GeneralizedPlant& gp, const std::string& stem, std::string* which) {
  for (bool bounded : {true, false}) {
    const std::string file = stem + (bounded ? "_bounded" : "_unbounded") + ".dat-s";
    lmi::WriteSdpaFile(GammaSdp(gp, Formulation::kAuto, nullptr, bounded), file);
    const double v = CsdpObjective(file);
    if (!std::isnan(v)) {
      *which = bounded ? "bounded LMI" : "unbounded LMI";
      return v;
    }
  }
  return std::nan("");
}

TEST(HinfSynthesis, RandomSpecsNeverWorseThanNoDob) {
  std::mt19937 rng(4242);
  for (int order = 1; order <= 8; ++order) {
    const json doc = testing::RandomSpec(rng, order);
    ASSERT_FALSE(doc.is_null()) << "no stabilizing PID found for order " << order;
    const io::Spec spec = io::ParseSpec(doc);
    const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
    const SynthesisResult r = SynthesizeDob(gp, spec.synthesis);
    ASSERT_TRUE(r.ok()) << "order " << order << ": " << r.message;
    const double wd = lft::HinfNorm(spec.disturbance_weight.ss).value;
    EXPECT_LE(r.gamma, wd * (1 + 1e-9)) << "order " << order;
    EXPECT_LE(r.gamma_lower_bound.value(), r.gamma * (1 + 1e-9)) << "order " << order;
    EXPECT_EQ(r.gamma_lower_bound_method, "finite_horizon_zero_output") << "order " << order << ": "
                                                                       << r.lower_bound.why;
    std::printf("order %d: lower bound %.7f (horizon %d, head energy %.1e), gamma_min %.7f\n", order,
                r.gamma_lower_bound.value(), r.lower_bound.horizon, r.lower_bound.head_energy, r.gamma_min_lmi);
    EXPECT_TRUE(r.closed_loop_stable) << "order " << order;
    // at least as good as CSDP on the exported LMI, where CSDP solves it
    std::string which;
    const double csdp = CsdpGamma(
        gp, testing::ScratchRoot() + "/random_" + std::to_string(order), &which);
    if (std::isnan(csdp)) {
      std::printf("order %d: CSDP solved neither LMI, nothing to compare\n", order);
      continue;
    }
    std::printf("order %d: gamma_min %.7f, CSDP %.7f (%s), verified %.7f\n", order, r.gamma_min_lmi, csdp,
                which.c_str(), r.gamma);
    EXPECT_LE(r.gamma_min_lmi, csdp * (1 + 1e-4)) << "order " << order;
    if (which == "unbounded LMI") {  // its infimum is gamma_opt, so the bound is below it
      EXPECT_LE(r.gamma_lower_bound.value(), csdp * (1 + 1e-6)) << "order " << order;
    }
    EXPECT_LE(r.gamma, csdp * (1 + spec.synthesis.backoff + 1e-4)) << "order " << order;
  }
}

// Random specs (seed 777) whose gamma solve used to stall at its end. The 23rd
// and 30th: the dual residual of the primal-dual iterates grew from 3e-9 to
// 4e-7 in one step once the Schur complement's rounding left the dual step's
// own equation A(dZ) = r_d unmet (fixed by the dual step's residual
// correction). The 47th and 76th: past cond(M) ~ 1/eps the correction has no
// digits left either, and the recentering and the barrier path took 118-130
// Newton iterations (the 47th ending "inaccurate"); the least-squares Newton
// system keeps the equation there. All four end on the primal-dual path.
TEST(HinfSynthesis, TheGammaSolveEndDoesNotStall) {
  std::mt19937 rng(777);
  for (int i = 0; i <= 75; ++i) {
    const json doc = testing::RandomSpec(rng, 1 + i % 8);
    if (i != 22 && i != 29 && i != 46 && i != 75) continue;
    ASSERT_FALSE(doc.is_null());
    const io::Spec spec = io::ParseSpec(doc);
    const SynthesisResult r = SynthesizeDob(BuildGeneralizedPlant(spec.Models()), spec.synthesis);
    ASSERT_TRUE(r.ok()) << i << ": " << r.message;
    EXPECT_EQ(r.gamma_solve.status, lmi::SdpStatus::kOptimal) << i << ": " << r.gamma_solve.message;
    EXPECT_LE(r.gamma_solve.iterations, 35) << i << ": " << r.gamma_solve.message;
    EXPECT_LE(r.gamma_lower_bound.value(), r.gamma_min_lmi * (1 + 1e-9)) << i;
    // The 47th's lower bound is the loose side (6.4e-6 below gamma_min, as before).
    const double tight = i == 46 ? 1e-5 : 1e-6;
    EXPECT_LE(r.gamma_min_lmi - r.gamma_lower_bound.value(), tight * r.gamma_min_lmi) << i;
  }
}

TEST(HinfSynthesis, AtLeastAsGoodAsCsdpOnTheExportedLmi) {
  const json doc = ExampleJson();
  const io::Spec spec = io::ParseSpec(doc);
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  std::string which;
  const double csdp =
      CsdpGamma(gp, testing::ScratchRoot() + "/example_gamma", &which);
  if (std::isnan(csdp))
    GTEST_SKIP() << (testing::HaveCsdp() ? "CSDP solved neither LMI: nothing to compare" : "csdp not installed");
  std::printf("CSDP %.7f (%s)\n", csdp, which.c_str());
  const SynthesisResult r = SynthesizeDob(gp, spec.synthesis);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE(r.gamma_min_lmi, csdp * (1 + 1e-4)) << "CSDP " << csdp;
  EXPECT_LE(r.gamma, csdp * (1 + spec.synthesis.backoff + 1e-4)) << "CSDP " << csdp;
}

// The observer LMI and the general change-of-variables LMI are two routes to the
// same gamma_opt (the DOB problem is an output-estimation one): their gamma_min
// agree, and so do the verified DOBs at the default backoff.
// The observer LMI of the plant in state coordinates x = T x~, with its
// variable bounds on the original P and W (BuildObserverLmi's T), is the
// original LMI under a congruence of every block at P~ = T^T P T, W~ = T^T W:
// the same problem, the same central path (what the gamma solve relies on when
// it changes coordinates along the path).
TEST(HinfSynthesis, ObserverLmiInNewCoordinatesIsACongruence) {
  const GeneralizedPlant gp = BuildGeneralizedPlant(io::ParseSpec(ExampleJson()).Models());
  const lft::StateSpace& E = gp.estimation;
  const lft::StateSpace pl(E.A, E.B.leftCols(3), E.C, E.D.leftCols(3), E.Ts);
  const int n = static_cast<int>(pl.order());
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = nd(rng);
    return m;
  };
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(n, n) + 0.4 * rnd(n, n);
  const Eigen::MatrixXd Ti = T.inverse();
  const lft::StateSpace pt(Ti * pl.A * T, Ti * pl.B, pl.C * T, pl.D, pl.Ts);
  const ObserverLmi L0 = BuildObserverLmi(pl, {2, 1, 1, 1});
  const ObserverLmi L1 = BuildObserverLmi(pt, {2, 1, 1, 1}, std::nullopt, true, T);
  const Eigen::MatrixXd S = rnd(n, n), P = S * S.transpose(), W = rnd(n, 1), M = rnd(1, 1);
  auto pack = [&](const ObserverLmi& L, const Eigen::MatrixXd& Pv, const Eigen::MatrixXd& Wv) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(L.problem.num_scalars());
    L.problem.SetValue(L.P, Pv, &x);
    L.problem.SetValue(L.W, Wv, &x);
    L.problem.SetValue(L.M, M, &x);
    x[L.gamma.offset] = 1.7;
    return x;
  };
  const lmi::SdpProblem s0 = L0.problem.ToSdp(), s1 = L1.problem.ToSdp();
  const lmi::BlockMatrix X0 = lmi::EvaluateSlack(s0, pack(L0, P, W));
  const lmi::BlockMatrix X1 = lmi::EvaluateSlack(s1, pack(L1, T.transpose() * P * T, T.transpose() * W));
  ASSERT_EQ(X0.size(), 4u);
  ASSERT_EQ(X1.size(), 4u);
  auto blkdiag = [&](int extra, int copies) {
    Eigen::MatrixXd C = Eigen::MatrixXd::Identity(copies * n + extra, copies * n + extra);
    for (int k = 0; k < copies; ++k) C.block(k * n, k * n, n, n) = T;
    return C;
  };
  const std::vector<Eigen::MatrixXd> C = {blkdiag(3, 2), T, Eigen::MatrixXd::Identity(n + 2, n + 2), blkdiag(1, 1)};
  for (int b = 0; b < 4; ++b) {
    const Eigen::MatrixXd expect = C[b].transpose() * X0[b] * C[b];
    EXPECT_LE((X1[b] - expect).norm(), 1e-10 * expect.norm()) << "block " << b;
  }
}

TEST(HinfSynthesis, ObserverAndChangeOfVariablesAgree) {
  json doc = ExampleJson();
  const SynthesisResult est = Synth(doc);
  doc["synthesis"]["formulation"] = "observer";
  const SynthesisResult obs = Synth(doc);
  doc["synthesis"]["formulation"] = "change_of_variables";
  const SynthesisResult cov = Synth(doc);
  ASSERT_TRUE(est.ok()) << est.message;
  ASSERT_TRUE(obs.ok()) << obs.message;
  ASSERT_TRUE(cov.ok()) << cov.message;
  EXPECT_EQ(est.formulation, Formulation::kEstimator);  // what "auto" picks for a DOB problem
  EXPECT_EQ(obs.formulation, Formulation::kObserver);
  EXPECT_EQ(cov.formulation, Formulation::kChangeOfVariables);
  std::printf("gamma_min estimator %.7f, observer %.7f, change of variables %.7f; verified %.7f / %.7f / %.7f\n",
              est.gamma_min_lmi, obs.gamma_min_lmi, cov.gamma_min_lmi, est.gamma, obs.gamma, cov.gamma);
  EXPECT_NEAR(obs.gamma_min_lmi, cov.gamma_min_lmi, 1e-4 * cov.gamma_min_lmi);
  EXPECT_NEAR(est.gamma_min_lmi, cov.gamma_min_lmi, 1e-4 * cov.gamma_min_lmi);
  EXPECT_NEAR(obs.gamma, cov.gamma, 1e-4 * cov.gamma);
  EXPECT_NEAR(est.gamma, cov.gamma, 1e-4 * cov.gamma);
  EXPECT_LE(cov.gamma, 0.9535);
  // the estimator's DOB has order(G) + order(Wn) + order(Wd): the baseline's states are not copied
  EXPECT_EQ(est.dob.order(), obs.dob.order() - 2);
  // "observer" on a plant that is not an output-estimation problem: a clear failure.
  EXPECT_TRUE(IsOutputEstimation(BuildGeneralizedPlant(io::ParseSpec(doc).Models()).P, kDobChannels));
  lft::StateSpace P(Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Ones(1, 3), Eigen::MatrixXd::Ones(3, 1),
                    Eigen::MatrixXd::Zero(3, 3), 0.01);
  std::string why;
  EXPECT_FALSE(IsOutputEstimation(P, {2, 1, 1, 2}, &why));
  EXPECT_EQ(why, "D12 is singular");
  P.D(0, 2) = -1.0;
  P.A(0, 0) = 0.5;  // A - B2 D12^-1 C1 = 0.5 + 1 = 1.5: P12 has the zero 1.5
  EXPECT_FALSE(IsOutputEstimation(P, {2, 1, 1, 2}, &why));
  EXPECT_NE(why.find("outside the open unit disk"), std::string::npos) << why;
}

// An independent solver's point of the observer LMI gives, through our
// reconstruction, a DOB whose verified closed-loop norm is its LMI gamma (the
// closed loop is exactly the estimation error system); and ours is no worse.
TEST(HinfSynthesis, CsdpsObserverPointVerifiesAtItsGamma) {
  if (!testing::HaveCsdp()) GTEST_SKIP() << "csdp not installed (make deps installs coinor-csdp)";
  const io::Spec spec = io::ParseSpec(ExampleJson());
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  const SynthesisResult r = SynthesizeDob(gp, spec.synthesis);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const Formulation fm : {Formulation::kObserver, Formulation::kEstimator}) {
    const char* form = ToString(fm);
    const std::string file =
        testing::ScratchRoot() + "/example_" + form + ".dat-s";
    lmi::WriteSdpaFile(GammaSdp(gp, fm, nullptr, false), file);
    const testing::CsdpRun run = testing::RunCsdp(file, 120, true);
    ASSERT_EQ(run.code, 0) << form << ": " << run.status;
    const PointVerification v = VerifyObserverPoint(gp, run.x, fm);
    ASSERT_TRUE(v.ok) << form << ": " << v.why;
    std::printf("CSDP, %s LMI: gamma %.7f, its DOB verifies at %.7f (cond P %.2g, |L| %.3g)\n", form, v.gamma_lmi,
                v.gamma, v.conditioning.cond_P, v.conditioning.norm_L);
    EXPECT_NEAR(v.gamma, v.gamma_lmi, 1e-4 * v.gamma_lmi) << form;
    EXPECT_LE(r.gamma_min_lmi, v.gamma * (1 + 1e-4)) << form;
    // The best DOBs known (cond P 1e14) do not beat the lower bound, and are
    // within 1e-6 of it: both ends of gamma_opt, from two independent methods.
    std::printf("lower bound %.9f, CSDP's DOB %.9f\n", r.gamma_lower_bound.value(), v.gamma);
    EXPECT_LE(r.gamma_lower_bound.value(), v.gamma * (1 + 1e-9)) << form;
    EXPECT_GT(r.gamma_lower_bound.value(), v.gamma * (1 - 1e-6)) << form;
  }
}

// synthesis.lower_bound_max_horizon: 0 turns the bound off; a short horizon
// gives a valid, weaker bound (each horizon's certificate is valid).
TEST(HinfSynthesis, LowerBoundHorizonOption) {
  json doc = ExampleJson();
  doc["synthesis"]["lower_bound_max_horizon"] = 0;
  const SynthesisResult off = Synth(doc);
  ASSERT_TRUE(off.ok()) << off.message;
  EXPECT_FALSE(off.gamma_lower_bound.has_value());
  EXPECT_FALSE(off.lower_bound.ok);
  doc["synthesis"]["lower_bound_max_horizon"] = 48;
  const SynthesisResult short_one = Synth(doc);
  ASSERT_TRUE(short_one.ok()) << short_one.message;
  ASSERT_TRUE(short_one.lower_bound.ok) << short_one.lower_bound.why;
  EXPECT_EQ(short_one.lower_bound.horizon, 48);
  EXPECT_GT(short_one.gamma_lower_bound.value(), 0.5);           // measured 0.76 at k = 50
  EXPECT_LT(short_one.gamma_lower_bound.value(), 0.952150);      // below the full-horizon bound
}

// The certificate's claim, checked on a real DOB: driven by the zero-output
// disturbance, the closed loop with the synthesized DOB follows the open loop
// on the window (the DOB sees u_e = y_m = 0, so d_hat = 0), hence its norm is at
// least ||z|| / ||w||; and the same holds for the float32-rounded or any other DOB.
TEST(HinfSynthesis, ClosedLoopFollowsTheOpenLoopOnTheCertificate) {
  const io::Spec spec = io::ParseSpec(ExampleJson());
  const GeneralizedPlant gp = BuildGeneralizedPlant(spec.Models());
  const SynthesisResult r = SynthesizeDob(gp, spec.synthesis);
  ASSERT_TRUE(r.ok()) << r.message;
  const ZeroOutputBound& b = r.lower_bound;
  ASSERT_TRUE(b.ok) << b.why;
  lft::StateSpace noisy_dob = r.dob;  // another DOB: perturbed, not even stable-checked
  noisy_dob.A *= 1.001;
  noisy_dob.D(0, 1) += 0.1;
  for (const lft::StateSpace& dob : {r.dob, noisy_dob}) {
    const lft::StateSpace cl = lft::LftLower(gp.P, dob);  // inputs [n', d'], output z
    Eigen::VectorXd x = Eigen::VectorXd::Zero(cl.order());
    double dz = 0.0, ez = 0.0;
    for (Eigen::Index k = 0; k < b.disturbance.rows(); ++k) {
      const Eigen::VectorXd w = b.disturbance.row(k).transpose();
      const double z = (cl.C * x + cl.D * w)(0);
      x = cl.A * x + cl.B * w;
      dz = std::max(dz, std::abs(z - b.response(k, 0)));
      ez += z * z;
    }
    EXPECT_LE(dz, 1e-12 * b.response.col(0).cwiseAbs().maxCoeff());
    EXPECT_NEAR(std::sqrt(ez) / b.disturbance.norm(), b.gamma, 1e-12);
  }
  EXPECT_GE(r.gamma, b.gamma);
}

TEST(HinfSynthesis, PartsReconstructTheConventionalDob) {
  const json doc = ExampleJson();
  for (const char* form : {"estimator", "observer"}) {
    json d = doc;
    d["synthesis"]["formulation"] = form;
    const SynthesisResult r = Synth(d);
    ASSERT_TRUE(r.ok()) << form << ": " << r.message;
    const DobParts p = SplitDob(r.dob);
    // The estimator form's D1 (u_e -> d_hat through the observer's plant copy) is
    // strictly proper, so Gn^-1 = -D1^-1 D2 is improper: given as a frequency
    // response. The observer form's D1 has a feedthrough.
    EXPECT_EQ(p.Gn_inv.proper, std::string(form) == "observer") << form;
    EXPECT_TRUE(p.D1.stable && p.D2.stable && p.Q.stable) << form;
    // D2 = Q Gn^-1 and Q = -D1 at every frequency
    const lft::FrequencyEvaluator D(r.dob), Q(p.Q.ss);
    for (double th : lft::LogGrid(1e-4, 3.0, 30)) {
      const lft::Complex z = std::polar(1.0, th);
      const Eigen::MatrixXcd dz = D(z);
      EXPECT_LE(std::abs(Q(z)(0, 0) + dz(0, 0)), 1e-8 * (1 + std::abs(dz(0, 0)))) << form;
      const lft::Complex gi = GnInvAt(r.dob, z);  // -D1^-1 D2 pointwise
      EXPECT_LE(std::abs(Q(z)(0, 0) * gi - dz(0, 1)), 1e-8 * (1 + std::abs(dz(0, 1)))) << form;
      if (p.Gn_inv.proper) {
        const lft::FrequencyEvaluator Gi(p.Gn_inv.ss);
        EXPECT_LE(std::abs(gi - Gi(z)(0, 0)), 1e-6 * (1 + std::abs(Gi(z)(0, 0)))) << form;
      }
    }
  }
}

}  // namespace
}  // namespace hinfdob::synth
