#include "lmi/barrier_oracle.h"

#include <cmath>

namespace hinfdob::lmi::internal {

BarrierOracle::BarrierOracle(const SdpProblem& p) : p_(p), uses_(p.num_blocks()) {
  for (int i = 0; i < p.num_vars(); ++i) {
    const auto& F = p.F[i + 1];
    size_t k = 0;
    while (k < F.size()) {
      BlockUse u{i, {}};
      const int b = F[k].block;
      while (k < F.size() && F[k].block == b) u.entries.push_back(F[k++]);
      uses_[b].push_back(std::move(u));
    }
  }
  grad_ = Eigen::VectorXd::Zero(p.num_vars());
  H_ = Eigen::MatrixXd::Zero(p.num_vars(), p.num_vars());
}

bool BarrierOracle::Evaluate(const Eigen::VectorXd& x) {
  hessian_valid_ = false;
  X_ = EvaluateSlack(p_, x);
  W_.assign(p_.num_blocks(), Eigen::MatrixXd());
  phi_ = 0.0;
  for (int b = 0; b < p_.num_blocks(); ++b) {
    if (p_.IsDiagonal(b)) {
      if ((X_[b].array() <= 0.0).any()) return false;
      phi_ -= X_[b].array().log().sum();
      W_[b] = X_[b].cwiseInverse();
    } else {
      Eigen::LLT<Eigen::MatrixXd> llt(X_[b]);
      if (llt.info() != Eigen::Success) return false;
      const Eigen::VectorXd d = llt.matrixLLT().diagonal();
      if ((d.array() <= 0.0).any() || !d.allFinite()) return false;
      phi_ -= 2.0 * d.array().log().sum();
      W_[b] = llt.solve(Eigen::MatrixXd::Identity(X_[b].rows(), X_[b].rows()));
    }
  }
  if (!std::isfinite(phi_)) return false;
  grad_.setZero();
  for (int b = 0; b < p_.num_blocks(); ++b) {
    const Eigen::MatrixXd& W = W_[b];
    for (const auto& u : uses_[b]) {
      double s = 0.0;
      for (const auto& t : u.entries) {
        if (p_.IsDiagonal(b))
          s += t.value * W(t.row, 0);
        else
          s += (t.row == t.col ? 1.0 : 2.0) * t.value * W(t.row, t.col);
      }
      grad_[u.var] -= s;
    }
  }
  return true;
}

const Eigen::MatrixXd& BarrierOracle::Hessian() {
  if (hessian_valid_) return H_;
  H_.setZero();
  for (int b = 0; b < p_.num_blocks(); ++b) {
    const auto& uses = uses_[b];
    const Eigen::MatrixXd& W = W_[b];
    const int n = p_.BlockDim(b);
    if (p_.IsDiagonal(b)) {
      // H_ij += sum_k F_ik F_jk / X_k^2
      Eigen::VectorXd w2 = W.col(0).cwiseAbs2();
      Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
      for (size_t a = 0; a < uses.size(); ++a) {
        for (const auto& t : uses[a].entries) u[t.row] = t.value * w2[t.row];
        for (size_t c = a; c < uses.size(); ++c) {
          double s = 0.0;
          for (const auto& t : uses[c].entries) s += t.value * u[t.row];
          H_(uses[a].var, uses[c].var) += s;
        }
        for (const auto& t : uses[a].entries) u[t.row] = 0.0;
      }
      continue;
    }
    Eigen::MatrixXd G(n, n), Fd(n, n);
    for (size_t a = 0; a < uses.size(); ++a) {
      const auto& ea = uses[a].entries;
      // G = W F_a W: as a sum of rank-one terms when F_a is sparse, else dense products.
      if (2 * ea.size() < static_cast<size_t>(n)) {
        G.setZero();
        for (const auto& t : ea) {
          if (t.row == t.col) {
            G.noalias() += t.value * W.col(t.row) * W.row(t.row);
          } else {
            G.noalias() += t.value * (W.col(t.row) * W.row(t.col) + W.col(t.col) * W.row(t.row));
          }
        }
      } else {
        Fd.setZero();
        for (const auto& t : ea) {
          Fd(t.row, t.col) = t.value;
          Fd(t.col, t.row) = t.value;
        }
        G.noalias() = W * Fd * W;
      }
      for (size_t c = a; c < uses.size(); ++c) {
        double s = 0.0;
        for (const auto& t : uses[c].entries) s += (t.row == t.col ? 1.0 : 2.0) * t.value * G(t.row, t.col);
        H_(uses[a].var, uses[c].var) += s;
      }
    }
  }
  // The loops filled H(var_a, var_c) for a <= c in block order; vars are increasing
  // within a block's use list, so that is the upper triangle. Mirror it.
  H_.triangularView<Eigen::StrictlyLower>() = H_.transpose().triangularView<Eigen::StrictlyLower>();
  hessian_valid_ = true;
  return H_;
}

}  // namespace hinfdob::lmi::internal
