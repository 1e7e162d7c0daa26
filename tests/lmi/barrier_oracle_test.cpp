// The structured (Kronecker) Hessian of the barrier against the generic sparse
// one, on LMIs with symmetric, full, transposed and scalar variables.
#include "lmi/barrier_oracle.h"

#include <gtest/gtest.h>

#include <random>

#include "lmi/lmi_model.h"
#include "sdp_examples.h"
#include "test_util.h"

namespace hinfdob::lmi {
namespace {

using Eigen::MatrixXd;

MatrixXd Rand(int r, int c, std::mt19937& rng) { return testing::RandomMatrix(r, c, rng); }

// Hessians at x with and without the structure; also checks the structure is used.
void CompareHessians(const SdpProblem& p, const Eigen::VectorXd& x, double* rel_err, bool expect_structured = true) {
  SdpProblem generic = p;
  generic.structure.clear();
  internal::BarrierOracle so(p), go(generic);
  ASSERT_TRUE(so.Evaluate(x));
  ASSERT_TRUE(go.Evaluate(x));
  EXPECT_EQ(so.structured(0), expect_structured);
  EXPECT_FALSE(go.structured(0));
  const MatrixXd& Hs = so.Hessian();
  const MatrixXd& Hg = go.Hessian();
  *rel_err = (Hs - Hg).norm() / Hg.norm();
}

TEST(BarrierOracle, StructuredHessianEqualsGenericOnABoundedRealLmi) {
  std::mt19937 rng(7);
  testing::KroneckerTestLmi t = testing::BoundedRealTestLmi(rng);
  const int n = t.n;
  const LmiProblem& lmi = t.lmi;
  const Variable &P = t.P, &Wv = t.W, &M = t.M, &g = t.gamma;
  const SdpProblem p = lmi.ToSdp();
  ASSERT_EQ(p.structure.size(), p.block_sizes.size());
  ASSERT_FALSE(p.structure[0].empty());
  // A point where both LMIs hold: P = 2 I, W = 0, M = 0, gamma large.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_vars());
  MatrixXd Pv = 2.0 * MatrixXd::Identity(n, n) + 0.1 * Rand(n, n, rng);
  Pv = 0.5 * (Pv + Pv.transpose()).eval();
  for (int i = 0, k = 0; i < n; ++i)
    for (int j = i; j < n; ++j) x[P.offset + k++] = Pv(i, j);
  for (int i = 0; i < Wv.NumScalars(); ++i) x[Wv.offset + i] = 0.01 * (i % 3 - 1);
  x[M.offset] = 0.05;
  x[g.offset] = 50.0;
  double err = 1.0;
  CompareHessians(p, x, &err);
  EXPECT_LT(err, 1e-12);
}

TEST(BarrierOracle, StructuredHessianSurvivesPhaseOneAndTheBoxAndDetectsGaps) {
  // A problem whose structure does not cover a variable (hand-added entry) must
  // fall back to the generic path and still agree.
  std::mt19937 rng(3);
  LmiProblem lmi;
  const Variable X = lmi.Symmetric(3, "X");
  const MatrixXd A = Rand(3, 3, rng);
  lmi.AddLmi(Expr(MatrixXd(4.0 * MatrixXd::Identity(3, 3))) - MatrixXd(A.transpose()) * Expr(X) * A + Expr(X), "lyap");
  SdpProblem p = lmi.ToSdp();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_vars());
  x[0] = 0.3;
  double err = 1.0;
  CompareHessians(p, x, &err);
  EXPECT_LT(err, 1e-12);
  // Append a variable with an entry in block 0 that the structure does not know.
  p.c.conservativeResize(p.num_vars() + 1);
  p.c[p.num_vars() - 1] = 0.0;
  p.F.push_back({{0, 0, 1, 1.0}});
  p.Validate();
  x.conservativeResize(p.num_vars());
  x[p.num_vars() - 1] = 0.2;
  CompareHessians(p, x, &err, false);
  EXPECT_LT(err, 1e-12);
}

TEST(BarrierOracle, SolverGivesTheSameOptimumWithAndWithoutStructure) {
  // Phase I (from an infeasible start) and the box are built from the structured
  // problem; the whole solve must match the generic one.
  std::mt19937 rng(11);
  const int n = 4;
  const MatrixXd A = 0.6 * Rand(n, n, rng), B = Rand(n, 1, rng), C = Rand(1, n, rng);
  LmiProblem lmi;
  const Variable P = lmi.Symmetric(n, "P");
  const Variable g = lmi.Scalar("gamma");
  const Expr Pe(P);
  lmi.AddLmi(SymBlock({{Pe, Pe * A, Pe * B, Expr(MatrixXd::Zero(n, 1))},
                       {Expr(), Pe, Expr(MatrixXd::Zero(n, 1)), Expr(MatrixXd(C.transpose()))},
                       {Expr(), Expr(), Expr(g), Expr(MatrixXd::Zero(1, 1))},
                       {Expr(), Expr(), Expr(), Expr(g)}}),
             "brl");
  lmi.AddLmi(Pe - Expr(MatrixXd(1e-6 * MatrixXd::Identity(n, n))), "P > 0");
  lmi.Minimize(Expr(g));
  const SdpProblem p = lmi.ToSdp();
  SdpProblem generic = p;
  generic.structure.clear();
  const IpoptSdpSolver solver;
  // The primal-dual phase (its Schur complement is the structured assembly
  // with the Nesterov-Todd scaling in place of X^-1), and the barrier path
  // with its phase I.
  SdpSolverOptions barrier;
  barrier.algorithm = SdpAlgorithm::kBarrierPredictor;
  for (const SdpSolverOptions& o : {SdpSolverOptions(), barrier}) {
    const SdpResult rs = solver.Solve(p, o), rg = solver.Solve(generic, o);
    ASSERT_EQ(rs.status, SdpStatus::kOptimal) << rs.message;
    ASSERT_EQ(rg.status, SdpStatus::kOptimal) << rg.message;
    if (o.algorithm == SdpAlgorithm::kPrimalDual) {
      EXPECT_GT(rs.primal_dual_iterations, 0);
    } else {
      EXPECT_GT(rs.phase1_iterations, 0);
    }
    EXPECT_NEAR(rs.primal_objective, rg.primal_objective, 1e-7 * std::abs(rg.primal_objective));
  }
}

// M_ij = tr(V F_i V F_j) from the structured assembly equals the generic
// sparse one and a dense evaluation, for a V that is not any X^-1.
TEST(BarrierOracle, ScaledHessianMatchesDenseTraces) {
  std::mt19937 rng(5);
  const int n = 3;
  const MatrixXd A = 0.5 * Rand(n, n, rng), B = Rand(n, 1, rng);
  LmiProblem lmi;
  const Variable P = lmi.Symmetric(n, "P");
  const Variable g = lmi.Scalar("gamma");
  const Expr Pe(P);
  lmi.AddLmi(SymBlock({{Pe, Pe * A, Pe * B}, {Expr(), Pe, Expr(MatrixXd::Zero(n, 1))}, {Expr(), Expr(), Expr(g)}}),
             "lyap");
  lmi.Minimize(Expr(g));
  const SdpProblem p = lmi.ToSdp();
  ASSERT_FALSE(p.structure.empty());
  SdpProblem generic = p;
  generic.structure.clear();
  BlockMatrix V(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    const int d = p.BlockDim(b);
    if (p.IsDiagonal(b)) {
      V[b] = (Rand(d, 1, rng).array().abs() + 0.5).matrix();
    } else {
      const MatrixXd R = Rand(d, d, rng);
      V[b] = R * R.transpose() + MatrixXd::Identity(d, d);
    }
  }
  const internal::BarrierOracle os(p), og(generic);
  ASSERT_TRUE(os.structured(0));
  MatrixXd Ms, Mg;
  os.ScaledHessian(V, &Ms);
  og.ScaledHessian(V, &Mg);
  const int m = p.num_vars();
  MatrixXd Md(m, m);
  std::vector<BlockMatrix> Fd(m);
  for (int i = 0; i < m; ++i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
    e[i] = 1.0;
    const BlockMatrix Xe = EvaluateSlack(p, e), X0 = EvaluateSlack(p, Eigen::VectorXd::Zero(m));
    Fd[i].resize(p.num_blocks());
    for (int b = 0; b < p.num_blocks(); ++b) Fd[i][b] = Xe[b] - X0[b];
  }
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      double t = 0.0;
      for (int b = 0; b < p.num_blocks(); ++b)
        t += p.IsDiagonal(b) ? (V[b].array().square() * Fd[i][b].array() * Fd[j][b].array()).sum()
                             : (V[b] * Fd[i][b] * V[b] * Fd[j][b]).trace();
      Md(i, j) = t;
    }
  EXPECT_LT((Ms - Md).norm(), 1e-10 * Md.norm());
  EXPECT_LT((Mg - Md).norm(), 1e-10 * Md.norm());
}

// On an SDPA file with one-entry F_i (SDPLIB theta1: a 50 x 50 block, m = 104)
// ScaledHessian sums W F_a W only where it is read; with V = X^-1 it must equal
// the barrier Hessian, which forms W F_a W as rank-one sums.
TEST(BarrierOracle, EntrywiseScaledHessianEqualsTheHessian) {
  const SdpProblem p = testing::SdplibProblem("theta1");
  internal::BarrierOracle o(p);
  // theta1: X(x) = x_1 I - ... is positive definite for a large first variable.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_vars());
  x[0] = 100.0;
  ASSERT_TRUE(o.Evaluate(x));
  const MatrixXd H = o.Hessian();
  MatrixXd M;
  o.ScaledHessian(o.W(), &M);
  EXPECT_LT((M - H).norm(), 1e-12 * H.norm());
  EXPECT_GT(H.norm(), 0.0);
}

}  // namespace
}  // namespace hinfdob::lmi
