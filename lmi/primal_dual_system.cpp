#include "lmi/primal_dual_system.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lmi/dense_lapack.h"

namespace hinfdob::lmi::internal {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The Schur complement's Jacobi-scaled matrix (unit diagonal) gets this shift,
// raised by 100x up to kMaxShift, when its Cholesky factorization fails
// (linearly dependent F_i, as in SDPLIB's qap problems, make M singular near
// the optimum). Iterative refinement against the unshifted M removes most of
// the shift's effect on the step.
constexpr double kFirstShift = 1e-14;
// Diagonal entries of M below this times its largest are rounding (see SchurSolver::Factor).
constexpr double kDiagonalFloor = 1e-16;
constexpr double kMaxShift = 1e-6;
// Below this relative diagonal of R the scaled constraint matrix counts as
// rank deficient (linearly dependent F_i): the phase keeps the shifted normal
// equations, which handle that case.
constexpr double kRankFloor = 1e-15;

// svec of a dense symmetric block (symmetrized) into seg.
template <typename Seg>
void SvecInto(const MatrixXd& A, Seg&& seg) {
  const int d = static_cast<int>(A.rows());
  int k = 0;
  for (int j = 0; j < d; ++j) {
    seg[k++] = A(j, j);
    for (int i = j + 1; i < d; ++i) seg[k++] = M_SQRT2 * 0.5 * (A(i, j) + A(j, i));
  }
}

}  // namespace

bool Scale(const MatrixXd& X, const MatrixXd& Z, bool diagonal, NtBlock* out) {
  out->diagonal = diagonal;
  if (diagonal) {
    if ((X.array() <= 0).any() || (Z.array() <= 0).any()) return false;
    out->V = (Z.array() / X.array()).sqrt().matrix();
    out->G = out->V.array().sqrt().matrix();
    out->d = (X.array() * Z.array()).sqrt().matrix();
    return out->d.allFinite() && out->V.allFinite();
  }
  Eigen::LLT<MatrixXd> lx(X), lz(Z);
  if (lx.info() != Eigen::Success || lz.info() != Eigen::Success) return false;
  const MatrixXd Lz = lz.matrixL();
  const MatrixXd K = Lz.transpose() * lx.matrixL();  // = U D W^T
  // U and D from the eigenvectors of K K^T = U D^2 U^T, a symmetric
  // eigenproblem cheaper than K's SVD. D^2 carries an absolute error of
  // eps |K|^2, so the smallest d lose digits; near the optimum, where they do,
  // the least-squares system keeps the dual equation (docs/benchmarks.md
  // compares the phase's ends with the SVD's).
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(K * K.transpose());
  if (es.info() != Eigen::Success || !(es.eigenvalues().minCoeff() > 0)) return false;
  out->d = es.eigenvalues().cwiseSqrt();
  if (!out->d.allFinite()) return false;
  out->G = Lz * es.eigenvectors() * out->d.cwiseInverse().cwiseSqrt().asDiagonal();
  out->V = out->G * out->G.transpose();
  return out->G.allFinite();
}

MatrixXd ScaledPrimal(const NtBlock& s, const MatrixXd& A) {
  if (s.diagonal) return s.V.cwiseProduct(A);
  return s.G.transpose() * A * s.G;
}
MatrixXd Unscaled(const NtBlock& s, const MatrixXd& E) {
  if (s.diagonal) return s.V.cwiseProduct(E);
  MatrixXd u = s.G * E * s.G.transpose();
  return 0.5 * (u + u.transpose());
}

// Dense blocks: on Ts = D^-1/2 A D^-1/2 (symmetrized),
// where the step reaches cap a Cholesky factor of I + cap Ts settles it (a
// quarter of the flops of the tridiagonalization an eigenvalue needs; near
// the optimum most steps do), else the step is -1 / lambda_min(Ts).
double MaxStepUpTo(const NtBlock& s, const MatrixXd& A, double cap) {
  double lmin;
  if (s.diagonal) {
    lmin = (A.array() / s.d.array()).minCoeff();
  } else {
    const VectorXd r = s.d.cwiseInverse().cwiseSqrt();
    const MatrixXd T = r.asDiagonal() * A * r.asDiagonal();
    const MatrixXd Ts = 0.5 * (T + T.transpose());
    if (std::isfinite(cap) && cap > 0) {
      MatrixXd I_cap = cap * Ts;
      I_cap.diagonal().array() += 1.0;
      if (Eigen::LLT<MatrixXd>(I_cap).info() == Eigen::Success) return cap;
    }
    lmin = SmallestEigenvalue(Ts);
    if (!std::isfinite(lmin))
      lmin = Eigen::SelfAdjointEigenSolver<MatrixXd>(Ts, Eigen::EigenvaluesOnly).eigenvalues()(0);
  }
  return std::min(cap, lmin < 0 ? -1.0 / lmin : std::numeric_limits<double>::infinity());
}

