#include "lmi/phase_one.h"

#include <algorithm>
#include <cmath>

#include "lmi/newton.h"

namespace hinfdob::lmi::internal {

// The problem with a box |x_i| <= B appended as one diagonal block of size 2m.
// Barrier centering problems have no minimizer when the feasible set has a
// recession direction orthogonal to c (the iterates drift to |x| ~ 1e10 on
// hinf1 and lose all digits of X(x) to cancellation); the box removes such
// directions. It is inactive at the optimum unless the SDP is unbounded or its
// optimal face is unbounded, which the result then reports.
SdpProblem WithBox(const SdpProblem& p, double B) {
  const int m = p.num_vars();
  SdpProblem q = p;
  const int box = p.num_blocks();
  q.block_sizes.push_back(-2 * m);
  if (!q.structure.empty()) q.structure.emplace_back();
  for (int i = 0; i < m; ++i) {
    q.F[i + 1].push_back({box, 2 * i, 2 * i, -1.0});
    q.F[i + 1].push_back({box, 2 * i + 1, 2 * i + 1, 1.0});
    q.F[0].push_back({box, 2 * i, 2 * i, -B});
    q.F[0].push_back({box, 2 * i + 1, 2 * i + 1, -B});
  }
  q.Validate();
  return q;
}

// Phase I: variables (x, t), minimize t subject to X(x) + t I PSD and t + T >= 0.
SdpProblem PhaseOneProblem(const SdpProblem& p, double T) {
  const int m = p.num_vars();
  SdpProblem q;
  q.block_sizes = p.block_sizes;
  q.block_sizes.push_back(-1);
  const int tb = p.num_blocks();
  q.c = Eigen::VectorXd::Zero(m + 1);
  q.c[m] = 1.0;
  q.F = p.F;
  q.F[0].push_back({tb, 0, 0, -T});
  if (!p.structure.empty()) {  // t I in every structured block
    q.structure = p.structure;
    for (int b = 0; b < p.num_blocks(); ++b)
      if (!q.structure[b].empty())
        q.structure[b].scalars.push_back({m, Eigen::MatrixXd::Identity(p.BlockDim(b), p.BlockDim(b))});
    q.structure.emplace_back();
  }
  std::vector<SdpEntry> ident;
  for (int b = 0; b < p.num_blocks(); ++b)
    for (int k = 0; k < p.BlockDim(b); ++k) ident.push_back({b, k, k, 1.0});
  ident.push_back({tb, 0, 0, 1.0});
  q.F.push_back(ident);
  q.Validate();
  return q;
}

namespace {
double MaxEigF0(const SdpProblem& p) {
  const BlockMatrix F0 = EvaluateSlack(p, Eigen::VectorXd::Zero(p.num_vars()));  // = -F_0
  double lo = MinEigenvalue(p, F0);
  return -lo;  // lambda_max(F_0)
}
}  // namespace

PhaseOneOutcome RunPhaseOne(const SdpProblem& orig, const SdpProblem& p, const Eigen::VectorXd& x, PathRunner& runner,
                            const SdpSolverOptions& opt, int budget) {
  PhaseOneOutcome out;
  const int m = orig.num_vars(), nb0 = orig.num_blocks();
  // Phase I from x: t0 above the most negative eigenvalue of X(x) (scale from F_0).
  const double lmax = MaxEigF0(orig);
  const double lneg = -MinEigenvalue(p, EvaluateSlack(p, x));
  const double scale = 1.0 + std::abs(lmax);
  // Phase I ends at a point with t < -margin, X(x) >= |t| I there.
  const double margin = 1e-8 * scale;
  const SdpProblem q = PhaseOneProblem(p, scale);
  BarrierOracle o1(q);
  Eigen::VectorXd y(m + 1);
  y.head(m) = x;
  y[m] = std::max(lneg, 0.0) + 1.0 + 0.1 * std::abs(lmax);
  out.last_t = y[m];
  if (o1.Evaluate(y)) {
    double mu = InitialMu(q.c, o1, q.TotalDim());
    for (int stage = 0; stage < 60 && out.iterations < budget && runner.Remaining() > 0; ++stage) {
      const StageOutcome so = runner.Center(o1, q.c, mu, y, opt.centering_delta, m, -0.5 * scale);
      out.iterations += so.iterations;
      y = so.x;
      if (!o1.Evaluate(y)) break;
      out.last_t = y[m];
      if (y[m] < -0.5 * scale) {
        out.found = true;
        break;
      }
      const NewtonInfo ni = Newton(o1, q.c, mu);
      if (ni.ok && ni.delta < 1.0) {
        const BlockMatrix Z = CorrectedDual(q, o1, ni.dx, mu);
        const double bound = InnerWithF(q, 0, Z);  // min t over the box >= bound
        // A thin feasible set: t is negative and close to its bound; stop at this center.
        if (y[m] < -margin && y[m] - bound <= 0.5 * std::abs(y[m])) {
          out.found = true;
          break;
        }
        if (bound > margin) {
          // Infeasible within the box. A Farkas certificate for the original
          // problem needs the box multipliers (they enter the bound as -B sum z,
          // about 2 m mu) to be negligible: keep reducing mu until they are.
          const bool boxed = p.num_blocks() > nb0;
          const double box_part = boxed ? opt.variable_bound * Z[nb0].sum() : 0.0;
          BlockMatrix Y(Z.begin(), Z.begin() + nb0);
          double tr = 0.0;
          for (int b = 0; b < nb0; ++b) tr += orig.IsDiagonal(b) ? Y[b].sum() : Y[b].trace();
          if (box_part <= 1e-6 * bound && tr > 0) {
            for (auto& blk : Y) blk /= tr;
            out.certificate = Y;
            out.certificate_bound = InnerWithF(orig, 0, Y);
            out.certified_infeasible = out.certificate_bound > 0;
            break;
          }
          out.box_limited = true;
        }
      }
      mu *= opt.MuFactor();
    }
  }
  if (out.found) out.x = y.head(m);
  return out;
}

}  // namespace hinfdob::lmi::internal
