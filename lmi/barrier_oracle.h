// Internal: value, gradient and Hessian of the SDP log-det barrier.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "lmi/sdp_problem.h"

namespace hinfdob::lmi::internal {

/// For X(x) = sum x_i F_i - F_0 positive definite:
///   phi(x)   = -log det X(x)
///   grad_i   = -tr(W F_i),               W = X^-1
///   hess_ij  =  tr(W F_i W F_j)
/// Structure (which constraints touch which block) is precomputed once.
class BarrierOracle {
 public:
  explicit BarrierOracle(const SdpProblem& p);

  /// Factorizes X(x); false if some block is not positive definite.
  bool Evaluate(const Eigen::VectorXd& x);
  double phi() const { return phi_; }
  /// -tr(W F_i), i = 0..m-1 (for the current x).
  const Eigen::VectorXd& grad() const { return grad_; }
  /// Dense symmetric Hessian (computed on demand, cached for the current x).
  const Eigen::MatrixXd& Hessian();
  /// M_ij = tr(V F_i V F_j) for any symmetric block matrix V (diagonal blocks as
  /// vectors), by the same assembly as the Hessian (which is V = W): the Schur
  /// complement of a primal-dual Newton system with scaling matrix V.
  void ScaledHessian(const BlockMatrix& V, Eigen::MatrixXd* M) const;
  /// W = X^-1 blocks (diagonal blocks as vectors).
  const BlockMatrix& W() const { return W_; }
  const BlockMatrix& X() const { return X_; }
  const SdpProblem& problem() const { return p_; }
  /// Whether block b's Hessian comes from its Kronecker structure.
  bool structured(int b) const { return structured_[b]; }

 private:
  struct BlockUse {
    int var;                      // constraint index 0..m-1
    std::vector<SdpEntry> entries;  // F_{var+1} restricted to this block
  };
  bool EvaluateAt(const Eigen::VectorXd& x);
  Eigen::VectorXd x_;  // the point of X_, W_, grad_ (and H_ when hessian_valid_)
  bool have_point_ = false, point_ok_ = false;
  // A block's Hessian part from its Kronecker structure (SdpProblem::structure).
  void AddStructuredHessian(int b, const Eigen::MatrixXd& W, Eigen::MatrixXd& H) const;
  // H_ij = tr(W F_i W F_j) over all blocks. entrywise: generic sparse blocks may
  // sum G = W F_a W only where it is read (fewer operations, other rounding).
  // The barrier path's Hessian does not: on SDPLIB's hinf1 (cond(H) ~ 1e20) the
  // other rounding leaves its last stages inaccurate (docs/benchmarks.md).
  void Assemble(const BlockMatrix& W, bool entrywise, Eigen::MatrixXd& H) const;
  const SdpProblem& p_;
  std::vector<std::vector<BlockUse>> uses_;  // per block
  std::vector<bool> structured_;             // per block: use p_.structure[b]
  std::vector<std::vector<std::vector<int>>> entry_maps_;  // per structured block, per term: KronEntryMap
  BlockMatrix X_, W_;
  double phi_ = 0.0;
  Eigen::VectorXd grad_;
  Eigen::MatrixXd H_;
  bool hessian_valid_ = false;
};

}  // namespace hinfdob::lmi::internal
