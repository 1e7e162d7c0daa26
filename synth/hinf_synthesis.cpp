#include "synth/synthesis_internal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <stdexcept>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

using namespace internal;

namespace {
using Clock = std::chrono::steady_clock;

SynthesisResult SynthesizeScaled(const GeneralizedPlant& gp, const SynthesisOptions& options);
}  // namespace

bool IsEstimationForm(const GeneralizedPlant& gp, std::string* why) {
  using Ch = PlantChannels;
  const auto& E = gp.estimation;
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (E.order() == 0 || E.inputs() != 4 || E.outputs() != 2) return fail("no estimation plant");
  const double scale = std::max(1.0, std::max(E.B.norm(), E.D.norm()));
  if (E.B.col(Ch::kDhat).norm() > kRankRelTol * scale) return fail("d_hat moves a state of the estimation plant");
  if (E.D.col(GeneralizedPlant::kUeKnown).norm() > kRankRelTol * scale)
    return fail("u_e reaches z or y_m directly (the plant is not strictly proper)");
  return true;
}

const char* ToString(SynthesisStatus s) {
  switch (s) {
    case SynthesisStatus::kNotRun: return "not_run";
    case SynthesisStatus::kVerified: return "verified";
    case SynthesisStatus::kFormulationInapplicable: return "formulation_inapplicable";
    case SynthesisStatus::kGammaSolveFailed: return "gamma_solve_failed";
    case SynthesisStatus::kReconstructionFailed: return "reconstruction_failed";
    case SynthesisStatus::kClosedLoopUnstable: return "closed_loop_unstable";
    case SynthesisStatus::kVerificationFailed: return "verification_failed";
    case SynthesisStatus::kTooLarge: return "too_large";
  }
  return "unknown";
}

std::optional<Formulation> ChooseFormulation(const GeneralizedPlant& gp, const SynthesisOptions& options,
                                             std::string* why) {
  const Formulation asked = options.formulation;
  std::string w;
  if (asked == Formulation::kChangeOfVariables) return Formulation::kChangeOfVariables;
  if (asked == Formulation::kEstimator || asked == Formulation::kAuto) {
    if (IsEstimationForm(gp, &w)) return Formulation::kEstimator;
    if (asked == Formulation::kEstimator) {
      if (why) *why = w;
      return std::nullopt;
    }
  }
  const bool oe = IsOutputEstimation(gp.P, kDobChannels, &w);
  if (why) *why = w;
  if (oe) return Formulation::kObserver;
  if (asked == Formulation::kObserver) return std::nullopt;
  return Formulation::kChangeOfVariables;
}

std::optional<double> EstimateSynthesisBytes(const GeneralizedPlant& gp, const SynthesisOptions& options) {
  const std::optional<Formulation> f = ChooseFormulation(gp, options, nullptr);
  if (!f) return std::nullopt;
  // The shapes of the bounded gamma LMIs (BuildObserverLmi, BuildSynthesisLmi):
  // their variables and dense blocks; the sparse entries are about 4n per
  // variable (a scalar of P enters a row and a column of P A and of P).
  double m = 0;
  std::vector<int> blocks;
  int n = 0;
  if (*f != Formulation::kChangeOfVariables) {
    const ObserverPlant op = ObserverPlantOf(gp, *f);
    n = static_cast<int>(op.P.order());
    const Channels& c = op.ch;
    m = n * (n + 1) / 2.0 + n * c.ny + c.nz * c.ny + 1;
    blocks = {2 * n + c.nw + c.nz, n, n + c.nz + c.ny, n + c.ny};
  } else {
    n = static_cast<int>(gp.P.order());
    const Channels& c = kDobChannels;
    m = n * (n + 1.0) + double(n) * n + n * c.ny + c.nu * n + c.nu * c.ny + 1;
    blocks = {4 * n + c.nw + c.nz, n, n, 2 * n + c.nu + c.ny};
  }
  return lmi::EstimateSolverBytes(m, blocks, 4.0 * n * m);
}

lmi::SdpProblem GammaSdp(const GeneralizedPlant& gp, Formulation formulation, int* gamma_index, bool bounded) {
  SynthesisOptions o;
  o.formulation = formulation;
  std::string why;
  const std::optional<Formulation> f = ChooseFormulation(gp, o, &why);
  if (!f) throw std::invalid_argument(std::string("formulation \"") + ToString(formulation) + "\" does not apply: " + why);
  const ScaledPlant sc = ScaleSignals(gp);
  const lft::StateSpace& P = sc.gp.P;
  if (*f != Formulation::kChangeOfVariables) {
    const ObserverPlant op = ObserverPlantOf(sc.gp, *f);
    ObserverLmi L = BuildObserverLmi(op.P, op.ch, std::nullopt, bounded);
    if (gamma_index) *gamma_index = L.gamma.offset;
    return L.problem.ToSdp();
  }
  SynthesisLmi L = BuildSynthesisLmi(P, kDobChannels, std::nullopt, bounded);
  if (gamma_index) *gamma_index = L.gamma.offset;
  return L.problem.ToSdp();
}