bool SchurSolver::Factor(const MatrixXd& M) {
  M_ = &M;
  // A variable that M hardly sees (M_ii at rounding level, even negative:
  // the exact M_ii = tr(F_i V F_i V) is positive) is scaled from the floor
  // and gets a unit diagonal after scaling, like every other variable.
  const double floor = kDiagonalFloor * std::max(M.diagonal().maxCoeff(), 1e-300);
  d_ = M.diagonal().cwiseMax(floor).cwiseSqrt().cwiseInverse();
  Ms_.noalias() = d_.asDiagonal() * M * d_.asDiagonal();
  for (Eigen::Index i = 0; i < Ms_.rows(); ++i)
    if (!(M(i, i) > floor)) Ms_(i, i) = 1.0;
  L_ = Ms_;
  ok_ = CholeskyInPlace(L_);
  for (double shift = kFirstShift; !ok_ && shift <= kMaxShift; shift *= 100.0) {
    L_ = Ms_;
    L_.diagonal().array() += shift;
    ok_ = CholeskyInPlace(L_);
  }
  return ok_;
}

VectorXd SchurSolver::Solve(const VectorXd& v) const {
  // Iterative refinement: M inherits the barrier Hessian's conditioning, 1e12
  // and more on control LMIs.
  auto once = [&](const VectorXd& r) -> VectorXd { return d_.cwiseProduct(CholeskySolve(L_, d_.cwiseProduct(r))); };
  VectorXd y = once(v);
  for (int k = 0; k < 2; ++k) y += once(v - (*M_) * y);
  return y;
}

ScaledLeastSquares::ScaledLeastSquares(const SdpProblem& p)
    : p_(p), off_(p.num_blocks() + 1, 0), uses_(p.num_blocks()) {
  for (int b = 0; b < p.num_blocks(); ++b) off_[b + 1] = off_[b] + static_cast<int>(p.SvecDim(b));
  structured_ = CompleteStructure(p);
  for (int i = 1; i <= p.num_vars(); ++i)
    for (const SdpEntry& e : p.F[i]) {
      if (structured_[e.block]) continue;
      auto& u = uses_[e.block];
      if (u.empty() || u.back().var != i - 1) u.push_back({i - 1, {}});
      u.back().entries.push_back(e);
    }
  kron_uses_.assign(p.num_blocks(), {});
  for (int b = 0; b < p.num_blocks(); ++b) {
    if (!structured_[b]) continue;
    const BlockStructure& bs = p.structure[b];
    std::vector<int> slot(p.num_vars(), -1);  // variable -> its KronUse
    auto use = [&](int var) -> KronUse& {
      if (slot[var] < 0) {
        slot[var] = static_cast<int>(kron_uses_[b].size());
        kron_uses_[b].push_back({var, {}, {}});
      }
      return kron_uses_[b][slot[var]];
    };
    for (int t = 0; t < static_cast<int>(bs.terms.size()); ++t) {
      const KronTerm& T = bs.terms[t];
      const std::vector<int> map = KronEntryMap(T);
      const int er = static_cast<int>(T.L.cols()), ec = static_cast<int>(T.R.rows());
      for (int a = 0; a < er; ++a)
        for (int c = 0; c < ec; ++c) use(T.offset + map[static_cast<size_t>(a) * ec + c]).entries.push_back({t, a, c});
    }
    for (int q = 0; q < static_cast<int>(bs.scalars.size()); ++q) use(bs.scalars[q].var).scalars.push_back(q);
  }
}

