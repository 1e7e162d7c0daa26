#include "synth/lower_bound.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "lft/freq_response.h"

namespace hinfdob::synth {

namespace {
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Block lower-triangular Toeplitz matrix of the Markov parameters h[0..k-1]
// (each p x m): rows i*p + r, columns j*m + c, block (i, j) = h[i - j], j <= i.
MatrixXd Toeplitz(const std::vector<MatrixXd>& h, int k) {
  const int p = static_cast<int>(h[0].rows()), m = static_cast<int>(h[0].cols());
  MatrixXd T = MatrixXd::Zero(static_cast<Eigen::Index>(k) * p, static_cast<Eigen::Index>(k) * m);
  for (int j = 0; j < k; ++j)
    for (int i = j; i < k; ++i) {
      const MatrixXd& b = h[i - j];
      for (int c = 0; c < m; ++c)
        for (int r = 0; r < p; ++r) T(static_cast<Eigen::Index>(i) * p + r, static_cast<Eigen::Index>(j) * m + c) = b(r, c);
    }
  return T;
}

// Top eigenvectors by Lanczos with full reorthogonalization (a full
// eigendecomposition cost 0.4 s at k = 768, 2/3 of the bound). Any unit vector
// gives a valid certificate (its Rayleigh quotient is below the top one), so
// the iteration needs no exactness proof; it stops when the Ritz value has
// settled to kLanczosTol or after kLanczosSteps. The start is `start` when
// given (the previous horizon's certificate), else a deterministic ramp
// towards the window's end, where transient worst cases live.
constexpr int kLanczosSteps = 120;
constexpr double kLanczosTol = 1e-15;

// Top eigenvector of a symmetric positive semidefinite operator A (applied as
// apply_a), by Lanczos with full reorthogonalization against the kept basis V.
// The result is normalized.
template <class OpA>
VectorXd TopEigenvector(const OpA& apply_a, Eigen::Index n, const VectorXd& start) {
  const int steps = static_cast<int>(std::min<Eigen::Index>(kLanczosSteps, n));
  // The basis grows by kBasisChunk columns: most windows settle in 8-13 steps,
  // so the full n x kLanczosSteps basis is rarely touched.
  constexpr int kBasisChunk = 16;
  MatrixXd V(n, std::min(steps, kBasisChunk));
  VectorXd alpha(steps), beta(steps);
  VectorXd v = start.size() == n && start.norm() > 0.0 ? start : VectorXd::LinSpaced(n, 1.0, static_cast<double>(n));
  const double nv = std::sqrt(std::max(0.0, v.dot(v)));
  if (!(nv > 0.0)) return VectorXd::Zero(n);
  v /= nv;
  double ritz = 0.0;
  VectorXd best = v;
  for (int j = 0; j < steps; ++j) {
    if (j == V.cols()) V.conservativeResize(Eigen::NoChange, std::min<Eigen::Index>(steps, V.cols() + kBasisChunk));
    V.col(j) = v;
    VectorXd w = apply_a(v);
    alpha[j] = v.dot(w);
    for (int pass = 0; pass < 2; ++pass) w.noalias() -= V.leftCols(j + 1) * (V.leftCols(j + 1).transpose() * w);
    beta[j] = std::sqrt(std::max(0.0, w.dot(w)));
    MatrixXd T = MatrixXd::Zero(j + 1, j + 1);
    for (int i = 0; i <= j; ++i) {
      T(i, i) = alpha[i];
      if (i < j) T(i, i + 1) = T(i + 1, i) = beta[i];
    }
    const Eigen::SelfAdjointEigenSolver<MatrixXd> es(T);
    if (es.info() != Eigen::Success) break;  // keep the last Ritz vector; the bound is re-verified by simulation
    const double top = es.eigenvalues()[j];
    best = V.leftCols(j + 1) * es.eigenvectors().col(j);
    const bool settled = j > 0 && std::abs(top - ritz) <= kLanczosTol * top;
    ritz = top;
    if (settled || beta[j] <= kLanczosTol * std::max(top, 1e-300)) break;
    v = w / beta[j];
  }
  return best;
}

// The top eigenvector of M M^T.
VectorXd TopEigenvector(const MatrixXd& M) {
  return TopEigenvector([&M](const VectorXd& v) { return VectorXd(M * (M.transpose() * v)); }, M.rows(), VectorXd());
}

// out (+)= M in for a column-major M, column by column: a sum over M's columns
// in their order, as Eigen's column-major product sums. The systems stepped
// here have a few states and one or two channels, where a call of Eigen's
// general product costs three times its arithmetic (docs/benchmarks.md).
inline void MultiplyAdd(const double* m, Eigen::Index rows, Eigen::Index cols, const double* in, double* out) {
  if (rows == 1) {  // a row (one channel: B^T, K): the same sum, kept in a register
    double s = out[0];
    for (Eigen::Index c = 0; c < cols; ++c) s += m[c] * in[c];
    out[0] = s;
    return;
  }
  for (Eigen::Index c = 0; c < cols; ++c, m += rows) {
    const double a = in[c];
    for (Eigen::Index i = 0; i < rows; ++i) out[i] += m[i] * a;
  }
}
inline void MultiplyAdd(const MatrixXd& M, const double* in, double* out) {
  MultiplyAdd(M.data(), M.rows(), M.cols(), in, out);
}
inline void Multiply(const MatrixXd& M, const double* in, double* out) {
  std::fill(out, out + M.rows(), 0.0);
  MultiplyAdd(M, in, out);
}

// The system x+ = A x + B v, y = C x + D v (x_0 = 0) on k samples as its block
// lower-triangular Toeplitz map T: T v by stepping the system, T^T y by
// stepping its adjoint backwards, (T^T y)_t = D^T y_t + B^T mu_t with
// mu_t = sum over l > t of (A^T)^(l-t-1) C^T y_l. O(k n^2), no k x k matrix, no
// allocation per sample: one product per sample with [C D; A B] (or its
// adjoint [B^T D^T; A^T C^T]) on the stacked [x_t; v_t] ([mu_t; y_t]).
class SteppedSystem {
 public:
  SteppedSystem(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D)
      : n_(A.rows()), p_(B.cols()), r_(C.rows()), S_(r_ + n_, n_ + p_), Sa_(p_ + n_, n_ + r_) {
    S_ << C, D, A, B;
    Sa_ << B.transpose(), D.transpose(), A.transpose(), C.transpose();
  }
  VectorXd Step(int k, const VectorXd& v) const {
    VectorXd y(k * r_), in = VectorXd::Zero(n_ + p_), out(r_ + n_);
    for (Eigen::Index t = 0; t < k; ++t) {
      std::copy_n(v.data() + t * p_, p_, in.data() + n_);
      Multiply(S_, in.data(), out.data());
      std::copy_n(out.data(), r_, y.data() + t * r_);
      std::copy_n(out.data() + r_, n_, in.data());
    }
    return y;
  }
  VectorXd StepAdjoint(int k, const VectorXd& y) const {
    VectorXd v(k * p_), in = VectorXd::Zero(n_ + r_), out(p_ + n_);
    for (Eigen::Index t = k - 1; t >= 0; --t) {
      std::copy_n(y.data() + t * r_, r_, in.data() + n_);
      Multiply(Sa_, in.data(), out.data());
      std::copy_n(out.data(), p_, v.data() + t * p_);
      std::copy_n(out.data() + p_, n_, in.data());
    }
    return v;
  }