SynthesisResult SynthesizeDob(const GeneralizedPlant& gp_in, const SynthesisOptions& options) {
  const ScaledPlant sc = ScaleSignals(gp_in);
  SynthesisResult res = SynthesizeScaled(sc.gp, options);
  Unscale(sc, res.dob);
  return res;
}

namespace {
SynthesisResult SynthesizeScaled(const GeneralizedPlant& gp, const SynthesisOptions& options) {
  using Ch = PlantChannels;
  SynthesisResult res;
  const auto t0 = Clock::now();
  const PlantParts s = Split(gp.P, kDobChannels);
  const lmi::IpoptSdpSolver solver;
  const lmi::SdpSolverOptions so = SolverOptions(options);
  const lft::StateSpace& P = gp.P;
  std::string why;
  const std::optional<Formulation> chosen = ChooseFormulation(gp, options, &why);
  if (!chosen) {
    res.status = SynthesisStatus::kFormulationInapplicable;
    res.message = std::string("formulation \"") + ToString(options.formulation) + "\" does not apply: " + why;
    return res;
  }
  res.formulation = *chosen;
  // The size check comes before anything is built for the solves.
  const double need = *EstimateSynthesisBytes(gp, options);
  if (need > so.memory_limit_bytes) {
    res.status = SynthesisStatus::kTooLarge;
    res.message = std::string("the ") + ToString(res.formulation) + " LMI of a generalized plant of order " +
                  std::to_string(P.order()) + " needs about " + lmi::FormatBytes(need) +
                  " for its SDP, above the limit of " + lmi::FormatBytes(so.memory_limit_bytes) +
                  " (synthesis.memory_limit_mib)";
    return res;
  }
  const FormulationSolver f = res.formulation == Formulation::kChangeOfVariables
                            ? ChangeOfVariablesFormulation(P, s, solver, so)
                            : ObserverFormulation(ObserverPlantOf(gp, res.formulation), solver, so);

  // Lower bound, valid for every causal DOB: the finite-horizon zero-output
  // disturbance (lower_bound.h). Only y_m is nulled: u_e = -C y_m then vanishes
  // with it (d_hat = 0), which the certificate's simulation checks. The duals
  // of the LMIs of P have no interior (P21 has normal rank 1) and certify
  // nothing; the estimator LMI's dual is not used. The pointwise bound is the
  // fallback. It needs nothing from the solves, so it runs on a second thread
  // while they do (dense Eigen only: no BLAS or Ipopt state shared with them;
  // the same numbers whatever the timing).
  struct LowerBound {
    ZeroOutputBound certificate;
    double gamma = -1.0;
    std::string method;
  };
  std::future<LowerBound> lower_bound;
  if (options.lower_bound_max_horizon == 0) {
    res.lower_bound.why = "not asked for (synthesis.lower_bound_max_horizon = 0)";  // gamma_lower_bound stays empty
  } else {
    ZeroOutputOptions lbo;
    lbo.max_horizon = options.lower_bound_max_horizon;
    lbo.initial_horizon = std::min(lbo.initial_horizon, lbo.max_horizon);
    lower_bound = std::async(std::launch::async, [&P, lbo] {
      LowerBound b;
      b.certificate = ZeroOutputLowerBound(P, kDobChannels, {Ch::kYm - Ch::nz}, lbo);
      if (b.certificate.ok) {
        b.gamma = b.certificate.gamma;
        b.method = "finite_horizon_zero_output";
      } else {
        b.gamma = PointwiseLowerBound(P, kDobChannels);
        b.method = "pointwise_parrott";
      }
      return b;
    });
  }

  // 1. gamma_min.
  lmi::SdpProblem gamma_sdp;
  res.gamma_solve = f.solve_gamma(&gamma_sdp);
  // gamma_min must come from the end of the barrier path (a centered primal-dual
  // pair, dimacs filled in); a solve that never centered (iteration or time
  // limit) gives a feasible but far-from-optimal gamma and is refused. Whether
  // the pair met the solver's accuracy is reported as gamma_min_certified.
  const auto st0 = res.gamma_solve.status;
  res.gamma_min_certified = st0 == lmi::SdpStatus::kOptimal || st0 == lmi::SdpStatus::kInaccurate;
  if (res.gamma_solve.dimacs.size() != 6 || !PrimalUsable(gamma_sdp, res.gamma_solve)) {
    res.status = SynthesisStatus::kGammaSolveFailed;
    res.message = "gamma minimization failed: " + Describe(res.gamma_solve);
    return res;
  }
  // The lowest strictly feasible gamma the path reached (a stalled path can end
  // below its best certified pair; any feasible point is an upper bound, and the
  // verification below is independent).
  Eigen::VectorXd xg = res.gamma_solve.x;
  const Eigen::VectorXd& xl = res.gamma_solve.x_lowest;
  if (xl.size() == xg.size() && xl[f.gamma_offset] < xg[f.gamma_offset]) {
    lmi::SdpResult probe;
    probe.x = xl;
    if (PrimalUsable(gamma_sdp, probe)) xg = xl;
  }
  res.gamma_min_lmi = xg[f.gamma_offset];
  // The lower bound (started above, on its own thread) is collected at the end.

  // 2. Conditioning at gamma = (1 + backoff) gamma_min, then 3. reconstruction and verification.
  double backoff = options.backoff;
  for (int attempt = 0; attempt <= kMaxRetries; ++attempt, backoff = std::max(10.0 * backoff, 1e-4)) {
    res.retries = attempt;
    Controller ctl;
    double gamma_used = res.gamma_min_lmi;
    if (backoff > 0.0) {
      gamma_used = res.gamma_min_lmi * (1.0 + backoff);
      // Start from the first point of the gamma path with gamma below gamma_min +
      // backoff / 2: strictly feasible at gamma_used with margin and a center of
      // the path rather than its end.
      Eigen::VectorXd x1 = xg;
      for (const auto& xs : res.gamma_solve.stage_x)
        if (xs[f.gamma_offset] <= res.gamma_min_lmi * (1.0 + 0.5 * backoff)) {
          x1 = xs;
          break;
        }
      ctl = f.condition(gamma_used, x1.head(f.gamma_offset), &res.conditioning_solve);
    }
    if (!ctl.ok) {
      // backoff 0, or every conditioning solve failed: the gamma_min point itself.
      ctl = f.at_min(xg);
      gamma_used = res.gamma_min_lmi;
    }
    ctl.cond.backoff = gamma_used / res.gamma_min_lmi - 1.0;
    if (!ctl.ok) {
      res.status = SynthesisStatus::kReconstructionFailed;
      res.message = "controller reconstruction failed: " + ctl.why;
      continue;
    }
    const auto tv = Clock::now();
    const lft::StateSpace cl = lft::LftLower(P, ctl.K);
    const double rho = lft::SpectralRadius(cl);
    const lft::HinfNormResult hn = lft::HinfNorm(cl);
    res.time_verify_s += std::chrono::duration<double>(Clock::now() - tv).count();
    res.dob = ctl.K;
    res.conditioning = ctl.cond;
    res.loop_shift_rcond = ctl.shift_rcond;
    res.gamma_lmi = gamma_used;
    res.gamma = hn.value;
    res.gamma_peak_w = hn.peak_w;
    res.closed_loop_spectral_radius = rho;
    res.closed_loop_stable = rho < 1.0;
    char buf[256];
    if (!res.closed_loop_stable) {
      std::snprintf(buf, sizeof buf, "closed loop unstable (spectral radius %.6g) at backoff %.3g", rho,
                    ctl.cond.backoff);
      res.status = SynthesisStatus::kClosedLoopUnstable;
      res.message = buf;
      continue;
    }
    if (hn.value > gamma_used * (1.0 + options.verify_tolerance)) {
      std::snprintf(buf, sizeof buf, "verified norm %.8g exceeds the LMI's gamma %.8g (backoff %.3g)", hn.value,
                    gamma_used, ctl.cond.backoff);
      res.status = SynthesisStatus::kVerificationFailed;
      res.message = buf;
      continue;
    }
    res.status = SynthesisStatus::kVerified;
    res.message = "verified";
    break;
  }
  // The solve time is the wall time without verification and without waiting for the lower bound.
  res.time_solve_s = std::chrono::duration<double>(Clock::now() - t0).count() - res.time_verify_s;
  if (lower_bound.valid()) {
    LowerBound b = lower_bound.get();
    res.lower_bound = std::move(b.certificate);
    if (b.gamma > 0) res.gamma_lower_bound = b.gamma;
    res.gamma_lower_bound_method = b.method;
  }
  return res;
}
}  // namespace

