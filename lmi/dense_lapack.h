// Internal: LAPACK's dense kernels (OpenBLAS) for the solver's small and
// medium dense matrices, where they beat Eigen's (docs/benchmarks.md): the
// blocked Cholesky of the Newton matrices (2x Eigen's LLT at m ~ 1000) and the
// smallest eigenvalue of a step-length test (dsyevr for one eigenvalue:
// 1.4-2.4x Eigen's full tridiagonal QR), and the Householder QR of the
// primal-dual phase's least-squares system.
#pragma once

#include <Eigen/Dense>

namespace hinfdob::lmi::internal {

/// A = L L^T in place (lower triangle; the strict upper triangle is left as
/// it was). Returns false when A is not numerically positive definite.
bool CholeskyInPlace(Eigen::MatrixXd& A);

/// Solves L L^T y = v with the factor of CholeskyInPlace.
Eigen::VectorXd CholeskySolve(const Eigen::MatrixXd& L, const Eigen::VectorXd& v);

/// A = Q R in place (LAPACK's blocked Householder QR, dgeqrf: 2-3x Eigen's on
/// the primal-dual phase's scaled constraint matrices): R in the upper
/// triangle, Q as reflectors below it and in tau. False on a LAPACK error.
bool QrInPlace(Eigen::MatrixXd& A, Eigen::VectorXd& tau);

/// v <- Q^T v (transpose) or Q v, with Q from QrInPlace (dormqr).
void ApplyQ(const Eigen::MatrixXd& QR, const Eigen::VectorXd& tau, bool transpose, Eigen::VectorXd& v);

/// The smallest eigenvalue of the symmetric S (its lower triangle is read).
/// NaN when LAPACK reports a failure.
double SmallestEigenvalue(const Eigen::MatrixXd& S);

}  // namespace hinfdob::lmi::internal
