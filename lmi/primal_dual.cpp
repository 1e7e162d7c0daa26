#include "lmi/primal_dual.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "lmi/primal_dual_system.h"
#include "lmi/sizing.h"

namespace hinfdob::lmi::internal {

double Merit(const SdpProblem& p, const Eigen::VectorXd& x, const BlockMatrix& Zfull) {
  const BlockMatrix Z(Zfull.begin(), Zfull.begin() + p.num_blocks());
  const double pobj = p.c.dot(x), dobj = InnerWithF(p, 0, Z);
  const double gap = (pobj - dobj) / (1.0 + std::abs(pobj) + std::abs(dobj));
  const double cinf = p.c.size() ? p.c.cwiseAbs().maxCoeff() : 0.0;
  return std::max(std::abs(gap), (ApplyAdjoint(p, Z) - p.c).norm() / (1.0 + cinf));
}

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Iterations without progress after which the phase stops. Progress is a
// certified pair kProgressFactor better than the best so far, mu down by
// kProgressFactor while n mu can still limit the merit, or the infeasibility
// down by kProgressFactor.
constexpr int kNoProgressIterations = 3;
constexpr double kProgressFactor = 0.9;
// A step this short in both spaces, kShortStepsInARow times in a row, means the
// iterate lost the neighbourhood of the central path.
constexpr double kShortStep = 1e-3;
constexpr int kShortStepsInARow = 3;
// Step to this fraction of the way to the cone's boundary, raised towards
// kMaxStepFraction when the predictor's steps are long (as SDPT3 does): close
// to the boundary the next Schur complement loses digits.
constexpr double kMinStepFraction = 0.9;
constexpr double kMaxStepFraction = 0.99;
// The dual step's residual correction is kept while the dual step it allows is
// at least this fraction of the uncorrected one (a shorter step costs more
// than the residual it removes; docs/benchmarks.md).
constexpr double kDualCorrectionKeep = 0.9;
// The normal equations M dx = ... stop resolving the dual step when cond(M)
// nears 1/eps: where their dual step's equation A(dZ) = r_d, after its
// correction, misses by more than this fraction of |r_d|, the phase switches
// to the least-squares form of the same Newton system (ScaledLeastSquares),
// whose conditioning is sqrt(cond(M)). The switch has to come before the miss
// reaches r_d itself: by then the iterates have left the path (docs/benchmarks.md).
constexpr double kLeastSquaresSwitch = 1e-4;
// A miss of the dual step's equation matters where it can spoil a certified
// pair at the tolerance: through the dual residual, miss / (1 + |c|), or the
// gap it leaves, |x| miss / (1 + |c^T x|) (SDPLIB's hinf problems: |x| ~ 1e6).
// Below this fraction of gap_tol in both, the normal equations stay.
constexpr double kMissThatMatters = 0.1;
// Nor does a miss within this many times the rounding of A(Z) itself,
// eps |(sum |F_i| |Z|)_i| entrywise: no form of the system meets the equation
// closer.
constexpr double kAdjointRounding = 1e3;

// (sum_kl |F_i,kl| |Z_kl|)_i: what the rounding of A(Z) is relative to.
VectorXd AbsoluteAdjoint(const SdpProblem& p, const BlockMatrix& Z) {
  VectorXd a = VectorXd::Zero(p.num_vars());
  for (int i = 1; i <= p.num_vars(); ++i)
    for (const SdpEntry& e : p.F[i]) {
      const bool diag = p.IsDiagonal(e.block);
      const double z = diag ? Z[e.block](e.row, 0) : Z[e.block](e.row, e.col);
      a[i - 1] += (e.row == e.col || diag ? 1.0 : 2.0) * std::abs(e.value * z);
    }
  return a;
}

}  // namespace

bool PositiveDefinite(const SdpProblem& p, const BlockMatrix& A) {
  for (int b = 0; b < p.num_blocks(); ++b) {
    if (p.IsDiagonal(b)) {
      if (!((A[b].array() > 0).all())) return false;
    } else if (Eigen::LLT<MatrixXd>(A[b]).info() != Eigen::Success) {
      return false;
    }
  }
  return true;
}