PointVerification VerifyObserverPoint(const GeneralizedPlant& gp, const Eigen::VectorXd& x,
                                      Formulation formulation) {
  PointVerification v;
  const ScaledPlant sc = ScaleSignals(gp);
  const ObserverPlant op = ObserverPlantOf(sc.gp, formulation);
  const ObserverLmi L = BuildObserverLmi(op.P, op.ch, std::nullopt, false);
  if (x.size() != L.problem.num_scalars()) {
    v.why = "point has " + std::to_string(x.size()) + " entries, the LMI " + std::to_string(L.problem.num_scalars());
    return v;
  }
  Controller c = ReconstructObserver(L, x, Split(op.P, op.ch), gp.P.Ts, op.known_input);
  v.gamma_lmi = x[L.gamma.offset];
  v.conditioning = c.cond;
  if (!c.ok) {
    v.why = c.why;
    return v;
  }
  Unscale(sc, c.K);
  v.dob = c.K;
  const lft::StateSpace cl = lft::LftLower(gp.P, v.dob);
  v.spectral_radius = lft::SpectralRadius(cl);
  v.gamma = lft::HinfNorm(cl).value;
  v.ok = v.spectral_radius < 1.0;
  if (!v.ok) v.why = "closed loop unstable";
  return v;
}

}  // namespace hinfdob::synth
