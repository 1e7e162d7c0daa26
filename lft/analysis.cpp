#include "lft/analysis.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hinfdob::lft {

namespace {
using Eigen::MatrixXd;
}

Roots Poles(const StateSpace& sys) {
  Roots r;
  const auto n = sys.order();
  if (n == 0) return r;
  if (!sys.A.allFinite()) throw std::domain_error("Poles: A has a non-finite entry");
  Eigen::EigenSolver<MatrixXd> es(sys.A, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("Poles: eigenvalue solver failed");
  for (Eigen::Index i = 0; i < n; ++i) r.push_back(es.eigenvalues()[i]);
  // Eigen returns exact conjugate pairs and exact zeros for real eigenvalues.
  SortRoots(r);
  return r;
}

double SpectralRadius(const StateSpace& sys) {
  double rho = 0.0;
  for (const auto& p : Poles(sys)) rho = std::max(rho, std::abs(p));
  return rho;
}

bool IsStable(const StateSpace& sys, double margin) { return SpectralRadius(sys) < 1.0 - margin; }

double H2Norm(const StateSpace& sys) {
  RequireFinite(sys, "H2Norm");
  double sq = sys.D.squaredNorm();
  if (sys.order() > 0) {
    if (SpectralRadius(sys) >= 1.0) throw std::domain_error("H2Norm: the system is not stable");
    // P_{k+1} = P_k + A_k P_k A_k', A_{k+1} = A_k^2: after k steps P sums 2^k terms.
    MatrixXd Ak = sys.A, P = sys.B * sys.B.transpose();
    for (int k = 0; k < 128; ++k) {
      const MatrixXd add = Ak * P * Ak.transpose();
      P += add;
      if (add.norm() <= kH2DoublingRelTol * P.norm()) break;
      Ak = (Ak * Ak).eval();
    }
    sq += (sys.C * P * sys.C.transpose()).trace();
  }
  return std::sqrt(sq);
}

Roots InvariantZeros(const StateSpace& sys) {
  if (sys.inputs() != sys.outputs())
    throw std::invalid_argument("InvariantZeros: system must be square");
  const auto n = sys.order(), m = sys.inputs();
  Roots z;
  if (n == 0) return z;
  MatrixXd P(n + m, n + m), E = MatrixXd::Zero(n + m, n + m);
  P << sys.A, sys.B, sys.C, sys.D;
  E.topLeftCorner(n, n).setIdentity();
  // Scale the input/output rows and columns so that B, C and D are of the size of A.
  const double sa = std::max(sys.A.norm(), 1e-300);
  const double sb = sys.B.norm(), sc = sys.C.norm();
  if (sb > 0) P.rightCols(m) *= sa / sb;
  if (sc > 0) P.bottomRows(m) *= sa / sc;
  Eigen::GeneralizedEigenSolver<MatrixXd> ges(P, E, false);
  if (ges.info() != Eigen::Success) throw std::runtime_error("InvariantZeros: QZ failed");
  const auto& alpha = ges.alphas();
  const auto& beta = ges.betas();
  for (Eigen::Index i = 0; i < n + m; ++i) {
    if (std::abs(alpha[i]) > kInfiniteEigRatio * std::abs(beta[i]) * std::max(1.0, sa)) continue;
    z.push_back(alpha[i] / beta[i]);
  }
  NormalizeConjugates(z, 1e-9);
  SortRoots(z);
  return z;
}

StateSpace ControllablePart(const StateSpace& sys, double rel_tol) {
  const auto n = sys.order();
  if (n == 0) return sys;
  const double tol = rel_tol * std::max({sys.A.norm(), sys.B.norm(), 1.0});
  MatrixXd A = sys.A, B = sys.B, C = sys.C;
  Eigen::Index off = 0, prev_off = 0, prev_r = 0;
  while (off < n) {
    const Eigen::Index k = n - off;
    MatrixXd M = (off == 0) ? MatrixXd(B) : MatrixXd(A.block(off, prev_off, k, prev_r));
    if (M.cols() == 0) break;
    Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeFullU);
    Eigen::Index r = 0;
    while (r < svd.singularValues().size() && svd.singularValues()(r) > tol) ++r;
    const MatrixXd U = svd.matrixU();
    A.middleRows(off, k) = U.transpose() * A.middleRows(off, k);
    A.middleCols(off, k) = A.middleCols(off, k) * U;
    B.middleRows(off, k) = U.transpose() * B.middleRows(off, k);
    C.middleCols(off, k) = C.middleCols(off, k) * U;
    if (r == 0) break;
    prev_off = off;
    prev_r = r;
    off += r;
  }
  return StateSpace(A.topLeftCorner(off, off), B.topRows(off), C.leftCols(off), sys.D, sys.Ts);
}