PrimalDualStart CsdpStart(const SdpProblem& p, int box_block) {
  // CSDP's initial point (Helmberg, Rendl, Vanderbei and Wolkowicz's scaling),
  // in this convention: X = beta I with beta = (1 + max(||F_i||_F, ||F_0||_F)) / sqrt(n),
  // Z = alpha I with alpha = n max_i (1 + |c_i|) / (1 + ||F_i||_F), x = 0. The
  // box block starts where it is feasible, X = X(0) = B I, with Z = alpha beta / B
  // (the same complementarity as the other blocks).
  const int m = p.num_vars();
  const double n = p.TotalDim();
  std::vector<double> fn(m + 1, 0.0);
  for (int i = 0; i <= m; ++i) {
    double s2 = 0.0;
    for (const auto& t : p.F[i]) {
      if (t.block == box_block) continue;
      s2 += (t.row == t.col || p.IsDiagonal(t.block) ? 1.0 : 2.0) * t.value * t.value;
    }
    fn[i] = std::sqrt(s2);
  }
  double fmax = fn[0], alpha = 0.0;
  for (int i = 1; i <= m; ++i) {
    fmax = std::max(fmax, fn[i]);
    alpha = std::max(alpha, n * (1.0 + std::abs(p.c[i - 1])) / (1.0 + fn[i]));
  }
  alpha = std::max(alpha, 1.0);
  const double beta = (1.0 + fmax) / std::sqrt(n);
  PrimalDualStart st;
  st.x = VectorXd::Zero(m);
  const BlockMatrix X0 = EvaluateSlack(p, st.x);
  st.X.resize(p.num_blocks());
  st.Z.resize(p.num_blocks());
  for (int b = 0; b < p.num_blocks(); ++b) {
    const int d = p.BlockDim(b);
    if (b == box_block) {
      st.X[b] = X0[b];
      st.Z[b] = (alpha * beta) * X0[b].cwiseInverse();
    } else if (p.IsDiagonal(b)) {
      st.X[b] = VectorXd::Constant(d, beta);
      st.Z[b] = VectorXd::Constant(d, alpha);
    } else {
      st.X[b] = beta * MatrixXd::Identity(d, d);
      st.Z[b] = alpha * MatrixXd::Identity(d, d);
    }
  }
  return st;
}

