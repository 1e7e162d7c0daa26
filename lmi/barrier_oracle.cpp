#include "lmi/barrier_oracle.h"

#include <algorithm>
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
  // A block's structure is used only if it covers every variable that has
  // entries in the block (otherwise the generic path, which is always right).
  structured_ = CompleteStructure(p);
  entry_maps_.assign(p.num_blocks(), {});
  for (int b = 0; b < p.num_blocks(); ++b)
    if (structured_[b])
      for (const auto& t : p.structure[b].terms) entry_maps_[b].push_back(KronEntryMap(t));
}

// H_ij += tr(W F_i W F_j) for the scalars of block b, upper triangle only, from
//   tr(W L_t E_ab R_t W L_s E_cd R_s) = (R_t W L_s)_bc (R_s W L_t)_da
// for every pair of terms (t, s) whose variables are ordered (offset_t <= offset_s),
// and G_s = W M_s W for the scalar parts. For the observer LMI at order 44
// (m = 1081, N = 91) this is ~9 n^4 = 3e7 multiply-adds against ~2e9 for the
// generic rank-one path below.
void BarrierOracle::AddStructuredHessian(int b, const Eigen::MatrixXd& W, Eigen::MatrixXd& H) const {
  const BlockStructure& bs = p_.structure[b];
  const int nt = static_cast<int>(bs.terms.size());
  const std::vector<std::vector<int>>& maps = entry_maps_[b];
  std::vector<Eigen::MatrixXd> WL(nt);
  for (int t = 0; t < nt; ++t) WL[t].noalias() = W * bs.terms[t].L;
  // Distinct variables of the terms, in offset order.
  std::vector<int> offs;
  for (const auto& t : bs.terms) offs.push_back(t.offset);
  std::sort(offs.begin(), offs.end());
  offs.erase(std::unique(offs.begin(), offs.end()), offs.end());
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (size_t iu = 0; iu < offs.size(); ++iu)
    for (size_t iv = iu; iv < offs.size(); ++iv) {
      int nu = 0, nv = 0;
      for (const auto& t : bs.terms) {
        if (t.offset == offs[iu]) nu = t.NumScalars();
        if (t.offset == offs[iv]) nv = t.NumScalars();
      }
      RowMat K = RowMat::Zero(nu, nv);
      // Pairs (t, s) of this variable pair, grouped by their entry maps (which
      // depend on the terms' transposed flags only). For each group and each
      // a, one GEMM sums the pairs' rank-one products,
      //   Y(d, bb + c ect) = sum_pairs A_p(bb, c) B_p(d, a),
      // and Y is scattered into K once (not once per pair: at order 44 the
      // bounded-real block has 9 pairs of P terms, n^4 = 3e6 entries each).
      for (int tt = 0; tt < 2; ++tt)
        for (int st = 0; st < 2; ++st) {
          std::vector<std::pair<int, int>> pairs;
          for (int t = 0; t < nt; ++t) {
            if (bs.terms[t].offset != offs[iu] || bs.terms[t].transposed != (tt == 1)) continue;
            for (int u = 0; u < nt; ++u)
              if (bs.terms[u].offset == offs[iv] && bs.terms[u].transposed == (st == 1)) pairs.emplace_back(t, u);
          }
          if (pairs.empty()) continue;
          const KronTerm& T0 = bs.terms[pairs[0].first];
          const KronTerm& S0 = bs.terms[pairs[0].second];
          const int ert = static_cast<int>(T0.L.cols()), ect = static_cast<int>(T0.R.rows());
          const int ers = static_cast<int>(S0.L.cols()), ecs = static_cast<int>(S0.R.rows());
          const std::vector<int>& mt = maps[pairs[0].first];
          const std::vector<int>& ms = maps[pairs[0].second];
          const int np = static_cast<int>(pairs.size());
          Eigen::MatrixXd At(np, ect * ers);  // row p: vec(A_p), A_p = R_t W L_s (ect x ers)
          std::vector<Eigen::MatrixXd> Bp(np);  // B_p = R_s W L_t (ecs x ert)
          for (int q = 0; q < np; ++q) {
            const KronTerm& T = bs.terms[pairs[q].first];
            const KronTerm& S = bs.terms[pairs[q].second];
            const Eigen::MatrixXd A = T.R * WL[pairs[q].second];
            At.row(q) = Eigen::Map<const Eigen::RowVectorXd>(A.data(), A.size());
            Bp[q].noalias() = S.R * WL[pairs[q].first];
          }
          Eigen::MatrixXd Bt(ecs, np), Y(ecs, ect * ers);
          for (int a = 0; a < ert; ++a) {
            for (int q = 0; q < np; ++q) Bt.col(q) = Bp[q].col(a);
            Y.noalias() = Bt * At;
            for (int c = 0; c < ers; ++c) {
              const int* mrow = &ms[static_cast<size_t>(c) * ecs];
              for (int bb = 0; bb < ect; ++bb) {
                double* row = K.row(mt[static_cast<size_t>(a) * ect + bb]).data();
                const double* y = Y.col(bb + c * ect).data();
                for (int d = 0; d < ecs; ++d) row[mrow[d]] += y[d];
              }
            }
          }
        }
      if (iu == iv) {
        for (int i = 0; i < nu; ++i)
          for (int j = i; j < nv; ++j) H(offs[iu] + i, offs[iv] + j) += K(i, j);
      } else {
        H.block(offs[iu], offs[iv], nu, nv) += K;
      }
    }
  // Scalar parts: G_s = W M_s W; H(s, term scalars) and H(s, s').
  auto add_upper = [&](int i, int j, double v) { H(std::min(i, j), std::max(i, j)) += v; };
  for (size_t q = 0; q < bs.scalars.size(); ++q) {
    const KronScalar& sc = bs.scalars[q];
    const Eigen::MatrixXd G = W * sc.M * W;
    for (int t = 0; t < nt; ++t) {
      const KronTerm& T = bs.terms[t];
      const Eigen::MatrixXd C = T.R * G * T.L;  // ec x er: tr(G L E_ac R) = C(c, a)
      const int er = static_cast<int>(T.L.cols()), ec = static_cast<int>(T.R.rows());
      for (int a = 0; a < er; ++a)
        for (int c = 0; c < ec; ++c) add_upper(sc.var, T.offset + maps[t][static_cast<size_t>(a) * ec + c], C(c, a));
    }
    for (size_t r = q; r < bs.scalars.size(); ++r)
      add_upper(sc.var, bs.scalars[r].var, (G.array() * bs.scalars[r].M.transpose().array()).sum());
  }
}