 private:
  Eigen::Index n_, p_, r_;
  MatrixXd S_, Sa_;
};

// G = I + Tg^T Tg for the Toeplitz map Tg of the system x+ = A x + B v,
// g = C x + D v (x_0 = 0; v has p channels) on k samples, and a factor F of
// G = F F^T, without the k x k matrix: y = G^-1 b minimizes
// 1/2 sum_t (|y_t|^2 + |g_t|^2) - b^T y, a finite-horizon LQ problem. Its
// Riccati recursion (once, O(k n^3); R_t >= I, so it is well posed) gives
// y_t = -K_t x_t - R_t^-1 r_t, where the affine term r_t = B^T q_(t+1) - b_t
// comes from a backward pass; F^-1 and F^-T (below) cost O(k n (n + p)) per
// application instead of the dense factor's O(k^2) (and k^3 / 3 to factor).
//
// The recursion runs backwards from the horizon's end with P = 0 and the
// system is time-invariant, so its t-th gain depends on k - t alone: one
// RiccatiSequence, extended as the schedule's horizons grow, serves every
// horizon (the same numbers as a recursion per horizon).
class RiccatiSequence {
 public:
  RiccatiSequence(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D)
      : A_(A), B_(B), C_(C), D_(D), p_(static_cast<int>(B.cols())), P_(MatrixXd::Zero(A.rows(), A.rows())),
        DtD_(D.transpose() * D), DtC_(D.transpose() * C), CtC_(C.transpose() * C), llt_(p_) {}
  const MatrixXd& A() const { return A_; }
  const MatrixXd& B() const { return B_; }
  const MatrixXd& C() const { return C_; }
  const MatrixXd& D() const { return D_; }
  /// -K (p x n) and -K^T (n x p), column-major, of the step s samples before a
  /// horizon's end (s < the samples covered).
  const double* NegK(int s) const { return negK_.data() + static_cast<size_t>(s) * p_ * A_.rows(); }
  const double* NegKt(int s) const { return negKt_.data() + static_cast<size_t>(s) * p_ * A_.rows(); }
  /// -L^-1 and L^-T (p x p) for the Cholesky factor R = L L^T of the same step.
  const double* NegLinv(int s) const { return negLinv_.data() + static_cast<size_t>(s) * p_ * p_; }
  const double* Linvt(int s) const { return linvt_.data() + static_cast<size_t>(s) * p_ * p_; }
  /// Runs the recursion on until it covers k samples.
  void Extend(int k) {
    const Eigen::Index n = A_.rows();
    MatrixXd PB(n, p_), R(p_, p_), S(p_, n), AtP(n, n), Pn(n, n);
    const MatrixXd I = MatrixXd::Identity(p_, p_);
    MatrixXd negK(p_, n), negKt(n, p_), linv(p_, p_), negLinv(p_, p_), linvt(p_, p_);
    while (samples_ < k) {
      PB.noalias() = P_ * B_;
      R = DtD_;
      R.noalias() += B_.transpose() * PB;
      R.diagonal().array() += 1.0;
      S = DtC_;
      S.noalias() += PB.transpose() * A_;
      llt_.compute(R);
      negK = -llt_.solve(S);
      negKt = negK.transpose();
      linv = llt_.matrixL().solve(I);
      negLinv = -linv;
      linvt = linv.transpose();
      negK_.insert(negK_.end(), negK.data(), negK.data() + negK.size());
      negKt_.insert(negKt_.end(), negKt.data(), negKt.data() + negKt.size());
      negLinv_.insert(negLinv_.end(), negLinv.data(), negLinv.data() + negLinv.size());
      linvt_.insert(linvt_.end(), linvt.data(), linvt.data() + linvt.size());
      ++samples_;
      AtP.noalias() = A_.transpose() * P_;
      Pn = CtC_;
      Pn.noalias() += AtP * A_;
      Pn.noalias() += S.transpose() * negK;
      P_ = 0.5 * (Pn + Pn.transpose());
    }
  }

