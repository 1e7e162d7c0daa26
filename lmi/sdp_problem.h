// Semidefinite programs in SDPA's convention:
//
//   minimize  c^T x   subject to   X(x) = sum_i x_i F_i - F_0  is positive semidefinite,
//
// with X block diagonal: dense symmetric blocks and diagonal blocks. The dual is
//   maximize  F_0 . Y   subject to   F_i . Y = c_i,  Y PSD.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace hinfdob::lmi {

/// One nonzero of a constraint matrix (upper triangle, r <= c, 0-based in its block).
struct SdpEntry {
  int block = 0;
  int row = 0;
  int col = 0;
  double value = 0.0;
};

struct SdpProblem {
  /// Block sizes in SDPA style: n > 0 a dense symmetric n x n block, n < 0 a
  /// diagonal block of size |n|.
  std::vector<int> block_sizes;
  Eigen::VectorXd c;  ///< m objective coefficients
  /// F[0] = F_0, F[i] for i = 1..m: sparse upper-triangle entries, sorted by
  /// (block, row, col), no duplicates; diagonal blocks only have row == col.
  std::vector<std::vector<SdpEntry>> F;

  int num_vars() const { return static_cast<int>(c.size()); }
  int num_blocks() const { return static_cast<int>(block_sizes.size()); }
  int BlockDim(int b) const { return block_sizes[b] > 0 ? block_sizes[b] : -block_sizes[b]; }
  bool IsDiagonal(int b) const { return block_sizes[b] < 0; }
  /// Sum of block dimensions (the "n" of the barrier's n*mu gap).
  int TotalDim() const;

  /// Sorts and merges entries; throws std::invalid_argument for an entry out of
  /// its block, an off-diagonal entry of a diagonal block, a non-finite value or
  /// F.size() != m + 1.
  void Validate();
};

/// Block-diagonal symmetric matrix in the layout of a problem (dense blocks as
/// n x n matrices, diagonal blocks as n x 1 vectors).
using BlockMatrix = std::vector<Eigen::MatrixXd>;

/// X(x) = sum_i x_i F_i - F_0, block by block.
BlockMatrix EvaluateSlack(const SdpProblem& p, const Eigen::VectorXd& x);
/// (F_i . Y)_i for i = 1..m (the dual's linear map).
Eigen::VectorXd ApplyAdjoint(const SdpProblem& p, const BlockMatrix& Y);
/// F_i . Y for one i (0 gives F_0 . Y).
double InnerWithF(const SdpProblem& p, int i, const BlockMatrix& Y);
/// Smallest eigenvalue over all blocks.
double MinEigenvalue(const SdpProblem& p, const BlockMatrix& Y);
/// A . B over blocks.
double Inner(const SdpProblem& p, const BlockMatrix& A, const BlockMatrix& B);
/// Max |entry| of F_0 and its Frobenius norm, for the DIMACS normalizations.
double MaxAbsF0(const SdpProblem& p);

/// The six DIMACS error measures of (x, X, Y) for this convention, with C = -F_0,
/// A_i = F_i, b = c (Mittelmann's definitions, as CSDP reports them):
///  [0] ||(F_i.Y - c_i)|| / (1 + ||c||_inf)        dual-side linear residual
///  [1] max(0, -lambda_min(Y)) / (1 + ||c||_inf)
///  [2] ||X - (sum x_i F_i - F_0)||_F / (1 + max|F_0|)
///  [3] max(0, -lambda_min(X)) / (1 + max|F_0|)
///  [4] (c^T x - F_0.Y) / (1 + |c^T x| + |F_0.Y|)   relative gap
///  [5] X.Y / (1 + |c^T x| + |F_0.Y|)
std::vector<double> DimacsErrors(const SdpProblem& p, const Eigen::VectorXd& x, const BlockMatrix& X,
                                 const BlockMatrix& Y);

}  // namespace hinfdob::lmi
