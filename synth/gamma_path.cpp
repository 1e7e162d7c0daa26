#include "synth/synthesis_internal.h"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace hinfdob::synth::internal {

Coordinates Recoordinate(const Coordinates& c, const MatrixXd& Tr, const MatrixXd& Tr_inv) {
  Coordinates d = c;
  d.plant.P.A = Tr_inv * c.plant.P.A * Tr;
  d.plant.P.B = Tr_inv * c.plant.P.B;
  d.plant.P.C = c.plant.P.C * Tr;
  if (c.plant.known_input.size()) d.plant.known_input = Tr_inv * c.plant.known_input;
  d.T = c.T * Tr;
  return d;
}

ObserverLmi CoordinateLmi(const Coordinates& c, std::optional<double> gamma_fixed) {
  const ObserverPlant& op = c.plant;
  return BuildObserverLmi(op.P, op.ch, gamma_fixed, true, c.T);
}

// x of an observer LMI in coordinates T, mapped to coordinates T Tr (same layout):
// P~ = Tr^T P Tr, W~ = Tr^T W; M and gamma unchanged.
Eigen::VectorXd MapObserverPoint(const ObserverLmi& L, const Eigen::VectorXd& x, const MatrixXd& Tr) {
  Eigen::VectorXd y = x;
  L.problem.SetValue(L.P, Tr.transpose() * L.problem.Value(L.P, x) * Tr, &y);
  L.problem.SetValue(L.W, Tr.transpose() * L.problem.Value(L.W, x), &y);
  return y;
}

// The congruence C of each LMI of the observer LMI (BuildObserverLmi, bounded)
// under x = Tr x~: LMI~(x~) = C^T LMI(x) C with C block diagonal of Tr (the
// state rows) and identities. An iterate maps as X~ = C^T X C, Z~ = C^-1 Z C^-T
// (Tr_inv = Tr^-1): the same point of the same problem (primal residual, F_i . Z
// and the eigenvalues of X Z kept). Laid out as ToSdp lays the LMIs out: the
// dense ones in order, then the 1 x 1 ones on one diagonal block. Returns false
// when the mapped slack X(x) differs from the new problem's X~(x~) by more than
// kCongruenceCheckTol (the layout is not this one).
bool MapObserverIterate(const lmi::SdpProblem& from, const lmi::SdpIterate& it, const lmi::SdpProblem& to,
                        const Eigen::VectorXd& x_to, const MatrixXd& Tr, const MatrixXd& Tr_inv, const Channels& ch,
                        lmi::SdpIterate* out) {
  const int n = static_cast<int>(Tr.rows());
  using Parts = std::vector<std::pair<bool, int>>;  // (state rows?, size)
  const std::vector<Parts> lmis = {{{true, n}, {true, n}, {false, ch.nw}, {false, ch.nz}},
                                   {{true, n}},
                                   {{false, n + ch.nz}, {false, ch.ny}},
                                   {{true, n}, {false, ch.ny}}};
  auto congruence = [&](const Parts& parts, bool inverse) {
    int d = 0;
    for (const auto& pr : parts) d += pr.second;
    MatrixXd C = MatrixXd::Zero(d, d);
    int o = 0;
    for (const auto& pr : parts) {
      C.block(o, o, pr.second, pr.second) =
          pr.first ? (inverse ? Tr_inv : Tr) : MatrixXd::Identity(pr.second, pr.second);
      o += pr.second;
    }
    return C;
  };
  int dense = 0, scalars = 0;
  for (const auto& l : lmis) (l.size() == 1 && l[0].second == 1 ? scalars : dense)++;
  if (from.num_blocks() != dense + (scalars ? 1 : 0) || to.num_blocks() != from.num_blocks()) return false;
  const lmi::BlockMatrix Xf = lmi::EvaluateSlack(from, it.x), Xt = lmi::EvaluateSlack(to, x_to);
  lmi::SdpIterate m{x_to, it.X, it.Z};
  int b = 0, diag = 0;
  auto close = [](const MatrixXd& a, const MatrixXd& ref) {
    return (a - ref).norm() <= kCongruenceCheckTol * (1.0 + ref.norm());
  };
  for (const auto& l : lmis) {
    const MatrixXd C = congruence(l, false), Ci = congruence(l, true);
    if (C.rows() > 1) {
      if (!close(C.transpose() * Xf[b] * C, Xt[b])) return false;
      m.X[b] = C.transpose() * it.X[b] * C;
      m.Z[b] = Ci * it.Z[b] * Ci.transpose();
      m.X[b] = 0.5 * (m.X[b] + m.X[b].transpose()).eval();
      m.Z[b] = 0.5 * (m.Z[b] + m.Z[b].transpose()).eval();
      ++b;
    } else {
      const double c2 = C(0, 0) * C(0, 0);
      if (!close(MatrixXd::Constant(1, 1, c2 * Xf[dense](diag)), MatrixXd::Constant(1, 1, Xt[dense](diag))))
        return false;
      m.X[dense](diag) *= c2;
      m.Z[dense](diag) /= c2;
      ++diag;
    }
  }
  *out = std::move(m);
  return true;
}