 private:
  MatrixXd A_, B_, C_, D_;
  int p_;
  MatrixXd P_;  // the recursion's state after samples_ steps
  MatrixXd DtD_, DtC_, CtC_;
  Eigen::LLT<MatrixXd> llt_;
  int samples_ = 0;  // steps run so far
  // the gains, negated (each pass of a solve only adds), one sample after another
  std::vector<double> negK_, negKt_, negLinv_, linvt_;
};

class GramFactor {
 public:
  /// seq must cover k samples (RiccatiSequence::Extend).
  GramFactor(const RiccatiSequence& seq, int k)
      : seq_(seq), g_(seq.A(), seq.B(), seq.C(), seq.D()), At_(seq.A().transpose()), Bt_(seq.B().transpose()),
        AB_(seq.A().rows(), seq.A().cols() + seq.B().cols()), k_(k), p_(static_cast<int>(seq.B().cols())) {
    AB_ << seq.A(), seq.B();
  }
  // With s = (I - N) b for the solve's backward pass (N strictly block upper
  // triangular: q_t = (A - B K_t)^T q_(t+1) + K_t^T b_t, s_t = b_t - B^T q_(t+1))
  // its forward pass is (I - N)^T (y_t = w_t - K_t x_t, x_(t+1) = A x_t + B y_t),
  // so G^-1 = (I - N)^T R^-1 (I - N) with R = diag(R_t) = diag(L_t L_t^T), and
  // G = F F^T for F^-1 = diag(L_t^-1) (I - N): each of F^-1 and F^-T is one pass.
  /// F^-1 b: the backward pass, then -L_t^-1 r_t.
  VectorXd InverseFactor(const VectorXd& b) const {
    const VectorXd r = Backward(b);
    VectorXd out = VectorXd::Zero(r.size());
    for (int t = 0; t < k_; ++t)
      MultiplyAdd(seq_.NegLinv(k_ - 1 - t), p_, p_, r.data() + static_cast<Eigen::Index>(t) * p_,
                  out.data() + static_cast<Eigen::Index>(t) * p_);
    return out;
  }
  /// F^-T u: L_t^-T u_t, then the forward pass.
  VectorXd InverseFactorTransposed(const VectorXd& u) const {
    VectorXd w = VectorXd::Zero(u.size());
    for (int t = 0; t < k_; ++t)
      MultiplyAdd(seq_.Linvt(k_ - 1 - t), p_, p_, u.data() + static_cast<Eigen::Index>(t) * p_,
                  w.data() + static_cast<Eigen::Index>(t) * p_);
    return Forward(w);
  }
  /// (I + Tg^T Tg) v: Tg by stepping the system, Tg^T by stepping its adjoint backwards.
  VectorXd Apply(const VectorXd& v) const { return v + g_.StepAdjoint(k_, g_.Step(k_, v)); }
  /// Tg v.
  VectorXd Tg(const VectorXd& v) const { return g_.Step(k_, v); }

