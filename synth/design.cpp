#include "synth/design.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

namespace {
double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

const char* ToString(DesignStatus s) {
  switch (s) {
    case DesignStatus::kNotRun: return "not_run";
    case DesignStatus::kOk: return "ok";
    case DesignStatus::kNotStabilizable: return "not_stabilizable";
    case DesignStatus::kNotDetectable: return "not_detectable";
    case DesignStatus::kSynthesisFailed: return "synthesis_failed";
    case DesignStatus::kFloat32Rejected: return "float32_rejected";
    case DesignStatus::kTooLarge: return "too_large";
  }
  return "unknown";
}

DobSize SizeOf(const lft::StateSpace& dob) {
  DobSize z;
  for (const auto& p : lft::Poles(dob))
    z.fastest_pole_rad_s =
        std::max(z.fastest_pole_rad_s,
                 std::abs(lft::Complex(std::log(std::max(std::abs(p), 1e-300)), std::arg(p))) / dob.Ts);
  z.spectral_radius = lft::SpectralRadius(dob);
  z.peak_gain = lft::HinfNorm(dob).value;
  return z;
}

DesignWarnings AnalysisWarnings(const DobAnalysis& a) {
  DesignWarnings w;
  char b[240];
  const EstimationBandwidth& bw = a.bandwidth;
  if (std::isfinite(bw.dc_gain_db) && std::abs(bw.dc_gain_db) > kWarnDcBiasDb) {
    std::snprintf(b, sizeof b,
                  "d_hat is biased at DC: |d -> d_hat| = %.2f dB (%.0f %% of a constant disturbance is estimated); "
                  "give Wd a pole nearer z = 1",
                  bw.dc_gain_db, 100.0 * std::pow(10.0, bw.dc_gain_db / 20.0));
    w.push_back({"dc_bias", b, bw.dc_gain_db});
  }
  const lft::LoopMargins& m = a.with_dob;
  const double gm = std::abs(m.gain_margin_db);
  if (std::isfinite(gm) && gm < kWarnGainMarginDb) {
    std::snprintf(b, sizeof b, "gain margin with the DOB is %.2f dB (baseline %.2f dB), below %.0f dB", gm,
                  std::abs(a.baseline.gain_margin_db), kWarnGainMarginDb);
    w.push_back({"low_gain_margin", b, gm});
  }
  if (std::isfinite(m.phase_margin_deg) && m.phase_margin_deg < kWarnPhaseMarginDeg) {
    std::snprintf(b, sizeof b, "phase margin with the DOB is %.1f deg (baseline %.1f deg), below %.0f deg",
                  m.phase_margin_deg, a.baseline.phase_margin_deg, kWarnPhaseMarginDeg);
    w.push_back({"low_phase_margin", b, m.phase_margin_deg});
  }
  if (a.baseline.disk.alpha > 0 && m.disk.alpha < kWarnDiskMarginFraction * a.baseline.disk.alpha) {
    std::snprintf(b, sizeof b, "disk margin with the DOB is alpha %.3f, less than half of the baseline's %.3f",
                  m.disk.alpha, a.baseline.disk.alpha);
    w.push_back({"disk_margin_drop", b, m.disk.alpha});
  }
  return w;
}

NoiseScaleSearch FindNoiseScale(const DobModels& models, const SynthesisOptions& options, double target_hz) {
  NoiseScaleSearch r;
  SynthesisOptions o = options;
  o.lower_bound_max_horizon = 0;
  o.target_bandwidth_hz = 0.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // bandwidth of the verified DOB at factor k (NaN: no verified DOB or no -3 dB point)
  auto bw = [&](double k) {
    DobModels m = models;
    m.noise_weight.C *= k;
    m.noise_weight.D *= k;
    ++r.syntheses;
    const DobDesign d = DesignDob(m, o);
    return d.ok() && std::isfinite(d.analysis.bandwidth.bw_3db_hz) ? d.analysis.bandwidth.bw_3db_hz : nan;
  };
  double k_lo = 1.0, f_lo = bw(1.0);  // bandwidth above the target at k_lo, below it at k_hi
  double k_hi = k_lo, f_hi = f_lo;
  if (std::abs(f_lo / target_hz - 1.0) <= kBandwidthTargetTol) {
    r.ok = true, r.factor = 1.0, r.achieved_hz = f_lo;
    return r;
  }
  double lowest = f_lo, highest = f_lo;
  auto note = [&](double f) {
    if (std::isfinite(f)) lowest = std::isfinite(lowest) ? std::min(lowest, f) : f, highest = std::isfinite(highest) ? std::max(highest, f) : f;
  };
  if (std::isfinite(f_lo) && f_lo > target_hz) {  // too fast: raise k
    while (std::isfinite(f_hi) && f_hi > target_hz && k_hi < kMaxNoiseScale && r.syntheses < kMaxBandwidthSyntheses) {
      k_lo = k_hi, f_lo = f_hi;
      k_hi = std::min(kMaxNoiseScale, k_hi * kBandwidthBracketStep);
      f_hi = bw(k_hi);
      note(f_hi);
    }
  } else {  // too slow (or no -3 dB point): lower k
    while (!(std::isfinite(f_lo) && f_lo > target_hz) && k_lo > kMinNoiseScale && r.syntheses < kMaxBandwidthSyntheses) {
      k_hi = k_lo, f_hi = f_lo;
      k_lo = std::max(kMinNoiseScale, k_lo / kBandwidthBracketStep);
      f_lo = bw(k_lo);
      note(f_lo);
    }
  }
  r.reachable_low_hz = lowest;
  r.reachable_high_hz = highest;
  if (!(std::isfinite(f_lo) && f_lo > target_hz && (!std::isfinite(f_hi) || f_hi <= target_hz) && k_lo < k_hi)) {
    char b[240];
    std::snprintf(b, sizeof b,
                  "synthesis.target_bandwidth_hz %g Hz is not reachable by scaling the noise weight within [%g, %g]: "
                  "the verified DOBs' -3 dB bandwidths reached %.4g to %.4g Hz",
                  target_hz, kMinNoiseScale, kMaxNoiseScale, lowest, highest);
    r.message = b;
    return r;
  }
  // bisection in log k; a trial without a -3 dB point counts as too slow
  while (r.syntheses < kMaxBandwidthSyntheses) {
    const double k = std::sqrt(k_lo * k_hi), f = bw(k);
    if (std::isfinite(f) && std::abs(f / target_hz - 1.0) <= kBandwidthTargetTol) {
      r.ok = true, r.factor = k, r.achieved_hz = f;
      return r;
    }
    if (std::isfinite(f) && f > target_hz)
      k_lo = k;
    else
      k_hi = k;
  }
  r.message = "synthesis.target_bandwidth_hz: no factor within 2 % after " + std::to_string(r.syntheses) + " syntheses";
  return r;
}

DobDesign DesignDob(const DobModels& models, const SynthesisOptions& options, const DesignOptions& design) {
  DobDesign d;
  const auto t0 = std::chrono::steady_clock::now();
  d.gp = BuildGeneralizedPlant(models);
  d.plant_s = Since(t0);
  if (!d.gp.checks.stabilizable || !d.gp.checks.detectable) {
    d.status = !d.gp.checks.stabilizable ? DesignStatus::kNotStabilizable : DesignStatus::kNotDetectable;
    d.message = std::string("the generalized plant is not ") +
                (!d.gp.checks.stabilizable ? "stabilizable from d_hat" : "detectable from [u_e, y_m]");
    return d;
  }
  d.synthesis = SynthesizeDob(d.gp, options);
  if (d.synthesis.status == SynthesisStatus::kTooLarge) {
    d.status = DesignStatus::kTooLarge;
    d.message = d.synthesis.message;
    return d;
  }
  if (!d.synthesis.ok()) {
    d.status = DesignStatus::kSynthesisFailed;
    d.message = "synthesis failed: " + d.synthesis.message;
    return d;
  }
  const SynthesisResult& r = d.synthesis;
  if (!(r.gamma > 0.0) || !std::isfinite(r.gamma)) {
    char b[240];
    std::snprintf(b, sizeof b,
                  "synthesis failed: the verified closed-loop norm is %g, not a positive number: the generalized plant "
                  "lost its channels to rounding (check the weights' scaling: gains of 1e8 against zeros near z = 1)",
                  r.gamma);
    d.status = DesignStatus::kSynthesisFailed;
    d.message = b;
    return d;
  }
  d.parts = SplitDob(r.dob);
  d.gamma_baseline =
      lft::HinfNorm(lft::Select(d.gp.P, {PlantChannels::kZ}, {PlantChannels::kNoise, PlantChannels::kDisturbance}))
          .value;
  d.modal = lft::ModalForm(r.dob);
  // The float32 check (a closed-loop H-inf norm) runs beside the analysis.
  const auto ta = std::chrono::steady_clock::now();
  std::future<Float32Check> f32 =
      std::async(std::launch::async, [&d, &r] { return CheckFloat32(d.gp, d.modal.ss, r.gamma); });
  d.loops = BuildDobLoops(models, r.dob);
  if (design.analyze) {
    d.analysis = Analyze(d.loops);
    d.warnings = AnalysisWarnings(d.analysis);
    d.analyzed = true;
  }
  d.size = SizeOf(r.dob);
  d.float32 = f32.get();
  d.analysis_s = Since(ta);
  if (!d.float32.Accepted()) {
    char b[200];
    std::snprintf(b, sizeof b, "synthesis failed: the float32-rounded DOB %s (gamma %.6g vs %.6g)",
                  d.float32.stable ? "loses more than 1% of gamma" : "destabilizes the loop", d.float32.gamma, r.gamma);
    d.status = DesignStatus::kFloat32Rejected;
    d.message = b;
    return d;
  }
  if (design.header) d.header = PlanHeader(*design.header, models.plant.Ts, d.modal, r.dob, d.parts);
  if (design.robustness) d.robust_hinf = AnalyzeLoopRobustness(models.plant, models.baseline, &r.dob, *design.robustness);
  d.status = DesignStatus::kOk;
  return d;
}

}  // namespace hinfdob::synth
