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

/// Optional Kronecker structure of one dense block, filled by LmiProblem::ToSdp:
/// the block's part of sum_i x_i F_i equals
///   sum_t L_t E_t R_t  +  sum_s x_s M_s,
/// where E_t is the matrix variable of term t (scalars x[offset..]) or its
/// transpose, placed between full-size L_t (N x er) and R_t (ec x N). The
/// barrier Hessian then needs, per pair of terms, only the products R_t W L_s:
/// tr(W L_t E_ab R_t W L_s E_cd R_s) = (R_t W L_s)_bc (R_s W L_t)_da, i.e.
/// O(n^4) per pair instead of O(m nnz N^2) for generic sparse F_i (notes in
/// barrier_oracle.cpp). It changes no result, only how fast H is assembled.
/// Index of scalar (p, q), p <= q, of a symmetric n x n matrix variable (upper
/// triangle, row-major): the layout LmiProblem gives symmetric variables.
inline int SymIndex(int n, int p, int q) { return p * n - p * (p - 1) / 2 + (q - p); }

struct KronTerm {
  int offset = 0;  ///< first scalar of the variable
  int rows = 0, cols = 0;
  bool symmetric = false;
  bool transposed = false;  ///< E_t = V^T (never set for symmetric V)
  Eigen::MatrixXd L, R;     ///< N x er and ec x N (er x ec = the shape of E_t)
  int NumScalars() const { return symmetric ? rows * (rows + 1) / 2 : rows * cols; }
};
struct KronScalar {
  int var = 0;       ///< scalar index
  Eigen::MatrixXd M; ///< N x N
};
struct BlockStructure {
  std::vector<KronTerm> terms;
  std::vector<KronScalar> scalars;
  bool empty() const { return terms.empty() && scalars.empty(); }
};

struct SdpProblem {
  /// Block sizes in SDPA style: n > 0 a dense symmetric n x n block, n < 0 a
  /// diagonal block of size |n|.
  std::vector<int> block_sizes;
  Eigen::VectorXd c;  ///< m objective coefficients
  /// F[0] = F_0, F[i] for i = 1..m: sparse upper-triangle entries, sorted by
  /// (block, row, col), no duplicates; diagonal blocks only have row == col.
  std::vector<std::vector<SdpEntry>> F;
  /// Empty, or one entry per block (an empty entry: no structure known, the
  /// generic sparse path is used). Must describe the same F_i as the entries.
  std::vector<BlockStructure> structure;

  int num_vars() const { return static_cast<int>(c.size()); }
  int num_blocks() const { return static_cast<int>(block_sizes.size()); }
  int BlockDim(int b) const { return block_sizes[b] > 0 ? block_sizes[b] : -block_sizes[b]; }
  bool IsDiagonal(int b) const { return block_sizes[b] < 0; }
  /// Entries of block b's svec: n (n + 1) / 2 for a dense block, n for a diagonal one.
  long long SvecDim(int b) const {
    const long long n = BlockDim(b);
    return IsDiagonal(b) ? n : n * (n + 1) / 2;
  }
  /// Sum of block dimensions (the "n" of the barrier's n*mu gap).
  int TotalDim() const;

  /// Sorts and merges entries; throws std::invalid_argument for an entry out of
  /// its block, an off-diagonal entry of a diagonal block, a non-finite value or
  /// F.size() != m + 1.
  void Validate();
};

/// Per block: whether p.structure[b] describes the block completely (a dense
/// block whose every variable with entries there is one of its terms' or
/// scalars'): only then may an assembly read the structure instead of the F_i.
std::vector<bool> CompleteStructure(const SdpProblem& p);
/// The scalar (relative to t.offset) of each entry (a, c) of term t's E, at
/// a * ec + c (ec = t.R.rows()): (a, c) of V, or (c, a) when E = V^T; a
/// symmetric V's (min, max) in SymIndex's layout.
std::vector<int> KronEntryMap(const KronTerm& t);

/// Block-diagonal symmetric matrix in the layout of a problem (dense blocks as
/// n x n matrices, diagonal blocks as n x 1 vectors).
using BlockMatrix = std::vector<Eigen::MatrixXd>;

/// X(x) = sum_i x_i F_i - F_0, block by block.
BlockMatrix EvaluateSlack(const SdpProblem& p, const Eigen::VectorXd& x);
/// sum_i v_i F_i, without F_0 (a direction's change of X), block by block.
BlockMatrix LinearPart(const SdpProblem& p, const Eigen::VectorXd& v);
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