 private:
  // r = -(I - N) b: r_t = B^T q_(t+1) - b_t, q_t = A^T q_(t+1) - K_t^T r_t.
  VectorXd Backward(const VectorXd& b) const {
    const Eigen::Index n = At_.rows();
    VectorXd r(static_cast<Eigen::Index>(k_) * p_), q = VectorXd::Zero(n), qn(n);
    for (int t = k_ - 1; t >= 0; --t) {
      double* rt = r.data() + static_cast<Eigen::Index>(t) * p_;
      Multiply(Bt_, q.data(), rt);
      for (int c = 0; c < p_; ++c) rt[c] -= b[static_cast<Eigen::Index>(t) * p_ + c];
      Multiply(At_, q.data(), qn.data());
      MultiplyAdd(seq_.NegKt(k_ - 1 - t), n, p_, rt, qn.data());
      q.swap(qn);
    }
    return r;
  }
  // (I - N)^T w: y_t = w_t - K_t x_t, x_(t+1) = A x_t + B y_t.
  VectorXd Forward(const VectorXd& w) const {
    const Eigen::Index n = At_.rows();
    VectorXd y(w.size()), xy = VectorXd::Zero(n + p_), x(n);
    for (int t = 0; t < k_; ++t) {
      double* yt = y.data() + static_cast<Eigen::Index>(t) * p_;
      std::copy_n(w.data() + static_cast<Eigen::Index>(t) * p_, p_, yt);
      MultiplyAdd(seq_.NegK(k_ - 1 - t), p_, n, xy.data(), yt);
      std::copy_n(yt, p_, xy.data() + n);
      Multiply(AB_, xy.data(), x.data());
      std::copy_n(x.data(), n, xy.data());
    }
    return y;
  }

