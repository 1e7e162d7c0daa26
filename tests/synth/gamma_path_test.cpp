// The observer gamma solve's paths (synth/gamma_path.cpp): the iterate's map
// under a change of coordinates, and the primal-dual path against the barrier
// path on the same LMI.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "io/format/spec.h"
#include "synth/generalized_plant.h"
#include "synth/synthesis_internal.h"

namespace hinfdob::synth::internal {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

json SpecJson(const std::string& name) {
  const std::string dir = std::string(HINFDOB_SOURCE_DIR);
  std::ifstream in(name == "tailsitter_xc" ? dir + "/examples/tailsitter_xc.json"
                                           : dir + "/tests/data/airframes/" + name + ".json");
  return json::parse(in);
}

ObserverPlant EstimatorPlant(const std::string& name, SynthesisOptions* options = nullptr) {
  const io::Spec spec = io::ParseSpec(SpecJson(name));
  if (options) *options = spec.synthesis;
  const ScaledPlant sc = ScaleSignals(BuildGeneralizedPlant(spec.Models()));
  return ObserverPlantOf(sc.gp, Formulation::kEstimator);
}

// The certified zero-output lower bound of the spec's DOB problem, on the
// same scaled plant as the LMI (as SynthesizeDob computes it).
double CertifiedBound(const std::string& name) {
  using Ch = PlantChannels;
  const io::Spec spec = io::ParseSpec(SpecJson(name));
  const ScaledPlant sc = ScaleSignals(BuildGeneralizedPlant(spec.Models()));
  const ZeroOutputBound b = ZeroOutputLowerBound(sc.gp.P, kDobChannels, {Ch::kYm - Ch::nz});
  return b.ok ? b.gamma : 0.0;
}

// Sorted eigenvalues of X^1/2 Z X^1/2 (those of X Z) of one block.
VectorXd ComplementarityEigenvalues(const MatrixXd& X, const MatrixXd& Z, bool diagonal) {
  if (diagonal) {
    VectorXd v = X.col(0).cwiseProduct(Z.col(0));
    std::sort(v.data(), v.data() + v.size());
    return v;
  }
  const MatrixXd Lx = Eigen::LLT<MatrixXd>(X).matrixL();
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(Lx.transpose() * Z * Lx, Eigen::EigenvaluesOnly).eigenvalues();
}

// An iterate of the primal-dual phase on the example's observer LMI, mapped to
// the coordinates where its P is I, is the same point of the same problem:
// the same objective and dual objective, the eigenvalues of X Z per block (its
// centrality), the primal residual, and the dual residual's action on every
// direction (mapped alike).
TEST(GammaPath, MappedIterateIsTheSamePoint) {
  const ObserverPlant op = EstimatorPlant("tailsitter_xc");
  const Coordinates c{op, MatrixXd::Identity(op.P.order(), op.P.order())};
  const ObserverLmi L = CoordinateLmi(c);
  const lmi::SdpProblem sdp = L.problem.ToSdp();
  lmi::SdpSolverOptions o;
  o.primal_dual_fallback = false;
  o.variable_bound = lmi::kNoVariableBound;
  int seen = 0;  // a point well into the path: the 8th strictly feasible iterate
  o.primal_dual_stop = [&seen](const VectorXd&, const lmi::PrimalDualBestPair&) { return ++seen == 8; };
  const lmi::SdpResult r = lmi::IpoptSdpSolver().Solve(sdp, o);
  ASSERT_TRUE(r.primal_dual_paused) << r.message;
  const lmi::SdpIterate& it = r.iterate;
  ASSERT_GT(lmi::MinEigenvalue(sdp, lmi::EvaluateSlack(sdp, it.x)), 0.0);
  const MatrixXd P = L.problem.Value(L.P, it.x);
  const MatrixXd Lc = Eigen::LLT<MatrixXd>(P).matrixL();
  const MatrixXd Tr = Lc.transpose().inverse();
  const VectorXd sv = Eigen::JacobiSVD<MatrixXd>(P).singularValues();
  ASSERT_GT(sv(0) / sv(sv.size() - 1), 10.0);  // P far from I
  const VectorXd x2 = MapObserverPoint(L, it.x, Tr);
  const Coordinates c2 = Recoordinate(c, Tr, Lc.transpose());
  const ObserverLmi L2 = CoordinateLmi(c2);
  const lmi::SdpProblem sdp2 = L2.problem.ToSdp();
  lmi::SdpIterate m;
  ASSERT_TRUE(MapObserverIterate(sdp, it, sdp2, x2, Tr, Lc.transpose(), op.ch, &m));
  EXPECT_LT((L2.problem.Value(L2.P, x2) - MatrixXd::Identity(P.rows(), P.cols())).norm(), 1e-10);
  EXPECT_NEAR(sdp2.c.dot(x2), sdp.c.dot(it.x), 1e-14);
  const double dobj = lmi::InnerWithF(sdp, 0, it.Z);
  EXPECT_NEAR(lmi::InnerWithF(sdp2, 0, m.Z), dobj, 1e-10 * (1 + std::abs(dobj)));
  const lmi::BlockMatrix X1 = lmi::EvaluateSlack(sdp, it.x), X2 = lmi::EvaluateSlack(sdp2, x2);
  for (int b = 0; b < sdp.num_blocks(); ++b) {
    const bool diag = sdp.IsDiagonal(b);
    const VectorXd e1 = ComplementarityEigenvalues(it.X[b], it.Z[b], diag);
    const VectorXd e2 = ComplementarityEigenvalues(m.X[b], m.Z[b], diag);
    EXPECT_LT((e1 - e2).cwiseAbs().maxCoeff(), 1e-8 * e1.cwiseAbs().maxCoeff()) << "block " << b;
    // the primal residual X(x) - X: its eigenvalues (congruence keeps their signs and rank)
    const double r1 = (X1[b] - it.X[b]).norm(), r2 = (X2[b] - m.X[b]).norm();
    EXPECT_LT(r2, 1e-6 * (1 + X2[b].norm())) << "block " << b << " (before: " << r1 << ")";
  }
  // (c - A(Z)) . d for a direction d, and its image under the (linear) map.
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 3; ++trial) {
    VectorXd d(sdp.num_vars());
    for (int i = 0; i < d.size(); ++i) d[i] = g(rng);
    const VectorXd d2 = MapObserverPoint(L, d, Tr);
    const double a = (sdp.c - lmi::ApplyAdjoint(sdp, it.Z)).dot(d);
    const double b = (sdp2.c - lmi::ApplyAdjoint(sdp2, m.Z)).dot(d2);
    const double scale = sdp.c.cwiseAbs().dot(d.cwiseAbs()) + lmi::ApplyAdjoint(sdp, it.Z).cwiseAbs().dot(d.cwiseAbs());
    EXPECT_NEAR(a, b, 1e-8 * scale) << "trial " << trial;
  }
  // Another layout (the LMI without its bounds) is refused, the iterate untouched.
  const lmi::SdpProblem unbounded = BuildObserverLmi(c2.plant.P, c2.plant.ch, std::nullopt, false, c2.T).problem.ToSdp();
  lmi::SdpIterate untouched;
  EXPECT_FALSE(MapObserverIterate(sdp, it, unbounded, x2, Tr, Lc.transpose(), op.ch, &untouched));
  EXPECT_TRUE(untouched.Z.empty());
}