namespace {

// Certified and accurate first: how two results of the gamma solve compare.
int Rank(const lmi::SdpResult& r) {
  switch (r.status) {
    case lmi::SdpStatus::kOptimal: return 3;
    case lmi::SdpStatus::kInaccurate: return 2;
    case lmi::SdpStatus::kFeasible: return 1;
    default: return 0;
  }
}

// The change of coordinates to where P is I: Tr = chol(P)^-T (P~ = Tr^T P Tr = I)
// and its inverse chol(P)^T. False when P is not positive definite.
bool ToIdentityP(const MatrixXd& P, MatrixXd* Tr, MatrixXd* Tr_inv) {
  Eigen::LLT<MatrixXd> llt(P);
  if (llt.info() != Eigen::Success) return false;
  *Tr_inv = llt.matrixU();
  *Tr = Tr_inv->triangularView<Eigen::Upper>().solve(MatrixXd::Identity(P.rows(), P.cols()));
  return true;
}

// A path's result: its last solve's, with the whole path's counts and points.
// A path the budget cut short (not ended) has feasible points but no gamma_min
// (SynthesizeScaled refuses a result without DIMACS errors).
lmi::SdpResult PathResult(const lmi::SdpResult& last, const lmi::SdpResult& total, std::vector<Eigen::VectorXd> points,
                          bool ended) {
  lmi::SdpResult out = last;
  if (!ended) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "feasible: the iteration or time limit ended the path after %d Newton iterations, %.3g s",
                  total.iterations, total.time_s);
    out.status = lmi::SdpStatus::kFeasible;
    out.reason = "iteration or time limit before the path's end";
    out.message = buf;
    out.dimacs.clear();
  }
  out.iterations = total.iterations;
  out.phase1_iterations = total.phase1_iterations;
  out.stages = total.stages;
  out.time_s = total.time_s;
  out.stage_x = std::move(points);
  return out;
}

}  // namespace

void AddSolveCounts(lmi::SdpResult* total, const lmi::SdpResult& part) {
  total->iterations += part.iterations;
  total->phase1_iterations += part.phase1_iterations;
  total->stages += part.stages;
  total->time_s += part.time_s;
}

