// hinfdob synth: the DOB, its header, result.json and plots.
#include "io/cli/commands.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "io/codegen/c_header.h"
#include "io/format/result.h"
#include "io/format/spec.h"
#include "io/format/staged_dir.h"
#include "io/report/bode.h"
#include "io/report/report.h"
#include "io/report/report_sections.h"
#include "synth/design.h"
#include "synth/robustness.h"

namespace hinfdob::cli {

int RunSynth(const std::string& spec_path, const std::string& out_dir, bool as_json, bool trace, bool strict) {
  using namespace hinfdob;
  const auto t0 = std::chrono::steady_clock::now();
  io::Timing timing;
  io::Spec spec = io::ParseSpecFile(spec_path);
  spec.synthesis.trace = trace;
  io::StagedDir out(out_dir, {spec_path});  // the folder is checked and locked before any work
  timing.parse_s = Since(t0);
  // A bandwidth target: the noise weight scaled first (the scaled weight is the one
  // result.json's discrete_models and the design use).
  std::optional<synth::NoiseScaleSearch> search;
  if (spec.synthesis.target_bandwidth_hz > 0) {
    search = synth::FindNoiseScale(spec.Models(), spec.synthesis, spec.synthesis.target_bandwidth_hz);
    if (!search->ok) {
      std::cerr << "hinfdob: " << spec_path << ": " << search->message << "\n";
      return kExitUnsolved;
    }
    spec.noise_weight.ss.C *= search->factor;
    spec.noise_weight.ss.D *= search->factor;
    spec.noise_weight.zpk.gain *= search->factor;
  }
  synth::DesignOptions design;
  design.robustness = spec.uncertainty;  // robust.hinf, for `check`
  design.header = spec.export_options;
  const synth::DobDesign d = synth::DesignDob(spec.Models(), spec.synthesis, design);
  const synth::SynthesisResult& r = d.synthesis;
  timing.plant_s = d.plant_s;
  timing.solve_s = r.time_solve_s;
  timing.verify_s = r.time_verify_s;
  timing.lower_bound_s = r.lower_bound.time_s;
  timing.analysis_s = d.analysis_s;
  if (d.status == synth::DesignStatus::kTooLarge) throw io::InputError(spec_path + ": " + d.message);
  if (!d.ok()) {
    const bool plant = d.status == synth::DesignStatus::kNotStabilizable || d.status == synth::DesignStatus::kNotDetectable;
    std::cerr << "hinfdob: " << (plant ? spec_path + ": " : std::string()) << d.message << "\n";
    return kExitUnsolved;
  }
  const synth::DobParts& parts = d.parts;
  const double gamma_baseline = d.gamma_baseline;
  const synth::Float32Check& f32 = d.float32;
  const synth::DobLoops& loops = d.loops;
  const synth::DobAnalysis& an = d.analysis;
  // Every exported coefficient was checked with the design, before anything is written.
  const synth::HeaderPlan& plan = *d.header;
  const synth::DesignWarnings warnings = io::AllWarnings(d, &plan);
  if (strict && !warnings.empty()) {
    for (const auto& w : warnings) std::cerr << "hinfdob: warning [" << w.code << "]: " << w.message << "\n";
    std::cerr << "hinfdob: --strict: " << warnings.size() << " warning" << (warnings.size() > 1 ? "s" : "")
              << " raised; nothing written\n";
    return kExitUnsolved;
  }
  timing.total_s = Since(t0);
  nlohmann::json j = io::ResultJson(spec, d, &plan, timing);
  if (search)
    j["bandwidth_target"] = {{"target_hz", spec.synthesis.target_bandwidth_hz},
                             {"noise_weight_factor", search->factor},
                             {"achieved_hz", d.analysis.bandwidth.bw_3db_hz},
                             {"syntheses", search->syntheses + 1}};
  const auto figures = io::DesignFigures(loops, r.dob, an, spec.name);
  io::WriteFigures(out, "plots", figures);
  out.WriteText("result.json", j.dump(2) + "\n");
  bool no_library = false;
  out.WriteText("report.html",
                io::ReportHtml(io::SingleReport(spec.name, io::SynthSection(j, figures, spec_path)), &no_library));
  if (r.lower_bound.ok) out.WriteText("lower_bound.csv", io::LowerBoundCsv(r.lower_bound));
  out.WriteText(spec.name + "_dob.h", io::GenerateHeader(spec, plan, r.gamma, f32));
  if (spec.export_options.source_file) out.WriteText(spec.name + "_dob.c", io::GenerateSource(spec));
  if (spec.export_options.double_precision) {
    out.WriteText(spec.name + "_dob_f64.h", io::GenerateHeader(spec, plan, r.gamma, f32, true));
    if (spec.export_options.source_file) out.WriteText(spec.name + "_dob_f64.c", io::GenerateSource(spec, true));
  }
  out.Commit();
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("synthesized the H-inf DOB of '%s' (order %d)\n", spec.name.c_str(), static_cast<int>(r.dob.order()));
  std::printf("  gamma (verified)     %.6f  at %.4g rad/s   [baseline D = 0: %.4f]\n", r.gamma, r.gamma_peak_w,
              gamma_baseline);
  std::printf("  gamma (LMI)          %.6f  (gamma_min %.6f, backoff %.3g)\n", r.gamma_lmi, r.gamma_min_lmi,
              r.conditioning.backoff);
  if (r.lower_bound.ok && r.gamma_lower_bound)
    std::printf("  lower bound          %.7f  (every causal DOB: a %d-sample disturbance that keeps u_e, y_m at\n"
                "                       zero, residual %.1e; within %.2g of gamma, in %s/lower_bound.csv)\n",
                *r.gamma_lower_bound, r.lower_bound.horizon, r.lower_bound.residual,
                r.gamma / *r.gamma_lower_bound - 1.0, out_dir.c_str());
  else if (r.gamma_lower_bound)
    std::printf("  lower bound          %.6f  (pointwise bound only: %s)\n", *r.gamma_lower_bound,
                r.lower_bound.why.c_str());
  else
    std::printf("  lower bound          none certified\n");
  std::printf("  closed loop          %s, spectral radius %.6f (the Wd pole stays)\n",
              r.closed_loop_stable ? "stable" : "UNSTABLE", r.closed_loop_spectral_radius);
  if (r.formulation != synth::Formulation::kChangeOfVariables)
    std::printf("  conditioning         %s LMI: cond(P) %.2g, |L| %.3g, |M| %.3g\n", synth::ToString(r.formulation),
                r.conditioning.cond_P, r.conditioning.norm_L, r.conditioning.norm_M);
  else
    std::printf("  conditioning         cond(X) %.2g, cond(Y) %.2g, cond(I-XY) %.2g, kappa %.4g\n",
                r.conditioning.cond_X, r.conditioning.cond_Y, r.conditioning.cond_I_minus_XY, r.conditioning.kappa);
  std::printf("  parts                D1 %s, D2 %s, Q %s, Gn^-1 %s\n", parts.D1.stable ? "stable" : "unstable",
              parts.D2.stable ? "stable" : "unstable", parts.Q.stable ? "stable" : "unstable",
              !parts.Gn_inv.proper ? "improper" : parts.Gn_inv.stable ? "stable" : "unstable");
  std::printf("  time                 %.2f s (parse %.3f, plant %.3f, solve %.2f, verify %.3f, lower bound %.2f on a\n"
              "                       second thread, float32 check + analysis %.2f)\n",
              timing.total_s, timing.parse_s, timing.plant_s, timing.solve_s, timing.verify_s, timing.lower_bound_s,
              timing.analysis_s);
  std::printf("  float32              %s, gamma %.6f (%.2g relative change)\n", f32.stable ? "stable" : "UNSTABLE",
              f32.gamma, f32.gamma_rel_change);
  PrintAnalysis(an);
  if (search)
    std::printf("  bandwidth target     %.4g Hz: noise weight x %.4g gives %.4g Hz (%d syntheses)\n",
                spec.synthesis.target_bandwidth_hz, search->factor, an.bandwidth.bw_3db_hz, search->syntheses + 1);
  for (const auto& w : warnings) std::printf("  warning              [%s] %s\n", w.code.c_str(), w.message.c_str());
  std::printf("  wrote                %s/report.html, %s/result.json, %s/%s_dob.h, %s/plots/ (CSV + SVG)\n",
              out_dir.c_str(), out_dir.c_str(), out_dir.c_str(), spec.name.c_str(), out_dir.c_str());
  if (no_library)
    std::printf("  note                 report.html has no figures: dygraphs not found (apt install libjs-dygraphs)\n");
  return kExitOk;
}

}  // namespace hinfdob::cli
