#include "lmi/lmi_model.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

namespace hinfdob::lmi {
namespace {

using Eigen::MatrixXd;

MatrixXd Rand(int r, int c, std::mt19937& rng) { return testing::RandomMatrix(r, c, rng); }

TEST(LmiModel, ExpressionsEvaluateAsMatrixAlgebra) {
  std::mt19937 rng(1);
  LmiProblem lmi;
  const Variable X = lmi.Symmetric(3, "X");
  const Variable K = lmi.Full(2, 3, "K");
  const Variable g = lmi.Scalar("g");
  const MatrixXd A = Rand(3, 3, rng), B = Rand(3, 2, rng), M = Rand(2, 2, rng);
  Eigen::VectorXd x = Eigen::VectorXd::Random(lmi.num_scalars());
  const MatrixXd Xv = lmi.Value(X, x), Kv = lmi.Value(K, x);
  EXPECT_EQ(Xv, Xv.transpose());
  const double gv = x[g.offset];
  const Expr e = He(A * Expr(X)) + B * Expr(K) - (B * Expr(K)).T().T() + Expr(X) * A.transpose();
  (void)M;
  const MatrixXd ref = A * Xv + Xv * A.transpose() + Xv * A.transpose();
  EXPECT_LE((e.Evaluate(x) - ref).norm(), 1e-13);
  // block assembly with an explicit transpose
  const Expr b2 = SymBlock({{Expr(X), Expr(K).T()}, {Expr(), g * MatrixXd::Identity(2, 2)}});
  MatrixXd r2(5, 5);
  r2 << Xv, Kv.transpose(), Kv, gv * MatrixXd::Identity(2, 2);
  EXPECT_LE((b2.Evaluate(x) - r2).norm(), 1e-14);
  EXPECT_NEAR(Trace(Expr(X)).Evaluate(x)(0, 0), Xv.trace(), 1e-14);
}

TEST(LmiModel, SetValueIsTheInverseOfValue) {
  std::mt19937 rng(5);
  LmiProblem lmi;
  const Variable X = lmi.Symmetric(3, "X");
  const Variable K = lmi.Full(2, 3, "K");
  const Variable g = lmi.Scalar("g");
  const MatrixXd S = Rand(3, 3, rng), Kv = Rand(2, 3, rng);
  const MatrixXd Xv = S + S.transpose();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(lmi.num_scalars());
  lmi.SetValue(X, Xv, &x);
  lmi.SetValue(K, Kv, &x);
  lmi.SetValue(g, MatrixXd::Constant(1, 1, 2.5), &x);
  EXPECT_EQ(lmi.Value(X, x), Xv);
  EXPECT_EQ(lmi.Value(K, x), Kv);
  EXPECT_EQ(x[g.offset], 2.5);
  // a symmetric variable takes the symmetric part
  lmi.SetValue(X, S, &x);
  EXPECT_LE((lmi.Value(X, x) - 0.5 * (S + S.transpose())).norm(), 1e-15);
  EXPECT_THROW(lmi.SetValue(K, Xv, &x), std::invalid_argument);
  Eigen::VectorXd shorter(lmi.num_scalars() - 1);
  EXPECT_THROW(lmi.SetValue(X, Xv, &shorter), std::invalid_argument);
}

TEST(LmiModel, CompiledSdpReproducesTheLmis) {
  std::mt19937 rng(2);
  LmiProblem lmi;
  const Variable P = lmi.Symmetric(4, "P");
  const Variable Y = lmi.Full(2, 4, "Y");
  const Variable g = lmi.Scalar("g");
  const MatrixXd A = Rand(4, 4, rng), B = Rand(4, 2, rng);
  const Expr l1 = SymBlock({{Expr(P) - A.transpose() * Expr(P) * A, -1.0 * (Expr(Y).T() * B.transpose())},
                            {Expr(), g * MatrixXd::Identity(4, 4)}});
  lmi.AddLmi(l1, "l1");
  lmi.AddLmi(Expr(P), "P");
  lmi.AddLmi(Expr(g) - Expr(MatrixXd::Constant(1, 1, 0.5)), "g");
  lmi.Minimize(2.0 * Expr(g) + Trace(Expr(P)));
  const SdpProblem sdp = lmi.ToSdp();
  ASSERT_EQ(sdp.num_blocks(), 3);  // two dense blocks, one diagonal block for the 1x1 LMI
  EXPECT_EQ(sdp.block_sizes[0], 8);
  EXPECT_EQ(sdp.block_sizes[2], -1);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(lmi.num_scalars());
  const BlockMatrix S = EvaluateSlack(sdp, x);
  EXPECT_LE((S[0] - l1.Evaluate(x)).norm(), 1e-12);
  EXPECT_LE((S[1] - lmi.Value(P, x)).norm(), 1e-12);
  EXPECT_NEAR(S[2](0, 0), x[g.offset] - 0.5, 1e-14);
  EXPECT_NEAR(sdp.c.dot(x), lmi.ObjectiveValue(x), 1e-12);
}

TEST(LmiModel, RejectsAsymmetricLmisAndBadShapes) {
  LmiProblem lmi;
  const Variable X = lmi.Symmetric(2, "X");
  MatrixXd A(2, 2);
  A << 1, 2, 0, 1;
  lmi.AddLmi(A * Expr(X), "not symmetric");
  EXPECT_THROW(lmi.ToSdp(), std::logic_error);
  EXPECT_THROW(lmi.AddLmi(Expr(lmi.Full(2, 3, "K")), "not square"), std::invalid_argument);
  EXPECT_THROW(Block({{Expr(X), Expr(MatrixXd::Zero(3, 1))}}), std::invalid_argument);
  EXPECT_THROW(Expr(X) + Expr(MatrixXd::Zero(3, 3)), std::invalid_argument);
}

TEST(LmiModel, RefusesProblemsBeyondTheSdpFormsIndexRange) {
  // 2^21 scalars: ToSdp packs (scalar, row, column) into one 64-bit key.
  LmiProblem lmi;
  const Variable g = lmi.Scalar("g");
  lmi.Full(1, (1 << 21) - 1, "wide");  // g and these: 2^21 scalars
  lmi.AddLmi(Expr(g), "g");
  EXPECT_THROW(lmi.ToSdp(), std::length_error);
  LmiProblem fits;
  const Variable h = fits.Scalar("h");
  fits.Full(1, (1 << 21) - 2, "wide");
  fits.AddLmi(Expr(h) - Expr(MatrixXd::Constant(1, 1, 2.0)), "h");
  const SdpProblem sdp = fits.ToSdp();
  ASSERT_EQ(sdp.F[h.offset + 1].size(), 1u);
  EXPECT_EQ(sdp.F[h.offset + 1][0].value, 1.0);
  EXPECT_EQ(sdp.F[0][0].value, 2.0);
}

// Validate puts each F_i in (block, row, column) order with one entry per
// position (lower-triangle entries folded on the upper, duplicates summed,
// zeros dropped) and leaves a matrix already in that form as it is.
TEST(SdpProblemValidate, SortsMergesAndKeepsCanonicalMatrices) {
  SdpProblem p;
  p.block_sizes = {3, -2};
  p.c = Eigen::VectorXd::Ones(2);
  p.F.resize(3);
  p.F[0] = {{0, 0, 0, 1.0}, {0, 1, 1, 1.0}, {0, 2, 2, 1.0}, {1, 0, 0, 1.0}, {1, 1, 1, 1.0}};
  p.F[1] = {{1, 1, 1, 2.0}, {0, 2, 0, 0.5}, {0, 0, 2, 0.25}, {0, 1, 1, 3.0}, {0, 1, 1, -3.0}, {0, 0, 1, 0.0}};
  p.F[2] = {{0, 0, 1, 1.0}, {0, 1, 2, -1.0}, {1, 0, 0, 4.0}};
  const std::vector<SdpEntry> canonical = p.F[2];
  p.Validate();
  ASSERT_EQ(p.F[1].size(), 2u);
  EXPECT_EQ(p.F[1][0].block, 0);
  EXPECT_EQ(p.F[1][0].row, 0);
  EXPECT_EQ(p.F[1][0].col, 2);
  EXPECT_EQ(p.F[1][0].value, 0.75);
  EXPECT_EQ(p.F[1][1].block, 1);
  EXPECT_EQ(p.F[1][1].value, 2.0);
  ASSERT_EQ(p.F[2].size(), canonical.size());
  for (size_t k = 0; k < canonical.size(); ++k) {
    EXPECT_EQ(p.F[2][k].row, canonical[k].row);
    EXPECT_EQ(p.F[2][k].col, canonical[k].col);
    EXPECT_EQ(p.F[2][k].value, canonical[k].value);
  }
  // in order but holding a zero: the zero goes
  p.F[2].insert(p.F[2].begin() + 1, SdpEntry{0, 1, 1, 0.0});
  p.Validate();
  EXPECT_EQ(p.F[2].size(), canonical.size());
}

}  // namespace
}  // namespace hinfdob::lmi