PrimalDualOutcome RunPrimalDual(const BarrierOracle& oracle, const SdpProblem& orig, const PrimalDualStart& start,
                                const PrimalDualSettings& s) {
  const SdpProblem& p = oracle.problem();
  const int nb = p.num_blocks();
  const double n = p.TotalDim();
  PrimalDualOutcome out;
  out.best_merit = std::numeric_limits<double>::infinity();
  VectorXd x = start.x;
  BlockMatrix S = start.X, Z = start.Z;
  const double f0max = 1.0 + MaxAbsF0(p);
  std::vector<NtBlock> nt(nb);
  BlockMatrix V(nb);
  MatrixXd M;
  SchurSolver schur;
  int since_progress = 0, short_steps = 0;
  PrimalDualBestPair best_pair;  // what stop_at sees of out.best_*
  double mu_ref = 0.0, infeasibility_ref = 0.0;  // the last values that counted as progress
  // The least-squares form of the Newton system, built when the normal
  // equations stop resolving the dual step and its matrix fits the memory
  // estimate (LeastSquaresFitsEstimate).
  std::optional<ScaledLeastSquares> lsq;
  bool least_squares = false, least_squares_refused = false;
  for (;;) {
    // The primal residual R = X(x) - S (zero once a primal step of 1 is taken).
    const BlockMatrix Xx = EvaluateSlack(p, x);
    BlockMatrix R(nb);
    double rp = 0.0;
    for (int b = 0; b < nb; ++b) {
      R[b] = Xx[b] - S[b];
      rp = std::max(rp, R[b].cwiseAbs().maxCoeff());
    }
    rp /= f0max;
    const bool primal_feasible = PositiveDefinite(p, Xx);
    if (primal_feasible) {
      out.last_x = x;
      out.feasible_x.push_back(x);
      if (out.lowest_x.size() == 0 || p.c.dot(x) < p.c.dot(out.lowest_x)) out.lowest_x = x;
    }
    const double mu = Inner(p, S, Z) / n;
    out.last_mu = mu;
    out.final_x = x;
    out.final_X = S;
    out.final_Z = Z;
    // The caller's pause comes before the iterate's Newton system: the phase
    // that goes on from here forms it (in the caller's new coordinates).
    if (primal_feasible && s.stop_at && s.stop_at(x, best_pair)) {
      out.stop = "stopped by the caller";
      out.paused = true;
      break;
    }
    bool progress = false;
    if (out.iterations == 0) mu_ref = mu, infeasibility_ref = std::numeric_limits<double>::infinity();
    bool scaled = true;
    for (int b = 0; b < nb && scaled; ++b) {
      scaled = Scale(S[b], Z[b], p.IsDiagonal(b), &nt[b]);
      V[b] = nt[b].V;
    }
    if (!scaled) {
      out.stop = "no Nesterov-Todd scaling (X or Z numerically singular)";
      break;
    }
    if (least_squares && !lsq->Factor(nt)) {
      least_squares = false, least_squares_refused = true;
      if (s.trace) s.trace->PrimalDualLeastSquares(out.iterations, 0, 0, "rank deficient: normal equations from here");
    }
    if (!least_squares) {
      oracle.ScaledHessian(V, &M);
      if (!M.allFinite() || !schur.Factor(M)) {
        out.stop = "the Schur complement could not be factored";
        break;
      }
    }
    // Certify: where X(x) is positive definite, remove the dual residual
    // r = c - A(Z) along V dX(u) V, M u = r (A(V dX(u) V) = M u), and keep
    // the pair if Z stays positive definite.
    const VectorXd rd = p.c - ApplyAdjoint(p, Z);
    if (primal_feasible) {
      BlockMatrix Zc(nb), dU;
      std::vector<MatrixXd> tW;  // least squares: the scaled correction itself
      if (least_squares)
        tW = lsq->Unsvec(lsq->MinimalDual(rd));
      else
        dU = LinearPart(p, schur.Solve(rd));
      for (int b = 0; b < nb; ++b) {
        if (least_squares) {
          Zc[b] = Z[b] + Unscaled(nt[b], tW[b]);
        } else if (p.IsDiagonal(b)) {
          Zc[b] = Z[b] + V[b].cwiseAbs2().cwiseProduct(dU[b]);
        } else {
          const MatrixXd z = Z[b] + V[b] * dU[b] * V[b];
          Zc[b] = 0.5 * (z + z.transpose());
        }
      }
      // Two candidates: the corrected Zc, and Z itself, whose dual residual
      // the merit counts (where r_d is at rounding, or the correction is not:
      // with nearly dependent F_i, R^-T r_d amplifies what is rounding in r_d).
      auto consider = [&](const BlockMatrix& Zk) {
        // The merit with complementarity on top (DIMACS err6 on orig): with the
        // box's duals a pair can have a tiny gap and a dual residual within
        // rounding, yet X . Z far from zero on orig's blocks (SDPLIB hinf1).
        const BlockMatrix Xo(Xx.begin(), Xx.begin() + orig.num_blocks()), Zo(Zk.begin(), Zk.begin() + orig.num_blocks());
        const double pobj = orig.c.dot(x), dobj = InnerWithF(orig, 0, Zo);
        const double merit =
            std::max(Merit(orig, x, Zk), Inner(orig, Xo, Zo) / (1.0 + std::abs(pobj) + std::abs(dobj)));
        if (merit < out.best_merit) {
          if (merit < kProgressFactor * out.best_merit) progress = true;
          out.best_merit = merit;
          best_pair = {true, merit, pobj, dobj};
          out.best_x = x;
          out.best_Z = Zk;
          out.has_pair = true;
        }
      };
      if (PositiveDefinite(p, Zc)) consider(Zc);
      consider(Z);
    }
    if (s.trace && s.trace->on())
      s.trace->PrimalDualIteration(out.iterations, p.c.dot(x), InnerWithF(p, 0, Z), mu, rp, rd.norm(), out.best_merit);
    if (out.best_merit <= s.gap_tol) {
      out.converged = true;
      break;
    }
    const double infeasibility = std::max(rp, rd.norm() / (1.0 + p.c.lpNorm<Eigen::Infinity>()));
    // A smaller mu is progress while the complementarity it measures could
    // still limit the merit: above a tenth of the tolerance, and not once n mu
    // is below the best pair's merit (then the pair's dual residual limits it
    // and mu -> 0 does not help; a falling residual is progress of its own).
    const double mu_floor = std::max(0.1 * s.gap_tol, out.has_pair ? out.best_merit : 0.0);
    if (mu < kProgressFactor * mu_ref && n * mu > mu_floor * (1.0 + std::abs(p.c.dot(x)))) {
      mu_ref = mu;
      progress = true;
    }
    if (infeasibility < kProgressFactor * infeasibility_ref && infeasibility > s.gap_tol) {
      infeasibility_ref = infeasibility;
      progress = true;
    }
    since_progress = progress ? 0 : since_progress + 1;
    if (since_progress > kNoProgressIterations) {
      out.stop = "no progress in " + std::to_string(kNoProgressIterations) + " primal-dual iterations";
      break;
    }
    if (out.iterations >= s.max_iterations) {
      out.stop = "iteration limit";
      break;
    }
    if (s.remaining && s.remaining() <= 0) {
      out.stop = "time limit";
      break;
    }
    ++out.iterations;
    // With dX = sum dx_i F_i + R (primal residual removed by a full step) and
    // dZ = G E G^T - V dX V, the dual equation A(dZ) = r_d gives
    //   M dx = A(G E G^T) - A(V R V) - r_d.
    // (The normal equations' right-hand side; the least-squares form carries R in its targets.)
    VectorXd base;
    if (!least_squares) {
      BlockMatrix VRV(nb);
      for (int b = 0; b < nb; ++b)
        VRV[b] = p.IsDiagonal(b) ? MatrixXd(V[b].cwiseAbs2().cwiseProduct(R[b])) : MatrixXd(V[b] * R[b] * V[b]);
      base = -ApplyAdjoint(p, VRV) - rd;
    }
    auto primal_step = [&](const VectorXd& dx) {
      BlockMatrix d = LinearPart(p, dx);
      for (int b = 0; b < nb; ++b) d[b] += R[b];
      return d;
    };
    // Least squares: the scaled primal residual G^T R G, subtracted from each target.
    VectorXd rt;
    if (least_squares) {
      std::vector<MatrixXd> sR(nb);
      for (int b = 0; b < nb; ++b) sR[b] = ScaledPrimal(nt[b], R[b]);
      rt = lsq->Svec(sR);
    }
    // Predictor (affine scaling): sigma = 0, E = -D, G E G^T = -Z.
    VectorXd dxa, tza;
    std::vector<MatrixXd> tzab;
    if (least_squares) {
      std::vector<MatrixXd> mD(nb);
      for (int b = 0; b < nb; ++b)
        mD[b] = nt[b].diagonal ? MatrixXd(-nt[b].d) : MatrixXd(-nt[b].d.asDiagonal().toDenseMatrix());
      lsq->Solve(lsq->Svec(mD) - rt, rd, &dxa, &tza);
      tzab = lsq->Unsvec(tza);
    } else {
      dxa = schur.Solve(-ApplyAdjoint(p, Z) + base);
    }
    const BlockMatrix dXa = primal_step(dxa);
    std::vector<MatrixXd> sX(nb), sZ(nb);  // scaled predictor directions
    double ap = 1.0, ad = 1.0;
    for (int b = 0; b < nb; ++b) {
      sX[b] = ScaledPrimal(nt[b], dXa[b]);
      if (least_squares) {
        sZ[b] = std::move(tzab[b]);
      } else {
        sZ[b] = -sX[b];
        if (nt[b].diagonal)
          sZ[b] -= nt[b].d;
        else
          sZ[b].diagonal() -= nt[b].d;
      }
      ap = MaxStepUpTo(nt[b], sX[b], ap);
      ad = MaxStepUpTo(nt[b], sZ[b], ad);
    }
    double mu_aff = 0.0;
    for (int b = 0; b < nb; ++b) {
      if (nt[b].diagonal) {
        mu_aff += ((nt[b].d + ap * sX[b]).array() * (nt[b].d + ad * sZ[b]).array()).sum();
      } else {
        MatrixXd a = ap * sX[b], c = ad * sZ[b];
        a.diagonal() += nt[b].d;
        c.diagonal() += nt[b].d;
        mu_aff += (a.array() * c.array()).sum();
      }
    }
    mu_aff /= n;
    const double expon = std::max(s.sigma_exponent_floor, 3.0 * std::min(ap, ad) * std::min(ap, ad));
    const double sigma = std::min(1.0, std::pow(std::max(0.0, mu_aff) / mu, expon));
    const double fraction = std::min(kMaxStepFraction, kMinStepFraction + 0.09 * std::min(ap, ad));
    // Corrector: the scaled complementarity D dZ~ + dX~ D (symmetrized) =
    // sigma mu I - D^2 - sym(dX~_a dZ~_a), solved entrywise as
    // E_kl = 2 C_kl / (d_k + d_l) with E = dX~ + dZ~.
    BlockMatrix GEG(nb);
    std::vector<MatrixXd> E(nb);
    for (int b = 0; b < nb; ++b) {
      const VectorXd& d = nt[b].d;
      if (nt[b].diagonal) {
        const VectorXd C = (sigma * mu - d.array().square() - sX[b].array() * sZ[b].array()).matrix();
        E[b] = C.cwiseQuotient(d);
      } else {
        MatrixXd C = -0.5 * (sX[b] * sZ[b] + sZ[b] * sX[b]);
        C.diagonal().array() += sigma * mu - d.array().square();
        E[b] = MatrixXd(C.rows(), C.cols());
        for (int l = 0; l < C.cols(); ++l)
          for (int k = 0; k < C.rows(); ++k) E[b](k, l) = 2.0 * C(k, l) / (d[k] + d[l]);
      }
      if (!least_squares) GEG[b] = Unscaled(nt[b], E[b]);
    }
    VectorXd dx, tzc;
    std::vector<MatrixXd> tzcb;
    if (least_squares) {
      lsq->Solve(lsq->Svec(E) - rt, rd, &dx, &tzc);
      tzcb = lsq->Unsvec(tzc);
    } else {
      dx = schur.Solve(ApplyAdjoint(p, GEG) + base);
    }
    const BlockMatrix dX = primal_step(dx);
    // Steps beyond 1 / fraction are cut to 1 below: that is as far as they need resolving.
    const double full = 1.0 / fraction;
    double sp = full, sd = full;
    BlockMatrix dZ(nb);
    std::vector<MatrixXd> tZ(nb);
    for (int b = 0; b < nb; ++b) {
      const MatrixXd tX = ScaledPrimal(nt[b], dX[b]);
      tZ[b] = least_squares ? std::move(tzcb[b]) : MatrixXd(E[b] - tX);
      sp = MaxStepUpTo(nt[b], tX, sp);
      dZ[b] = Unscaled(nt[b], tZ[b]);
    }
    // The dual step's own equation A(dZ) = r_d, which makes the dual residual
    // shrink by 1 - alpha_d: near the optimum the Schur complement's rounding
    // leaves A(dZ) - r_d far above r_d, and the residual then grows with every
    // step until the end stalls. One correction along V dX(w) V (scaled: G^T
    // dX(w) G), M w = r_d - A(dZ), removes what M resolves. It is kept unless it
    // shortens the dual step below kDualCorrectionKeep of the uncorrected
    // step's (at the conditioning's floor w is rounding and would cut the step
    // short); the uncorrected step, at most `full`, is needed only below that.
    // (The least-squares form needs no correction: its A(dZ) = r_d holds.)
    if (least_squares) {
      for (int b = 0; b < nb; ++b) sd = MaxStepUpTo(nt[b], tZ[b], sd);
    } else {
      const BlockMatrix dW = LinearPart(p, schur.Solve(rd - ApplyAdjoint(p, dZ)));
      std::vector<MatrixXd> tZc(nb);
      double sdc = full;
      for (int b = 0; b < nb; ++b) {
        tZc[b] = tZ[b] + ScaledPrimal(nt[b], dW[b]);
        sdc = MaxStepUpTo(nt[b], tZc[b], sdc);
      }
      if (sdc < kDualCorrectionKeep * full)
        for (int b = 0; b < nb; ++b) sd = MaxStepUpTo(nt[b], tZ[b], sd);
      if (sdc >= kDualCorrectionKeep * sd) {
        sd = sdc;
        for (int b = 0; b < nb; ++b) dZ[b] = Unscaled(nt[b], tZc[b]);
      }
      // Where the corrected step's equation still misses r_d by more than
      // kLeastSquaresSwitch of it, the normal equations have run out of digits:
      // the least-squares form takes over from the next iteration.
      const double miss = (rd - ApplyAdjoint(p, dZ)).norm();
      const double spoils = miss * std::max(1.0 / (1.0 + p.c.lpNorm<Eigen::Infinity>()),
                                            x.norm() / (1.0 + std::abs(p.c.dot(x))));
      if (!least_squares_refused && miss > kLeastSquaresSwitch * rd.norm() && spoils > kMissThatMatters * s.gap_tol &&
          miss > kAdjointRounding * std::numeric_limits<double>::epsilon() * AbsoluteAdjoint(p, Z).norm()) {
        if (LeastSquaresFitsEstimate(p)) {
          if (!lsq) lsq.emplace(p);
          least_squares = true;
          if (s.trace) s.trace->PrimalDualLeastSquares(out.iterations, miss, rd.norm(), nullptr);
        } else {
          least_squares_refused = true;
          if (s.trace) s.trace->PrimalDualLeastSquares(out.iterations, miss, rd.norm(), "its matrix does not fit the memory estimate");
        }
      }
    }
    double alpha_p = sp >= full ? 1.0 : std::min(1.0, fraction * sp);
    double alpha_d = sd >= full ? 1.0 : std::min(1.0, fraction * sd);
    // Rounding at the boundary: shorten until the Cholesky factors exist.
    auto stepped = [&](const BlockMatrix& A, const BlockMatrix& dA, double a) {
      BlockMatrix r(nb);
      for (int b = 0; b < nb; ++b) r[b] = A[b] + a * dA[b];
      return r;
    };
    BlockMatrix Sn = stepped(S, dX, alpha_p), Zn = stepped(Z, dZ, alpha_d);
    for (int k = 0; k < 30 && !PositiveDefinite(p, Sn); ++k) Sn = stepped(S, dX, alpha_p *= 0.5);
    for (int k = 0; k < 30 && !PositiveDefinite(p, Zn); ++k) Zn = stepped(Z, dZ, alpha_d *= 0.5);
    if (s.trace) s.trace->PrimalDualStep(sigma, alpha_p, alpha_d, ap, ad);
    short_steps = (alpha_p < kShortStep && alpha_d < kShortStep) ? short_steps + 1 : 0;
    x += alpha_p * dx;
    S = std::move(Sn);
    Z = std::move(Zn);
    if (short_steps >= kShortStepsInARow) {
      out.stop = "steps too short (the iterate left the central path's neighbourhood)";
      break;
    }
  }
  // Stopped short of gap_tol by its own rules: the best pair still counts as
  // converged when it meets the DIMACS tolerance of an optimal answer. (A
  // caller's stop is a pause: the phase goes on from its iterate.)
  if (!out.converged && out.has_pair && !out.paused) {
    const BlockMatrix Zo(out.best_Z.begin(), out.best_Z.begin() + orig.num_blocks());
    double worst = 0.0;
    for (double e : DimacsErrors(orig, out.best_x, EvaluateSlack(orig, out.best_x), Zo))
      worst = std::max(worst, std::abs(e));
    out.converged = worst <= s.dimacs_tol;
  }
  return out;
}

}  // namespace hinfdob::lmi::internal
