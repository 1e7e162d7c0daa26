// Internal: the Newton system of the primal-dual phase (lmi/primal_dual.h):
// the Nesterov-Todd scaling of each block, the step to the cone's boundary,
// and the system in its two forms, the Schur complement's normal equations
// (SchurSolver) and their least-squares form in the scaled space
// (ScaledLeastSquares), for the iterates where M has run out of digits.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Dense>

#include "lmi/sdp_problem.h"

namespace hinfdob::lmi::internal {

/// The Nesterov-Todd scaling of one block: X = G^-T D G^-1, Z = G D G^T with D
/// diagonal, so that G^T X G = G^-1 Z G^-T = D and V = G G^T satisfies V X V = Z.
/// Diagonal blocks: G = (Z/X)^(1/4) and D = sqrt(X Z) elementwise.
struct NtBlock {
  bool diagonal = false;
  Eigen::MatrixXd G;  ///< dense: n x n; diagonal: n x 1
  Eigen::VectorXd d;
  Eigen::MatrixXd V;  ///< G G^T (diagonal: G^2)
};

/// The scaling of (X, Z); false when either is not numerically positive definite.
bool Scale(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z, bool diagonal, NtBlock* out);
/// G^T A G (the scaled primal direction).
Eigen::MatrixXd ScaledPrimal(const NtBlock& s, const Eigen::MatrixXd& A);
/// G E G^T (back from the scaled dual space).
Eigen::MatrixXd Unscaled(const NtBlock& s, const Eigen::MatrixXd& E);
/// min(cap, the largest alpha with D + alpha A positive semidefinite), with
/// cap = infinity allowed.
double MaxStepUpTo(const NtBlock& s, const Eigen::MatrixXd& A, double cap);

/// The Schur complement M (M_ij = tr(V F_i V F_j)), Jacobi-scaled and factored
/// once per iteration (LAPACK's blocked Cholesky, shifted where M is singular),
/// with two steps of iterative refinement per solve.
class SchurSolver {
 public:
  /// M must outlive the solves.
  bool Factor(const Eigen::MatrixXd& M);
  Eigen::VectorXd Solve(const Eigen::VectorXd& v) const;

 private:
  const Eigen::MatrixXd* M_ = nullptr;
  Eigen::VectorXd d_;
  Eigen::MatrixXd Ms_;  // the scaled M, kept between iterations (no 8 MB allocation each)
  Eigen::MatrixXd L_;   // its Cholesky factor in the lower triangle
  bool ok_ = false;
};

/// The Newton system as a least-squares problem in the scaled space. With
/// svec the isometry of symmetric matrices onto vectors (off-diagonal entries
/// times sqrt 2) and B = [svec(G^T F_i G)]_i the scaled constraint matrix
/// (M = B^T B), the system
///   tX = B dx + svec(G^T R G),  tZ = T - tX,  B^T tZ = r_d
/// (T the scaled complementarity target, R the primal residual) is solved with
/// a QR factorization B = Q R instead of a Cholesky factor of M:
///   R^T y = r_d,  R dx = Q^T T' - y,  tZ = T' - Q (Q^T T' - y),  T' = T - svec(G^T R G),
/// so that B^T tZ = R^T y = r_d holds to the rounding of Q whatever cond(M), and
/// dx carries the error of cond(B) = sqrt(cond(M)), not of cond(M).
class ScaledLeastSquares {
 public:
  explicit ScaledLeastSquares(const SdpProblem& p);
  /// Rows of B: the dimension of the block-diagonal symmetric matrices.
  int Rows() const { return off_.back(); }
  /// B for the scaling nt and its QR factorization; false when B is rank
  /// deficient (a relative diagonal of R below the rank floor) or not finite.
  bool Factor(const std::vector<NtBlock>& nt);
  /// dx and svec(tZ) of the system above for T' (svec) and residual r.
  void Solve(const Eigen::VectorXd& T, const Eigen::VectorXd& r, Eigen::VectorXd* dx, Eigen::VectorXd* tz) const;
  /// svec of the smallest scaled W with B^T svec(W) = r: Q R^-T r.
  Eigen::VectorXd MinimalDual(const Eigen::VectorXd& r) const;
  /// Block by block (dense blocks symmetrized; diagonal blocks as n x 1).
  Eigen::VectorXd Svec(const std::vector<Eigen::MatrixXd>& A) const;
  std::vector<Eigen::MatrixXd> Unsvec(const Eigen::VectorXd& v) const;
  /// Whether block b's columns of B come from its Kronecker structure.
  bool structured(int b) const { return structured_[b]; }

 private:
  struct Use {
    int var;
    std::vector<SdpEntry> entries;
  };
  // A variable's part of a block with complete Kronecker structure
  // (CompleteStructure): F_i = sum over (t, a, c) of L_t e_a e_c^T R_t, plus
  // the scalar parts M_s it owns.
  struct KronUse {
    int var;
    std::vector<std::array<int, 3>> entries;  // (term, a, c)
    std::vector<int> scalars;                 // indices into the block's structure.scalars
  };
  Eigen::VectorXd SolveR(const Eigen::VectorXd& v) const;   // R^-1 v
  Eigen::VectorXd SolveRt(const Eigen::VectorXd& v) const;  // R^-T v

  const SdpProblem& p_;
  std::vector<int> off_;               // first row of each block in svec
  std::vector<bool> structured_;        // per block: B's columns from the Kronecker terms
  std::vector<std::vector<Use>> uses_;  // per other block: the variables with entries there
  std::vector<std::vector<KronUse>> kron_uses_;  // per structured block: its variables
  Eigen::MatrixXd B_;    // B, then its QR factorization in place (QrInPlace)
  Eigen::VectorXd tau_;  // the reflectors' scalars
};

}  // namespace hinfdob::lmi::internal