// The gamma solve on the primal-dual method: P has cond ~1e11 at the optimum in
// the balanced coordinates and the Schur complement ~1e20, where Newton steps
// are noise. Nesterov-Todd iterations run from CSDP's start in pieces: a piece
// ends when P's condition number in its coordinates passes kRecoordinateCond,
// and the next starts in the coordinates where that iterate's P is I
// (Tr = chol(P)^-T), with x, X and Z mapped (the same point of the same
// problem: the Nesterov-Todd direction is invariant under the map, its
// rounding is not). Once the certified gap is below kRecoordinateGap the last
// piece runs to kPathEndGapTol.
lmi::SdpResult ObserverPrimalDualPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                      const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                      lmi::SdpProblem* final_sdp) {
  Coordinates c{plant, MatrixXd::Identity(plant.P.order(), plant.P.order())};
  ObserverLmi L = CoordinateLmi(c);
  lmi::SdpProblem sdp = L.problem.ToSdp();
  lmi::SdpResult total, r;
  std::vector<Eigen::VectorXd> points;  // the pieces' strictly feasible iterates, in the current coordinates
  lmi::SdpIterate it;
  bool path_ended = false;
  bool mapped_ok = true;  // false: the last change of coordinates was refused (the rest runs where it is)
  Eigen::VectorXd last_start;  // where the last piece started
  lmi::PrimalDualBestPair before_last;  // the best certified pair up to the last piece's start
  // A piece: the primal-dual phase alone, without the solver's box (the LMI
  // bounds P, W and M itself), to the path's end gap, on what the budget has left.
  const double end_tol = std::min(so.gap_tol, kPathEndGapTol);
  auto piece_options = [&] {
    lmi::SdpSolverOptions o = so;
    o.algorithm = lmi::SdpAlgorithm::kPrimalDual;
    o.primal_dual_fallback = false;
    o.variable_bound = lmi::kNoVariableBound;
    o.sigma_exponent_floor = kSigmaExponentFloor;
    o.gap_tol = end_tol;
    o.max_iterations = so.max_iterations - total.iterations;
    o.time_limit_s = so.time_limit_s - total.time_s;
    return o;
  };
  for (int k = 0; k <= kMaxPrimalDualPieces; ++k) {
    if (total.iterations >= so.max_iterations || total.time_s >= so.time_limit_s) break;
    if (it.x.size() == sdp.num_vars() && lmi::MinEigenvalue(sdp, lmi::EvaluateSlack(sdp, it.x)) > 0) {
      mapped_ok = false;
      MatrixXd Tr, Tr_inv;
      if (ToIdentityP(L.problem.Value(L.P, it.x), &Tr, &Tr_inv)) {
        const Eigen::VectorXd x = MapObserverPoint(L, it.x, Tr);
        const Coordinates c2 = Recoordinate(c, Tr, Tr_inv);
        const ObserverLmi L2 = CoordinateLmi(c2);
        const lmi::SdpProblem sdp2 = L2.problem.ToSdp();
        lmi::SdpIterate mapped;
        if (MapObserverIterate(sdp, it, sdp2, x, Tr, Tr_inv, c.plant.ch, &mapped)) {
          for (auto& xc : points) xc = MapObserverPoint(L, xc, Tr);
          c = c2;
          L = L2;
          sdp = sdp2;
          it = std::move(mapped);
          mapped_ok = true;
        }
      }
    }
    bool last = k == kMaxPrimalDualPieces || !mapped_ok || (r.has_pair && r.gap < kRecoordinateGap);
    lmi::SdpSolverOptions so1 = piece_options();
    // A piece pauses before the paused iterate is certified, so a later
    // piece's start (the pause point before, strictly feasible) is certified
    // by its first iteration and the rule's second call sees that pair
    // (start_pair): where its gap is below kRecoordinateGap the piece is the
    // last, as if the pause had certified it. Until then, and in every piece
    // but the last, the rule pauses once P's conditioning in these coordinates
    // passes kRecoordinateCond (estimated from its Cholesky factor's diagonal).
    lmi::PrimalDualBestPair start_pair;
    so1.primal_dual_stop = [&L, &last, &start_pair, calls = 0, later = k > 0](const Eigen::VectorXd& x,
                                                                             const lmi::PrimalDualBestPair& best) mutable {
      if (later && ++calls == 2) {
        start_pair = best;
        last = last || best.gap < kRecoordinateGap;
      }
      if (last) return false;
      Eigen::LLT<MatrixXd> f(L.problem.Value(L.P, x));
      if (f.info() != Eigen::Success) return true;
      const Eigen::VectorXd d = f.matrixLLT().diagonal().cwiseAbs();
      const double ratio = d.maxCoeff() / d.minCoeff();
      return ratio * ratio > kRecoordinateCond;
    };
    const Eigen::VectorXd start_x = it.x;
    const lmi::PrimalDualBestPair before{r.has_pair, r.gap, r.primal_objective, r.dual_objective};
    r = solver.Solve(sdp, so1, it);
    AddSolveCounts(&total, r);
    if (last) {
      // The best pair up to this piece's start, its start included.
      last_start = start_x;
      before_last = start_pair.has_pair && (!before.has_pair || start_pair.gap < before.gap) ? start_pair : before;
    }
    // The path goes on from a pause (the piece's stop rule); any other end of
    // the phase (its gap reached, or its own stop rules) ends it.
    path_ended = last || !r.primal_dual_paused;
    if (path_ended || r.iterate.x.size() == 0) break;
    it = r.iterate;
    points.insert(points.end(), r.stage_x.begin(), r.stage_x.end());
  }
  if (path_ended) points.insert(points.end(), r.stage_x.begin(), r.stage_x.end());
  // The end stalled short of optimal (the Mehrotra iterates drift from the
  // central path, and off it the end's Newton systems lose their digits
  // first): once more from the barrier's center at the last piece's start.
  if (path_ended && r.status != lmi::SdpStatus::kOptimal && before_last.has_pair && last_start.size() == sdp.num_vars() &&
      total.iterations < so.max_iterations && total.time_s < so.time_limit_s) {
    lmi::SdpSolverOptions sc = so;
    sc.algorithm = lmi::SdpAlgorithm::kBarrierLongStep;
    sc.max_stages = 1;
    sc.initial_mu = std::max(before_last.primal_objective - before_last.dual_objective, 0.0) /
                    (sdp.TotalDim() + 2.0 * sdp.num_vars());
    sc.max_iterations = so.max_iterations - total.iterations;
    sc.time_limit_s = so.time_limit_s - total.time_s;
    const lmi::SdpResult centered = solver.Solve(sdp, sc, last_start);
    AddSolveCounts(&total, centered);
    if (centered.dimacs.size() == 6 && centered.stage_x.size() && total.iterations < so.max_iterations) {
      lmi::SdpResult again = solver.Solve(sdp, piece_options(), centered.stage_x.back());
      AddSolveCounts(&total, again);
      if (again.has_pair && (!r.has_pair || Rank(again) > Rank(r) || (Rank(again) == Rank(r) && again.gap < r.gap))) {
        points.insert(points.end(), again.stage_x.begin(), again.stage_x.end());
        r = again;
      }
    }
  }
  *final_coords = c;
  *final_sdp = sdp;
  return PathResult(r, total, std::move(points), path_ended);
}

