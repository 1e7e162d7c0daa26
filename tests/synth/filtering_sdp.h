// The projection (filtering) LMI of the DOB problem: an independent route to
// gamma_opt, used by the tests to cross-check the synthesis LMIs.
#pragma once

#include "lmi/lmi_model.h"
#include "synth/generalized_plant.h"
#include "synth/synthesis_internal.h"

namespace hinfdob::synth {

/// The output-estimation half of the projection conditions for discrete H-inf
/// synthesis (Gahinet and Apkarian 1994): with N a basis of null([C2 D21]),
///
///   [N 0; 0 I]^T [A^T S A - S, A^T S B1, C1^T; B1^T S A, B1^T S B1 - g I, D11^T; C1, D11, -g I] [N 0; 0 I] < 0,
///   S > 0,  minimize g.
///
/// Every controller achieving g needs such an S, so its infimum g_S is a lower
/// bound on gamma_opt for every plant, and its dual certifies one. For the DOB
/// problem it is tight: P12 = -1 (z = d - d_hat), so the other condition holds
/// for R -> inf and gamma_opt = g_S (the problem is an output-estimation one).
/// Measured: example 0.952151 (the full LMI's gamma_min 0.952178), order 24
/// 0.980626 (full 0.980741), with m = n(n+1)/2 + 1 variables instead of ~2n^2.
/// Its feasible set is unbounded too (S grows along P21's singular directions):
/// on 7 of 8 random specs the solve stalls at the variable box, and its dual has
/// no interior on the example either, so it certifies nothing there yet.
/// Rows of [C2 D21] are normalized first (the null space does not change).
inline lmi::SdpProblem FilteringSdp(const lft::StateSpace& P, const Channels& ch, int* gamma_index) {
  const int nw = ch.nw, nz = ch.nz, ny = ch.ny;
  using namespace internal;
  const PlantParts s = Split(P, ch);
  const int n = static_cast<int>(P.order());
  MatrixXd CD(ny, n + nw);
  CD << s.C2, s.D21;
  for (int i = 0; i < ny; ++i)
    if (CD.row(i).norm() > 0) CD.row(i) /= CD.row(i).norm();
  // orthonormal basis of null([C2 D21]) from the SVD
  Eigen::JacobiSVD<MatrixXd> svd(CD, Eigen::ComputeFullV);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i) rank += svd.singularValues()[i] > kRankRelTol;
  const MatrixXd N = svd.matrixV().rightCols(n + nw - rank);
  MatrixXd AB(n, n + nw), E0 = MatrixXd::Zero(n, n + nw), CDz(nz, n + nw), J = MatrixXd::Zero(n + nw, n + nw);
  AB << s.A, s.B1;
  E0.leftCols(n).setIdentity();
  CDz << s.C1, s.D11;
  J.bottomRightCorner(nw, nw).setIdentity();
  lmi::LmiProblem lmi;
  const lmi::Variable S = lmi.Symmetric(n, "S");
  const lmi::Variable g = lmi.Scalar("gamma");
  const Expr Se(S);
  const Expr M11 = MatrixXd(N.transpose() * AB.transpose()) * Se * MatrixXd(AB * N) -
                   MatrixXd(N.transpose() * E0.transpose()) * Se * MatrixXd(E0 * N) -
                   g * MatrixXd(N.transpose() * J * N);
  const Expr M = lmi::SymBlock({{M11, Expr(MatrixXd(N.transpose() * CDz.transpose()))},
                                {Expr(), -(g * MatrixXd::Identity(nz, nz))}});
  lmi.AddLmi(-M, "filtering (projection) LMI");
  lmi.AddLmi(Se, "S >= 0");
  lmi.Minimize(Expr(g));
  if (gamma_index) *gamma_index = g.offset;
  return lmi.ToSdp();
}

}  // namespace hinfdob::synth