// The two paths of the gamma solve end at the same gamma_min, each above the
// other's certified lower bound, on the example and airframes with other Ts,
// channels and delays; the primal-dual path (optimal on all four) runs
// no phase I and no barrier stage, in fewer Newton iterations, and
// ObserverGammaPath takes it without the barrier path.
TEST(GammaPath, PrimalDualAndBarrierPathsAgree) {
  const lmi::IpoptSdpSolver solver;
  for (const char* name : {"tailsitter_xc", "quad_vz", "hexa_vx", "quad250_vx"}) {
    SynthesisOptions options;
    const ObserverPlant op = EstimatorPlant(name, &options);
    lmi::SdpSolverOptions so = SolverOptions(options);
    so.mumps_scaling = false;  // as ObserverFormulation solves it
    Coordinates cp, cb, cg;
    lmi::SdpProblem sp, sb, sg;
    const lmi::SdpResult pd = ObserverPrimalDualPath(op, solver, so, &cp, &sp);
    const lmi::SdpResult bp = ObserverBarrierPath(op, solver, so, &cb, &sb);
    ASSERT_EQ(pd.status, lmi::SdpStatus::kOptimal) << name << ": " << pd.message;
    // The barrier path ends optimal or, at its end's DIMACS floor of ~1.2e-7
    // (hexa_vx), inaccurate: a certified pair either way.
    ASSERT_TRUE(bp.status == lmi::SdpStatus::kOptimal || bp.status == lmi::SdpStatus::kInaccurate)
        << name << ": " << bp.message;
    ASSERT_TRUE(bp.has_pair) << name;
    EXPECT_LT(bp.gap, 2e-7) << name;
    EXPECT_NEAR(pd.primal_objective, bp.primal_objective, 2e-7 * bp.primal_objective) << name;
    // gamma_min above the certified zero-output bound (exact: any causal DOB
    // is above it), and above the other pair's dual objective, which bounds
    // the optimum only to that pair's own accuracy (its dual residual and gap,
    // DIMACS err1 and err5, relative).
    const double bound = CertifiedBound(name);
    ASSERT_GT(bound, 0.0) << name;
    EXPECT_GE(pd.primal_objective, bound * (1 - 1e-12)) << name;
    EXPECT_GE(bp.primal_objective, bound * (1 - 1e-12)) << name;
    auto accuracy = [](const lmi::SdpResult& r) {
      return std::max(1e-9, (std::abs(r.dimacs[0]) + std::abs(r.dimacs[4])) * (1 + std::abs(r.dual_objective)));
    };
    EXPECT_GT(pd.primal_objective, bp.dual_objective - accuracy(bp)) << name;
    EXPECT_GT(bp.primal_objective, pd.dual_objective - accuracy(pd)) << name;
    EXPECT_EQ(pd.phase1_iterations, 0) << name;
    EXPECT_EQ(pd.stages, 0) << name;
    EXPECT_LT(pd.iterations, bp.iterations) << name;
    // Its points are strictly feasible in the coordinates it ended in (those
    // the conditioning solve starts from: gamma 1e-6 and more above gamma_min;
    // nearer the end X's smallest eigenvalues are at rounding level).
    ASSERT_EQ(pd.x.size(), sp.num_vars()) << name;
    EXPECT_GT(lmi::MinEigenvalue(sp, lmi::EvaluateSlack(sp, pd.x)), 0.0) << name;
    ASSERT_FALSE(pd.stage_x.empty()) << name;
    const int gi = sp.num_vars() - 1;  // gamma, the last variable
    ASSERT_EQ(sp.c[gi], 1.0);
    int inside = 0;
    for (const VectorXd& x : pd.stage_x) {
      if (x[gi] < pd.primal_objective * (1 + 1e-6)) continue;
      ++inside;
      EXPECT_GT(lmi::MinEigenvalue(sp, lmi::EvaluateSlack(sp, x)), 0.0) << name << ": gamma " << x[gi];
    }
    EXPECT_GT(inside, 5) << name;
    const lmi::SdpResult g = ObserverGammaPath(op, solver, so, &cg, &sg);
    EXPECT_EQ(g.iterations, pd.iterations) << name << ": " << g.message;
    EXPECT_EQ(g.message.find("barrier path"), std::string::npos) << name << ": " << g.message;
  }
}

}  // namespace
}  // namespace hinfdob::synth::internal