StateSpace ObservablePart(const StateSpace& sys, double rel_tol) {
  StateSpace dual(sys.A.transpose(), sys.C.transpose(), sys.B.transpose(), sys.D.transpose(), sys.Ts);
  StateSpace r = ControllablePart(dual, rel_tol);
  return StateSpace(r.A.transpose(), r.C.transpose(), r.B.transpose(), sys.D, sys.Ts);
}

StateSpace MinimalRealization(const StateSpace& sys, double rel_tol) {
  return ObservablePart(ControllablePart(sys, rel_tol), rel_tol);
}

StateSpace Balance(const StateSpace& sys) {
  const auto n = sys.order();
  if (n == 0) return sys;
  RequireFinite(sys, "Balance");
  MatrixXd A = sys.A, B = sys.B, C = sys.C;
  // Osborne iteration with power-of-2 factors (LAPACK dgebal's rule, with the
  // input and output coupling counted in the row and column norms).
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i)) + C.col(i).cwiseAbs().sum();
      const double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i)) + B.row(i).cwiseAbs().sum();
      if (c == 0.0 || r == 0.0) continue;
      // Finite entries can still sum to inf; the scaling loops below would
      // then never end.
      if (!std::isfinite(c) || !std::isfinite(r))
        throw std::domain_error("Balance: the row and column sums of the model overflow");
      double f = 1.0;
      double cc = c, rr = r;
      while (cc < rr / 2.0) {
        cc *= 2.0;
        rr /= 2.0;
        f *= 2.0;
      }
      while (cc >= rr * 2.0) {
        cc /= 2.0;
        rr *= 2.0;
        f /= 2.0;
      }
      if (f != 1.0 && (cc + rr) < 0.95 * (c + r)) {
        // x_i = f x~_i: column i times f, row i divided by f.
        A.col(i) *= f;
        A.row(i) /= f;
        C.col(i) *= f;
        B.row(i) /= f;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return StateSpace(A, B, C, sys.D, sys.Ts);
}

double ControllabilityMeasure(const StateSpace& sys, Complex lambda) {
  const auto n = sys.order();
  Eigen::MatrixXcd M(n, n + sys.inputs());
  M << lambda * Eigen::MatrixXcd::Identity(n, n) - sys.A.cast<Complex>(), sys.B.cast<Complex>();
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
  MatrixXd AB(n, n + sys.inputs());
  AB << sys.A, sys.B;
  return svd.singularValues()(n - 1) / (1.0 + AB.norm());
}

double ObservabilityMeasure(const StateSpace& sys, Complex lambda) {
  StateSpace dual(sys.A.transpose(), sys.C.transpose(), sys.B.transpose(), sys.D.transpose(), sys.Ts);
  return ControllabilityMeasure(dual, lambda);
}

Roots UncontrollableModes(const StateSpace& sys, double margin) {
  Roots out;
  for (const auto& p : Poles(sys))
    if (std::abs(p) >= 1.0 - margin && ControllabilityMeasure(sys, p) <= kPbhRelTol) out.push_back(p);
  return out;
}

Roots UnobservableModes(const StateSpace& sys, double margin) {
  Roots out;
  for (const auto& p : Poles(sys))
    if (std::abs(p) >= 1.0 - margin && ObservabilityMeasure(sys, p) <= kPbhRelTol) out.push_back(p);
  return out;
}

}  // namespace hinfdob::lft
