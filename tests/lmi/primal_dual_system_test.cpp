// The primal-dual phase's Newton system in its two forms: the least-squares
// form (QR of the scaled constraint matrix B) against the normal equations
// (Cholesky of M = B^T B), an independent method for the same system.
#include "lmi/primal_dual_system.h"

#include <random>

#include <gtest/gtest.h>

#include "lmi/barrier_oracle.h"
#include "lmi/lmi_model.h"
#include "lmi/primal_dual.h"
#include "lmi/sdp_solver.h"
#include "lmi/sizing.h"
#include "tests/lmi/sdp_examples.h"
#include "test_util.h"

namespace hinfdob::lmi::internal {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Scaled {
  std::vector<NtBlock> nt;
  BlockMatrix V;
};

Scaled ScaleAll(const SdpProblem& p, const BlockMatrix& X, const BlockMatrix& Z) {
  Scaled s;
  s.nt.resize(p.num_blocks());
  s.V.resize(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    EXPECT_TRUE(Scale(X[b], Z[b], p.IsDiagonal(b), &s.nt[b])) << "block " << b;
    s.V[b] = s.nt[b].V;
  }
  return s;
}

// A random symmetric target in the scaled space (diagonal blocks as vectors).
std::vector<MatrixXd> RandomTarget(const SdpProblem& p, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  std::vector<MatrixXd> T(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    const int d = p.BlockDim(b);
    T[b] = MatrixXd::NullaryExpr(d, p.IsDiagonal(b) ? 1 : d, [&] { return n01(rng); });
    if (!p.IsDiagonal(b)) T[b] = 0.5 * (T[b] + T[b].transpose()).eval();
  }
  return T;
}

// |A(G tZ G^T) - r| / |r|: how far a scaled dual direction misses its equation.
double Miss(const SdpProblem& p, const Scaled& s, const std::vector<MatrixXd>& tZ, const VectorXd& r) {
  BlockMatrix dZ(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) dZ[b] = Unscaled(s.nt[b], tZ[b]);
  return (ApplyAdjoint(p, dZ) - r).norm() / r.norm();
}

// The normal equations' solution of the same system: M dx = A(G T G^T) - r,
// tZ = T - G^T dX G.
void NormalEquations(const SdpProblem& p, const Scaled& s, const std::vector<MatrixXd>& T, const VectorXd& r,
                     VectorXd* dx, std::vector<MatrixXd>* tZ) {
  BarrierOracle oracle(p);
  MatrixXd M;
  oracle.ScaledHessian(s.V, &M);
  SchurSolver schur;
  ASSERT_TRUE(schur.Factor(M));
  BlockMatrix GTG(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) GTG[b] = Unscaled(s.nt[b], T[b]);
  *dx = schur.Solve(ApplyAdjoint(p, GTG) - r);
  const BlockMatrix dX = LinearPart(p, *dx);
  tZ->resize(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) (*tZ)[b] = T[b] - ScaledPrimal(s.nt[b], dX[b]);
}

// At CSDP's start (cond(M) moderate) both forms give the same step, and the
// least-squares one meets B^T tZ = r and tZ = T - B dx to rounding.
TEST(PrimalDualSystem, LeastSquaresAgreesWithTheNormalEquations) {
  std::mt19937 rng(5);
  for (const char* name : {"control1", "truss1", "hinf1"}) {
    const SdpProblem p = testing::SdplibProblem(name);
    const PrimalDualStart st = CsdpStart(p, -1);
    const Scaled s = ScaleAll(p, st.X, st.Z);
    ScaledLeastSquares ls(p);
    ASSERT_TRUE(ls.Factor(s.nt)) << name;
    const std::vector<MatrixXd> T = RandomTarget(p, rng);
    const VectorXd r = VectorXd::NullaryExpr(p.num_vars(), [&] { return std::normal_distribution<double>()(rng); });
    VectorXd dx, tz;
    ls.Solve(ls.Svec(T), r, &dx, &tz);
    VectorXd dx_ne;
    std::vector<MatrixXd> tz_ne;
    NormalEquations(p, s, T, r, &dx_ne, &tz_ne);
    EXPECT_LE((dx - dx_ne).norm(), 1e-8 * dx_ne.norm()) << name;
    const std::vector<MatrixXd> tZ = ls.Unsvec(tz);
    EXPECT_LE(Miss(p, s, tZ, r), 1e-12) << name;
    // tZ = T - G^T dX(dx) G, block by block.
    const BlockMatrix dX = LinearPart(p, dx);
    for (int b = 0; b < p.num_blocks(); ++b)
      EXPECT_LE((T[b] - ScaledPrimal(s.nt[b], dX[b]) - tZ[b]).norm(), 1e-10 * (1 + T[b].norm())) << name << " " << b;
    // svec is an isometry: inner products are the blocks' trace inner products.
    const std::vector<MatrixXd> U = RandomTarget(p, rng);
    EXPECT_NEAR(ls.Svec(T).dot(ls.Svec(U)), Inner(p, T, U), 1e-12 * (1 + ls.Svec(T).norm() * ls.Svec(U).norm()));
    // The minimal dual correction meets its equation too.
    EXPECT_LE(Miss(p, s, ls.Unsvec(ls.MinimalDual(r)), r), 1e-12) << name;
  }
}

// On hinf1 (no dual interior: the optimal x runs to |x| ~ 1e6 and cond(M)
// past 1/eps), at the phase's iterate after 20 iterations: for the predictor's
// system (target -D, the iterate's own dual residual) the normal equations'
// dual direction misses its equation by a large part of r_d, the
// least-squares one hardly at all: what the phase's switch relies on.
TEST(PrimalDualSystem, LeastSquaresKeepsTheDualEquationWhereMHasNoDigitsLeft) {
  const SdpProblem p = testing::SdplibProblem("hinf1");
  SdpSolverOptions o;
  o.variable_bound = kNoVariableBound;
  o.primal_dual_fallback = false;
  o.max_iterations = 20;
  const SdpResult res = IpoptSdpSolver().Solve(p, o);
  ASSERT_EQ(res.iterate.X.size(), static_cast<size_t>(p.num_blocks())) << res.message;
  const Scaled s = ScaleAll(p, res.iterate.X, res.iterate.Z);
  ScaledLeastSquares ls(p);
  ASSERT_TRUE(ls.Factor(s.nt));
  std::vector<MatrixXd> T(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) T[b] = -s.nt[b].d.asDiagonal().toDenseMatrix();
  const VectorXd r = p.c - ApplyAdjoint(p, res.iterate.Z);
  VectorXd dx, tz;
  ls.Solve(ls.Svec(T), r, &dx, &tz);
  VectorXd dx_ne;
  std::vector<MatrixXd> tz_ne;
  NormalEquations(p, s, T, r, &dx_ne, &tz_ne);
  const double miss_ls = Miss(p, s, ls.Unsvec(tz), r), miss_ne = Miss(p, s, tz_ne, r);
  std::printf("|x| %.2e, |r_d| %.2e; dual equation missed by (relative to |r_d|): least squares %.2e, normal equations %.2e\n",
              res.iterate.x.cwiseAbs().maxCoeff(), r.norm(), miss_ls, miss_ne);
  // (docs/benchmarks.md lists the misses measured along the phase.)
  EXPECT_LE(miss_ls, 1e-4);
  EXPECT_GE(miss_ne, 0.1);
  EXPECT_GE(miss_ne, 1e3 * miss_ls);
}

// B's columns from an LMI's Kronecker terms (symmetric, full, transposed and
// scalar variables, a scalar on an off-diagonal block) against the same problem
// without its structure (B from the sparse F_i): the same Newton step.
TEST(PrimalDualSystem, LeastSquaresFromTheKroneckerTermsAgreesWithTheSparseOnes) {
  std::mt19937 rng(11);
  auto rand = [&](int r, int c) { return testing::RandomMatrix(r, c, rng); };
  testing::KroneckerTestLmi t = testing::BoundedRealTestLmi(rng);
  LmiProblem& lmi = t.lmi;
  lmi.AddLmi(Expr(t.gamma) - Expr(MatrixXd::Constant(1, 1, 0.1)), "gamma");  // and a diagonal block
  const SdpProblem p = lmi.ToSdp();
  SdpProblem sparse = p;
  sparse.structure.clear();
  // A random positive definite pair (X, Z): every block scaled.
  BlockMatrix X(p.num_blocks()), Z(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    const int d = p.BlockDim(b);
    for (BlockMatrix* Y : {&X, &Z}) {
      if (p.IsDiagonal(b)) {
        (*Y)[b] = (rand(d, 1).array().abs() + 0.5).matrix();
      } else {
        const MatrixXd R = rand(d, d);
        (*Y)[b] = R * R.transpose() + MatrixXd::Identity(d, d);
      }
    }
  }
  const Scaled s = ScaleAll(p, X, Z);
  ScaledLeastSquares ls(p), ls_sparse(sparse);
  EXPECT_TRUE(ls.structured(0));
  EXPECT_TRUE(ls.structured(1));
  EXPECT_FALSE(ls_sparse.structured(0));
  ASSERT_TRUE(ls.Factor(s.nt));
  ASSERT_TRUE(ls_sparse.Factor(s.nt));
  const VectorXd T = ls.Svec(RandomTarget(p, rng));
  const VectorXd r = VectorXd::NullaryExpr(p.num_vars(), [&] { return std::normal_distribution<double>()(rng); });
  VectorXd dx, tz, dx_sparse, tz_sparse;
  ls.Solve(T, r, &dx, &tz);
  ls_sparse.Solve(T, r, &dx_sparse, &tz_sparse);
  EXPECT_LE((dx - dx_sparse).norm(), 1e-10 * dx_sparse.norm());
  EXPECT_LE((tz - tz_sparse).norm(), 1e-10 * tz_sparse.norm());
  EXPECT_LE(Miss(p, s, ls.Unsvec(tz), r), 1e-12);
}

// The least-squares matrix B (Rows x m doubles) is allowed where it fits the
// memory estimate's allowance: 48 m^2 + 80 sum(n^2) bytes against 8 Rows m.
TEST(PrimalDualSystem, LeastSquaresMatrixFitsTheMemoryEstimate) {
  auto shape = [](int m, int n) {
    SdpProblem p;
    p.block_sizes = {n};
    p.c = VectorXd::Ones(m);
    p.F.assign(m + 1, {});
    return p;
  };
  // n = 100: Rows = 5050. m = 20: 0.81 MB against 0.82 MB; m = 21: 0.85 against 0.82.
  EXPECT_TRUE(LeastSquaresFitsEstimate(shape(20, 100)));
  EXPECT_FALSE(LeastSquaresFitsEstimate(shape(21, 100)));
  EXPECT_TRUE(LeastSquaresFitsEstimate(testing::SdplibProblem("hinf1")));
}

}  // namespace
}  // namespace hinfdob::lmi::internal