lmi::SdpResult ObserverGammaPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                 const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                 lmi::SdpProblem* final_sdp) {
  if (so.max_stages >= 0) return ObserverBarrierPath(plant, solver, so, final_coords, final_sdp);
  lmi::SdpResult pd = ObserverPrimalDualPath(plant, solver, so, final_coords, final_sdp);
  if (pd.status == lmi::SdpStatus::kOptimal || pd.status == lmi::SdpStatus::kInfeasible) return pd;
  // Short of optimal: the barrier path afresh with what the budget has left,
  // and the better of the two (status, then the lower certified gamma).
  lmi::SdpSolverOptions sb = so;
  sb.max_iterations = so.max_iterations - pd.iterations;
  sb.time_limit_s = so.time_limit_s - pd.time_s;
  if (sb.max_iterations < 1 || !(sb.time_limit_s > 0)) return pd;
  Coordinates cb;
  lmi::SdpProblem sdpb;
  lmi::SdpResult bp = ObserverBarrierPath(plant, solver, sb, &cb, &sdpb);
  const bool barrier_better =
      Rank(bp) > Rank(pd) || (Rank(bp) == Rank(pd) && Rank(bp) > 0 && bp.primal_objective < pd.primal_objective);
  lmi::SdpResult& best = barrier_better ? bp : pd;
  const lmi::SdpResult& other = barrier_better ? pd : bp;
  if (barrier_better) {
    *final_coords = cb;
    *final_sdp = sdpb;
  }
  best.message += barrier_better ? " (the barrier path, after the primal-dual path ended " + ToString(pd.status) + ")"
                                 : " (the barrier path after it ended " + ToString(bp.status) + ")";
  AddSolveCounts(&best, other);
  return best;
}