bool BarrierOracle::Evaluate(const Eigen::VectorXd& x) {
  // Ipopt evaluates the Hessian at the iterate the intermediate callback has
  // just tested (the Newton decrement needs it too): keep it for the same x.
  if (have_point_ && x.size() == x_.size() && x == x_) return point_ok_;
  have_point_ = true;
  x_ = x;
  point_ok_ = EvaluateAt(x);
  return point_ok_;
}

bool BarrierOracle::EvaluateAt(const Eigen::VectorXd& x) {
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
  Assemble(W_, false, H_);
  hessian_valid_ = true;
  return H_;
}

void BarrierOracle::ScaledHessian(const BlockMatrix& V, Eigen::MatrixXd* H) const {
  if (H->rows() != p_.num_vars() || H->cols() != p_.num_vars()) H->resize(p_.num_vars(), p_.num_vars());
  Assemble(V, true, *H);
}

void BarrierOracle::Assemble(const BlockMatrix& Wb, bool entrywise, Eigen::MatrixXd& H) const {
  H.setZero();
  for (int b = 0; b < p_.num_blocks(); ++b) {
    if (structured_[b]) {
      AddStructuredHessian(b, Wb[b], H);
      continue;
    }
    const auto& uses = uses_[b];
    const Eigen::MatrixXd& W = Wb[b];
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
          H(uses[a].var, uses[c].var) += s;
        }
        for (const auto& t : uses[a].entries) u[t.row] = 0.0;
      }
      continue;
    }
    Eigen::MatrixXd G(n, n), Fd(n, n);
    // later[a]: entries of F_c in this block over c >= a (what row a of H reads).
    std::vector<double> later(uses.size() + 1, 0.0);
    for (size_t a = uses.size(); a-- > 0;) later[a] = later[a + 1] + static_cast<double>(uses[a].entries.size());
    for (size_t a = 0; a < uses.size(); ++a) {
      const auto& ea = uses[a].entries;
      // Row a of H reads G = W F_a W only at the entries of the later F_c. When
      // allowed (entrywise) and those are fewer than G's n^2 entries (SDPA files
      // with sparse F_i: theta, arch, mcp), each is summed directly over F_a's
      // entries,
      //   G_pq = sum_rs v_rs (W_pr W_sq + W_ps W_rq)   (once for r = s),
      // at nnz_a * later[a] operations instead of nnz_a * 2 n^2.
      if (entrywise && later[a] < 0.5 * static_cast<double>(n) * n) {
        auto g = [&](int p, int q) {
          double v = 0.0;
          for (const auto& t : ea) {
            if (t.row == t.col)
              v += t.value * W(p, t.row) * W(t.row, q);
            else
              v += t.value * (W(p, t.row) * W(t.col, q) + W(p, t.col) * W(t.row, q));
          }
          return v;
        };
        for (size_t c = a; c < uses.size(); ++c) {
          double s = 0.0;
          for (const auto& t : uses[c].entries) s += (t.row == t.col ? 1.0 : 2.0) * t.value * g(t.row, t.col);
          H(uses[a].var, uses[c].var) += s;
        }
        continue;
      }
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
        H(uses[a].var, uses[c].var) += s;
      }
    }
  }
  // The loops filled H(var_a, var_c) for a <= c in block order; vars are increasing
  // within a block's use list, so that is the upper triangle. Mirror it.
  H.triangularView<Eigen::StrictlyLower>() = H.transpose().triangularView<Eigen::StrictlyLower>();
}

}  // namespace hinfdob::lmi::internal
