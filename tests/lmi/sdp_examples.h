// Shared SDP test problems with known answers (Drake's semidefinite_program_examples idea):
// each builder returns a problem and its optimum, derived by hand next to it.
#pragma once

#include <random>
#include <string>

#include <Eigen/Dense>

#include "lmi/lmi_model.h"
#include "lmi/sdpa_io.h"
#include "test_util.h"

namespace hinfdob::testing {

/// The SDPLIB problem `name` (e.g. "control1") of the repository's subset in tests/data/sdplib.
inline lmi::SdpProblem SdplibProblem(const std::string& name) {
  return lmi::ReadSdpaFile(std::string(HINFDOB_SDPLIB_DIR) + "/" + name + ".dat-s");
}

/// An LMI problem whose Kronecker structure has every kind of term: a bounded-real
/// LMI in P (symmetric), W, M (full) and gamma (a scalar, also off-diagonal), and
/// a second LMI with W transposed. Random data from rng; minimizes gamma.
struct KroneckerTestLmi {
  lmi::LmiProblem lmi;
  lmi::Variable P, W, M, gamma;
  int n = 5;
};
inline KroneckerTestLmi BoundedRealTestLmi(std::mt19937& rng) {
  using Eigen::MatrixXd;
  using lmi::Expr;
  auto rand = [&](int r, int c) { return RandomMatrix(r, c, rng); };
  KroneckerTestLmi t;
  const int n = t.n, nw = 2, ny = 2, nz = 1;
  const MatrixXd A = 0.5 * rand(n, n), B1 = rand(n, nw), C1 = rand(nz, n), C2 = rand(ny, n);
  const MatrixXd D11 = rand(nz, nw), D21 = rand(ny, nw);
  t.P = t.lmi.Symmetric(n, "P");
  t.W = t.lmi.Full(n, ny, "W");
  t.M = t.lmi.Full(nz, ny, "M");
  t.gamma = t.lmi.Scalar("gamma");
  const Expr Pe(t.P), We(t.W), Me(t.M);
  const lmi::Variable& g = t.gamma;
  t.lmi.AddLmi(lmi::SymBlock({{Pe, Pe * A - We * C2, Pe * B1 - We * D21, Expr(MatrixXd::Zero(n, nz))},
                              {Expr(), Pe, Expr(MatrixXd::Zero(n, nw)), (Expr(C1) - Me * C2).T()},
                              {Expr(), Expr(), g * MatrixXd::Identity(nw, nw), (Expr(D11) - Me * D21).T()},
                              {Expr(), Expr(), Expr(), g * MatrixXd::Identity(nz, nz)}}),
               "brl");
  t.lmi.AddLmi(lmi::SymBlock({{Expr(MatrixXd(10.0 * MatrixXd::Identity(ny, ny))), We.T() * MatrixXd(rand(n, 3))},
                              {Expr(), g * MatrixXd::Identity(3, 3) + Expr(MatrixXd(5.0 * MatrixXd::Identity(3, 3)))}}),
               "transposed");
  t.lmi.Minimize(Expr(g));
  return t;
}

struct KnownSdp {
  std::string name;
  lmi::SdpProblem problem;
  double optimum;
};

/// min x  s.t.  x - 1 >= 0: optimum 1.
inline KnownSdp TrivialSdp() {
  lmi::SdpProblem p;
  p.block_sizes = {-1};
  p.c = Eigen::VectorXd::Ones(1);
  p.F = {{{0, 0, 0, 1.0}}, {{0, 0, 0, 1.0}}};
  p.Validate();
  return {"trivial", p, 1.0};
}

/// min x1 + x2  s.t.  [x1 1; 1 x2] PSD: x1 x2 >= 1, optimum 2 at x1 = x2 = 1.
inline KnownSdp TwoByTwoSdp() {
  lmi::SdpProblem p;
  p.block_sizes = {2};
  p.c = Eigen::VectorXd::Ones(2);
  p.F = {{{0, 0, 1, -1.0}}, {{0, 0, 0, 1.0}}, {{0, 1, 1, 1.0}}};
  p.Validate();
  return {"2x2", p, 2.0};
}

/// P from P - A^T P A = Q by the Kronecker form (vec(A^T P A) = (A^T kron A^T) vec P).
inline Eigen::MatrixXd DiscreteLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd K = Eigen::MatrixXd::Identity(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) K.block(i * n, j * n, n, n) -= A(j, i) * A.transpose();
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  Eigen::VectorXd pv = K.fullPivLu().solve(q);
  Eigen::MatrixXd P = Eigen::Map<Eigen::MatrixXd>(pv.data(), n, n);
  return 0.5 * (P + P.transpose());
}

}  // namespace hinfdob::testing