// The same path on the barrier method: after phase I and after every stage
// while the gap is large, the coordinates change to those where the center's P
// is I and the path goes on at the same mu (it is the same path).
lmi::SdpResult ObserverBarrierPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
                                   const lmi::SdpSolverOptions& so, Coordinates* final_coords,
                                   lmi::SdpProblem* final_sdp) {
  Coordinates c{plant, MatrixXd::Identity(plant.P.order(), plant.P.order())};
  ObserverLmi L = CoordinateLmi(c);
  lmi::SdpProblem sdp = L.problem.ToSdp();
  lmi::SdpSolverOptions so1 = so;
  so1.max_stages = 0;  // phase I only
  lmi::SdpResult total;
  lmi::SdpResult r = solver.Solve(sdp, so1);
  AddSolveCounts(&total, r);
  std::vector<Eigen::VectorXd> centers;  // in the current coordinates
  bool path_ended = false;  // the last solve ran (not cut short by the iteration or time budget)
  for (int k = 0; k <= kMaxRecoordinations; ++k) {
    if (total.iterations >= so.max_iterations || total.time_s >= so.time_limit_s) break;
    const bool strictly_feasible = r.x.size() == sdp.num_vars() && lmi::MinEigenvalue(sdp, lmi::EvaluateSlack(sdp, r.x)) > 0;
    if (!strictly_feasible) break;
    MatrixXd Tr, Tr_inv;
    if (!ToIdentityP(L.problem.Value(L.P, r.x), &Tr, &Tr_inv)) break;
    const Eigen::VectorXd x = MapObserverPoint(L, r.x, Tr);
    for (auto& xc : centers) xc = MapObserverPoint(L, xc, Tr);
    c = Recoordinate(c, Tr, Tr_inv);
    L = CoordinateLmi(c);
    sdp = L.problem.ToSdp();
    if (k == 0) {
      // The first center: at mu with N mu = the start's gamma (>= the gap to
      // gamma_opt >= 0, N the barrier's dimension with the solver's box), not
      // the "most central" mu of the start, whose center has a far larger gamma
      // and takes stages to leave.
      so1.initial_mu = x[L.gamma.offset] / (sdp.TotalDim() + 2.0 * sdp.num_vars());
    } else if (r.dimacs.size() == 6) {
      so1.initial_mu = r.next_mu;  // centered: on along the path
    }  // else not centered yet: the same mu in the new coordinates
    const bool last = k == kMaxRecoordinations ||
                      (r.dimacs.size() == 6 && std::abs(r.dimacs[4]) < kRecoordinateGap);
    so1.max_stages = last ? so.max_stages : 1;
    so1.max_iterations = so.max_iterations - total.iterations;
    so1.time_limit_s = so.time_limit_s - total.time_s;
    // The path's end (gap below kRecoordinateGap, in coordinates where P = I at
    // the center) on the primal-dual path: a few Nesterov-Todd iterations from
    // the center replace the barrier stages whose Newton systems the conditioning
    // breaks (docs/benchmarks.md). A caller that counts stages keeps the barrier path.
    lmi::SdpSolverOptions end = so1;
    if (last && so.max_stages < 0) {
      end.algorithm = lmi::SdpAlgorithm::kPrimalDual;
      end.initial_mu = 0.0;
      end.gap_tol = std::min(so.gap_tol, kPathEndGapTol);
    }
    r = solver.Solve(sdp, end, x);
    AddSolveCounts(&total, r);
    if (!last && r.stage_x.size()) centers.push_back(r.stage_x.back());
    path_ended = last;
    if (last || r.status == lmi::SdpStatus::kInfeasible) break;
  }
  centers.insert(centers.end(), r.stage_x.begin(), r.stage_x.end());
  *final_coords = c;
  *final_sdp = sdp;
  return PathResult(r, total, std::move(centers), path_ended || r.status == lmi::SdpStatus::kInfeasible);
}

}  // namespace hinfdob::synth::internal
