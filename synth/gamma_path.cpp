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

void AddSolveCounts(lmi::SdpResult* total, const lmi::SdpResult& part) {
  total->iterations += part.iterations;
  total->phase1_iterations += part.phase1_iterations;
  total->stages += part.stages;
  total->time_s += part.time_s;
}

// The gamma solve of an observer form on a path that changes state coordinates:
// P has cond ~1e11 at the optimum in the balanced coordinates, the barrier
// Hessian (W (x) W terms) ~1e20, and Newton steps there are noise. After phase I
// and after every stage while the gap is large, the coordinates change to those
// where the center's P is I (Tr = chol(P)^-T) and the path goes on at the same
// mu (it is the same path). Result points are in the coordinates *final.
lmi::SdpResult ObserverGammaPath(const ObserverPlant& plant, const lmi::IpoptSdpSolver& solver,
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
    Eigen::LLT<MatrixXd> llt(L.problem.Value(L.P, r.x));
    if (llt.info() != Eigen::Success) break;
    const MatrixXd Lc = llt.matrixL();
    const MatrixXd Tr = Lc.transpose().triangularView<Eigen::Upper>().solve(MatrixXd::Identity(Lc.rows(), Lc.cols()));
    const Eigen::VectorXd x = MapObserverPoint(L, r.x, Tr);
    for (auto& xc : centers) xc = MapObserverPoint(L, xc, Tr);
    c = Recoordinate(c, Tr, Lc.transpose());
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
  // The last solve's result with the whole path's counts and centers.
  lmi::SdpResult out = r;
  if (!path_ended && r.status != lmi::SdpStatus::kInfeasible) {
    // Budget spent before the path's end: its points are feasible but not a
    // gamma_min (SynthesizeScaled refuses a result without DIMACS errors).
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
  centers.insert(centers.end(), r.stage_x.begin(), r.stage_x.end());
  out.stage_x = centers;
  *final_coords = c;
  *final_sdp = sdp;
  return out;
}

}  // namespace hinfdob::synth::internal