  const RiccatiSequence& seq_;
  SteppedSystem g_;
  MatrixXd At_, Bt_, AB_;  // A^T, B^T and [A B] for the solve's two passes
  int k_, p_;
};

// Markov parameters of (A, B, C, D) on k >= 1 samples: h[0] = D, h[j] = C A^(j-1) B.
std::vector<MatrixXd> MarkovParameters(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D,
                                       int k) {
  std::vector<MatrixXd> h(k);
  h[0] = D;
  MatrixXd AkB = B;  // A^(j-1) B
  for (int j = 1; j < k; ++j) {
    h[j] = C * AkB;
    AkB = A * AkB;
  }
  return h;
}

// The disturbance direction (k nw entries, sample-major) of the best
// zero-output certificate on horizon k, through an orthonormal basis of
// null(Ty): Householder QR of Ty^T, then Q^T Tz^T. O(k^3 nw^2) with a large
// constant (the example at k = 486: ~1e9 flops). Empty with *why on failure.
Eigen::VectorXd HouseholderDirection(const lft::StateSpace& P, int nw, int nz, const MatrixXd& Cy, const MatrixXd& Dy,
                                     int k, std::string* why) {
  const int nc = static_cast<int>(Cy.rows());
  const MatrixXd Bw = P.B.leftCols(nw);
  const MatrixXd Tz = Toeplitz(MarkovParameters(P.A, Bw, P.C.topRows(nz), P.D.topLeftCorner(nz, nw), k), k);
  const MatrixXd Ty = Toeplitz(MarkovParameters(P.A, Bw, Cy, Dy, k), k);

  // null(Ty): the last k (nw - nc) columns of Q in Ty^T = Q R.
  const Eigen::HouseholderQR<MatrixXd> qr(Ty.transpose());
  const auto rows_c = static_cast<Eigen::Index>(k) * nc;
  const VectorXd rdiag = qr.matrixQR().diagonal().head(rows_c).cwiseAbs();
  if (rdiag.minCoeff() <= kZeroOutputRankTol * rdiag.maxCoeff()) {
    *why = "the zeroed outputs are dependent on the horizon (R diagonal ratio " +
           std::to_string(rdiag.minCoeff() / rdiag.maxCoeff()) + ")";
    return {};
  }
  const MatrixXd Y = qr.householderQ().adjoint() * Tz.transpose();  // Q^T Tz^T
  const MatrixXd Bm = Y.bottomRows(Y.rows() - rows_c).transpose();   // Tz N
  // Top right singular vector r of Bm through the smaller Gram matrix.
  const VectorXd r = Bm.rows() <= Bm.cols() ? VectorXd(Bm.transpose() * TopEigenvector(Bm))
                                             : TopEigenvector(Bm.transpose());
  if (!(r.norm() > 0.0)) {
    *why = "z does not respond to any zero-output disturbance on the horizon";
    return {};
  }
  VectorXd g = VectorXd::Zero(Ty.cols());
  g.tail(r.size()) = r / r.norm();
  return qr.householderQ() * g;  // N r
}

// The same direction for one zeroed output (nc = 1) through the output-zeroing
// (zero-dynamics) system: with the pivot channel j (largest |Dy_j|) and the
// free channels v, y = 0 holds iff w_j = -(Cy x + Dy_v v) / Dy_j, so
//   x+ = (A - B_j Cy / Dy_j) x + (B_v - B_j Dy_v / Dy_j) v,
// and w_j = Tg v, z = Th v with lower-triangular Toeplitz Tg, Th of that
// system's Markov parameters. The best certificate maximizes ||Th v|| / ||N v||,
// ||N v||^2 = v^T (I + Tg^T Tg) v: the top eigenvector of the pencil
// (Th^T Th, I + Tg^T Tg). Nothing of size k x k is formed: Th, Th^T and Tg are
// applied by stepping the system and its adjoint, the factor F of
// I + Tg^T Tg = F F^T by the Riccati recursion of GramFactor, so a window costs O(k n^3) once and
// O(k n^2) per Lanczos step. `start` (the previous horizon's certificate,
// zero-padded at the front: the same ratio on this horizon, since P rests
// until it begins) starts the Lanczos iteration.
// Empty (no *why) when it does not apply: no usable pivot, or zero dynamics
// whose response grows past kZeroDynamicsGrowth on the horizon (then the
// Householder route decides).
constexpr double kZeroDynamicsPivotTol = 1e-8;
constexpr double kZeroDynamicsGrowth = 1e6;
// `riccati`: the Gram solver's recursion, kept across the calls of a schedule
// (made, or made anew for another system, here).
Eigen::VectorXd ZeroDynamicsDirection(const lft::StateSpace& P, int nw, int nz, const MatrixXd& Cy,
                                      const MatrixXd& Dy, int k, const MatrixXd* start,
                                      std::optional<RiccatiSequence>* riccati, std::string* why) {
  if (Cy.rows() != 1) return {};
  Eigen::Index j = 0;
  const double dj = Dy.row(0).cwiseAbs().maxCoeff(&j);
  const double scale = std::max(Cy.norm(), Dy.norm());
  if (!(dj > kZeroDynamicsPivotTol * scale)) return {};
  const double d = Dy(0, j);
  const int p = nw - 1;
  std::vector<int> free;
  for (int c = 0; c < nw; ++c)
    if (c != j) free.push_back(c);
  const MatrixXd Bw = P.B.leftCols(nw), Dz = P.D.topLeftCorner(nz, nw), Cz = P.C.topRows(nz);
  MatrixXd Bv(P.order(), p), Dyv(1, p), Dzv(nz, p);
  for (int c = 0; c < p; ++c) {
    Bv.col(c) = Bw.col(free[c]);
    Dyv(0, c) = Dy(0, free[c]);
    Dzv.col(c) = Dz.col(free[c]);
  }
  const MatrixXd Az = P.A - Bw.col(j) * Cy / d, Bz = Bv - Bw.col(j) * Dyv / d;
  const MatrixXd Cg = -Cy / d, Dg = -Dyv / d, Cq = Cz - Dz.col(j) * Cy / d, Dq = Dzv - Dz.col(j) * Dyv / d;
  const std::vector<MatrixXd> hg = MarkovParameters(Az, Bz, Cg, Dg, k);
  const double g0 = 1.0 + Cg.norm() * Bz.norm() + Dg.norm();
  for (const MatrixXd& h : hg)
    if (!(h.norm() <= kZeroDynamicsGrowth * g0)) return {};
  const Eigen::Index n = static_cast<Eigen::Index>(k) * p;
  if (!riccati->has_value() || (*riccati)->A() != Az || (*riccati)->B() != Bz || (*riccati)->C() != Cg ||
      (*riccati)->D() != Dg)
    riccati->emplace(Az, Bz, Cg, Dg);
  (*riccati)->Extend(k);
  const GramFactor gram(**riccati, k);
  // Th v by stepping the zero-dynamics system, Th^T y by stepping its adjoint.
  const SteppedSystem h(Az, Bz, Cq, Dq);
  auto th = [&](const VectorXd& v) { return h.Step(k, v); };
  auto th_adjoint = [&](const VectorXd& z) { return h.StepAdjoint(k, z); };
  VectorXd v0;
  if (start && start->cols() == nw && start->rows() <= k && start->rows() > 0) {
    // v of the previous certificate at the window's end
    v0 = VectorXd::Zero(n);
    const Eigen::Index shift = k - start->rows();
    for (Eigen::Index i = 0; i < start->rows(); ++i)
      for (int c = 0; c < p; ++c) v0[(shift + i) * p + c] = (*start)(i, free[c]);
  }
  // The pencil (Th^T Th, G) as the symmetric F^-1 Th^T Th F^-T (G = F F^T): four
  // passes of the window per Lanczos step instead of six (A v, G^-1, and G for
  // the G inner product); its top eigenvector u gives v = F^-T u, G-normalized
  // when u is normalized. The start maps as u0 = F^T v0 = F^-1 G v0.
  const VectorXd u0 = v0.size() ? gram.InverseFactor(gram.Apply(v0)) : VectorXd();
  const VectorXd u = TopEigenvector(
      [&](const VectorXd& y) { return gram.InverseFactor(th_adjoint(th(gram.InverseFactorTransposed(y)))); }, n, u0);
  const VectorXd v = gram.InverseFactorTransposed(u);
  if (!v.allFinite() || !(v.norm() > 0.0) || !(th(v).norm() > 0.0)) {
    *why = "z does not respond to any zero-output disturbance on the horizon";
    return {};
  }
  const VectorXd wj = gram.Tg(v);  // the pivot channel
  VectorXd g(static_cast<Eigen::Index>(k) * nw);
  for (int i = 0; i < k; ++i) {
    g[static_cast<Eigen::Index>(i) * nw + j] = wj[i];
    for (int c = 0; c < p; ++c)
      g[static_cast<Eigen::Index>(i) * nw + free[c]] = v[static_cast<Eigen::Index>(i) * p + c];
  }
  return g / g.norm();
}

}  // namespace

namespace {

ZeroOutputBound BoundAt(const lft::StateSpace& P, const Channels& ch, const std::vector<int>& zeroed, int k,
                        ZeroOutputRoute route, const Eigen::MatrixXd* start, std::optional<RiccatiSequence>* riccati) {
  const int nw = ch.nw, nz = ch.nz, ny = ch.ny;
  const auto t0 = std::chrono::steady_clock::now();
  ZeroOutputBound b;
  b.horizon = k;
  const int nc = static_cast<int>(zeroed.size());
  if (nc < 1 || nc >= nw) {
    b.why = "the zeroed outputs must be at least one and fewer than the disturbance inputs";
    return b;
  }
  MatrixXd Cy(nc, P.order()), Dy(nc, nw);
  for (int r = 0; r < nc; ++r) {
    Cy.row(r) = P.C.row(nz + zeroed[r]);
    Dy.row(r) = P.D.row(nz + zeroed[r]).head(nw);
  }
  if (route == ZeroOutputRoute::kAuto) {
    // The zero-dynamics route where it applies and its certificate checks out
    // (a residual above kZeroOutputResidualTol means cancellation in w_j), the
    // Householder route otherwise.
    ZeroOutputBound z = BoundAt(P, ch, zeroed, k, ZeroOutputRoute::kZeroDynamics, start, riccati);
    if (z.ok) return z;
    return BoundAt(P, ch, zeroed, k, ZeroOutputRoute::kHouseholder, nullptr, riccati);
  }
  b.route = route == ZeroOutputRoute::kZeroDynamics ? "zero_dynamics" : "householder";
  const VectorXd g = route == ZeroOutputRoute::kZeroDynamics ? ZeroDynamicsDirection(P, nw, nz, Cy, Dy, k, start, riccati, &b.why)
                                                             : HouseholderDirection(P, nw, nz, Cy, Dy, k, &b.why);
  if (g.size() == 0) {
    if (b.why.empty()) b.why = "the zero-dynamics route does not apply (one zeroed output, a pivot, bounded zero dynamics)";
    return b;
  }
  const MatrixXd Bw = P.B.leftCols(nw);

  // The certificate, checked by stepping P itself (not the Toeplitz matrices).
  b.disturbance.resize(k, nw);
  b.response.resize(k, nz + ny);
  VectorXd x = VectorXd::Zero(P.order());
  const MatrixXd Dw = P.D.leftCols(nw);
  double ez = 0.0, ey = 0.0, ew = 0.0, ehead = 0.0;
  for (int j = 0; j < k; ++j) {
    const VectorXd wj = g.segment(static_cast<Eigen::Index>(j) * nw, nw);
    const VectorXd out = P.C * x + Dw * wj;
    x = P.A * x + Bw * wj;
    b.disturbance.row(j) = wj.transpose();
    b.response.row(j) = out.head(nz + ny).transpose();
    ez += out.head(nz).squaredNorm();
    ey += out.segment(nz, ny).squaredNorm();
    ew += wj.squaredNorm();
    if (4 * j < k) ehead += wj.squaredNorm();
  }
  b.gamma = std::sqrt(ez / ew);
  b.residual = std::sqrt(ey / ew);
  b.head_energy = ehead / ew;
  b.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!(b.residual <= kZeroOutputResidualTol)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the certificate's measured outputs are not zero (residual %.3g > %.0e)",
                  b.residual, kZeroOutputResidualTol);
    b.why = buf;
    return b;
  }
  b.ok = true;
  return b;
}

}  // namespace

