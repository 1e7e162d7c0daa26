#include "synth/design.h"

#include <chrono>
#include <cstdio>
#include <future>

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
  if (design.analyze) d.analysis = Analyze(d.loops);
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
  d.status = DesignStatus::kOk;
  return d;
}

}  // namespace hinfdob::synth
