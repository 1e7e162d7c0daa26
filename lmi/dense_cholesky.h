// Internal: LAPACK's blocked Cholesky factorization (OpenBLAS's dpotrf: 2x
// Eigen's LLT at m ~ 1000, docs/benchmarks.md) for the solver's dense,
// symmetric positive definite Newton matrices.
#pragma once

#include <Eigen/Dense>

namespace hinfdob::lmi::internal {

/// A = L L^T in place (lower triangle; the strict upper triangle is left as
/// it was). Returns false when A is not numerically positive definite.
bool CholeskyInPlace(Eigen::MatrixXd& A);

/// Solves L L^T y = v with the factor of CholeskyInPlace.
Eigen::VectorXd CholeskySolve(const Eigen::MatrixXd& L, const Eigen::VectorXd& v);

}  // namespace hinfdob::lmi::internal