ZeroOutputBound ZeroOutputLowerBoundAt(const lft::StateSpace& P, const Channels& ch,
                                       const std::vector<int>& zeroed, int k, ZeroOutputRoute route,
                                       const Eigen::MatrixXd* start) {
  std::optional<RiccatiSequence> riccati;
  return BoundAt(P, ch, zeroed, k, route, start, &riccati);
}

ZeroOutputBound ZeroOutputLowerBound(const lft::StateSpace& P, const Channels& ch,
                                     const std::vector<int>& zeroed, const ZeroOutputOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  ZeroOutputBound best;
  double previous = 0.0;
  std::optional<RiccatiSequence> riccati;  // shared by the schedule's horizons
  for (int k = std::max(1, options.initial_horizon);; k = std::min(options.max_horizon, std::max(k + 1, 3 * k / 2))) {
    // each horizon's Lanczos iteration starts from the previous certificate
    ZeroOutputBound b = BoundAt(P, ch, zeroed, k, ZeroOutputRoute::kAuto, best.ok ? &best.disturbance : nullptr, &riccati);
    if (!b.ok) {
      if (!best.ok) best = b;
      break;
    }
    b.gamma_shorter = previous;
    previous = b.gamma;
    // Every horizon's certificate is valid; keep the largest.
    if (!best.ok || b.gamma >= best.gamma) best = b;
    const bool small_gain = b.gamma_shorter > 0.0 && b.gamma - b.gamma_shorter < options.gain_tol * b.gamma;
    if (b.head_energy < options.head_energy_tol || small_gain || k >= options.max_horizon) break;
  }
  best.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return best;
}