bool ScaledLeastSquares::Factor(const std::vector<NtBlock>& nt) {
  const int m = p_.num_vars();
  B_.setZero(Rows(), m);
  MatrixXd A, Fd;
  for (int b = 0; b < p_.num_blocks(); ++b) {
    const int n = p_.BlockDim(b);
    if (structured_[b]) {
      // G^T F_i G = sum over (t, a, c) of (G^T L_t) e_a e_c^T (R_t G): rank-one
      // products of the terms' columns, n^2 per entry of E_t (the sparse F_i
      // below cost 2 n^2 per nonzero, and the terms' F_i are dense).
      const BlockStructure& bs = p_.structure[b];
      const MatrixXd& G = nt[b].G;
      std::vector<MatrixXd> U(bs.terms.size()), W(bs.terms.size());
      for (size_t t = 0; t < bs.terms.size(); ++t) {
        U[t].noalias() = G.transpose() * bs.terms[t].L;
        W[t].noalias() = bs.terms[t].R * G;
      }
      for (const KronUse& u : kron_uses_[b]) {
        A.setZero(n, n);
        for (const auto& e : u.entries) A.noalias() += U[e[0]].col(e[1]) * W[e[0]].row(e[2]);
        for (int q : u.scalars) A.noalias() += G.transpose() * bs.scalars[q].M * G;
        SvecInto(A, B_.col(u.var).segment(off_[b], off_[b + 1] - off_[b]));
      }
      continue;
    }
    for (const Use& u : uses_[b]) {
      auto col = B_.col(u.var).segment(off_[b], off_[b + 1] - off_[b]);
      if (nt[b].diagonal) {
        for (const SdpEntry& e : u.entries) col[e.row] = nt[b].V(e.row, 0) * e.value;
        continue;
      }
      const MatrixXd& G = nt[b].G;
      if (static_cast<int>(u.entries.size()) < n) {
        // G^T F G as rank-one terms of G's rows (F sparse): 2 n^2 per entry.
        A.setZero(n, n);
        for (const SdpEntry& e : u.entries) {
          A.noalias() += e.value * G.row(e.row).transpose() * G.row(e.col);
          if (e.row != e.col) A.noalias() += e.value * G.row(e.col).transpose() * G.row(e.row);
        }
      } else {
        Fd.setZero(n, n);
        for (const SdpEntry& e : u.entries) Fd(e.row, e.col) = Fd(e.col, e.row) = e.value;
        A.noalias() = G.transpose() * Fd * G;
      }
      SvecInto(A, col);
    }
  }
  if (!B_.allFinite() || !QrInPlace(B_, tau_)) return false;
  const VectorXd rdiag = B_.diagonal().cwiseAbs();
  return m == 0 || rdiag.minCoeff() > kRankFloor * rdiag.maxCoeff();
}

VectorXd ScaledLeastSquares::SolveR(const VectorXd& v) const {
  return B_.topRows(p_.num_vars()).triangularView<Eigen::Upper>().solve(v);
}

VectorXd ScaledLeastSquares::SolveRt(const VectorXd& v) const {
  return B_.topRows(p_.num_vars()).triangularView<Eigen::Upper>().transpose().solve(v);
}

void ScaledLeastSquares::Solve(const VectorXd& T, const VectorXd& r, VectorXd* dx, VectorXd* tz) const {
  const int m = p_.num_vars();
  const VectorXd y = SolveRt(r);
  VectorXd q = T;
  ApplyQ(B_, tau_, true, q);
  q.head(m) -= y;
  *dx = SolveR(q.head(m));
  q.tail(Rows() - m).setZero();
  ApplyQ(B_, tau_, false, q);
  *tz = T - q;
}

VectorXd ScaledLeastSquares::MinimalDual(const VectorXd& r) const {
  VectorXd q = VectorXd::Zero(Rows());
  q.head(p_.num_vars()) = SolveRt(r);
  ApplyQ(B_, tau_, false, q);
  return q;
}

VectorXd ScaledLeastSquares::Svec(const std::vector<MatrixXd>& A) const {
  VectorXd v(Rows());
  for (int b = 0; b < p_.num_blocks(); ++b) {
    auto seg = v.segment(off_[b], off_[b + 1] - off_[b]);
    if (p_.IsDiagonal(b))
      seg = A[b].col(0);
    else
      SvecInto(A[b], seg);
  }
  return v;
}

std::vector<MatrixXd> ScaledLeastSquares::Unsvec(const VectorXd& v) const {
  std::vector<MatrixXd> A(p_.num_blocks());
  for (int b = 0; b < p_.num_blocks(); ++b) {
    const int d = p_.BlockDim(b);
    int k = off_[b];
    if (p_.IsDiagonal(b)) {
      A[b] = v.segment(k, d);
      continue;
    }
    A[b].resize(d, d);
    for (int j = 0; j < d; ++j) {
      A[b](j, j) = v[k++];
      for (int i = j + 1; i < d; ++i) A[b](i, j) = A[b](j, i) = v[k++] * M_SQRT1_2;
    }
  }
  return A;
}

}  // namespace hinfdob::lmi::internal