namespace {
// Singular values above kNullRankTol * sigma_max.
// Singular values above kNullRankTol * sigma_max.
int NumericalRank(const Eigen::VectorXd& sg) {
  const double tol = kNullRankTol * (sg.size() ? sg[0] : 0.0);
  int rank = 0;
  for (int i = 0; i < sg.size(); ++i) rank += sg[i] > tol;
  return rank;
}
}  // namespace

double PointwiseLowerBound(const lft::StateSpace& P, const Channels& ch, int points, double* peak_w) {
  const int nw = ch.nw, nu = ch.nu, nz = ch.nz, ny = ch.ny;
  const lft::FrequencyEvaluator ev(P);
  const double nyquist = 3.14159265358979323846 / P.Ts;
  double best = 0.0, best_w = 0.0;
  for (double w : lft::LogGrid(nyquist * 1e-6, nyquist, points)) {
    const Eigen::MatrixXcd H = ev.AtFrequency(w);
    if (!H.allFinite()) continue;
    const Eigen::MatrixXcd P11 = H.topLeftCorner(nz, nw);
    double v = 0.0;
    {  // directions xi with P21 xi = 0
      Eigen::JacobiSVD<Eigen::MatrixXcd> sv(H.bottomLeftCorner(ny, nw), Eigen::ComputeFullV);
      const int rank = NumericalRank(sv.singularValues());
      if (rank < nw) v = std::max(v, lft::MaxSingularValue(Eigen::MatrixXcd(P11 * sv.matrixV().rightCols(nw - rank))));
    }
    {  // directions eta with eta^* P12 = 0
      Eigen::JacobiSVD<Eigen::MatrixXcd> sv(H.topRightCorner(nz, nu), Eigen::ComputeFullU);
      const int rank = NumericalRank(sv.singularValues());
      if (rank < nz)
        v = std::max(v, lft::MaxSingularValue(Eigen::MatrixXcd(sv.matrixU().rightCols(nz - rank).adjoint() * P11)));
    }
    if (v > best) best = v, best_w = w;
  }
  if (peak_w) *peak_w = best_w;
  return best;
}

}  // namespace hinfdob::synth
