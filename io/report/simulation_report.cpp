#include "io/report/simulation_report.h"

#include <cmath>
#include <cstdio>

#include "io/format/json_path.h"
#include "io/report/plot.h"

namespace hinfdob::io {

namespace {
using nlohmann::json;

double Ratio(double a, double b) { return std::abs(b) > 0 ? std::abs(a) / std::abs(b) : INFINITY; }

json RatiosJson(const Ratios& r) {
  return {{"max_pos", FiniteOrNull(r.pos)}, {"max_neg", FiniteOrNull(r.neg)}, {"mean_abs", FiniteOrNull(r.mean)}};
}

std::string F(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}
}  // namespace

json StageJson(const synth::StageMetrics& m) {
  return {{"mean_abs_error", m.mean_abs_error}, {"max_neg_error", m.max_neg_error},
          {"max_pos_error", m.max_pos_error},   {"stage_start_s", m.start_s},
          {"stage_end_s", m.end_s},             {"settled", m.settled},
          {"quiet_u_e_rms", m.quiet_u_e_rms}};
}

Ratios Improvement(const synth::StageMetrics& ref, const synth::StageMetrics& b) {
  return {Ratio(ref.max_pos_error, b.max_pos_error), Ratio(ref.max_neg_error, b.max_neg_error),
          Ratio(ref.mean_abs_error, b.mean_abs_error)};
}

json SimulationJson(const synth::SimulationResult& r, const synth::SimulationOptions& o) {
  json sc = json::object();
  for (const auto& s : r.scenarios) {
    sc[s.name] = {{"wind_on_s", s.wind_on_s},
                  {"wind_off_s", s.wind_off_s},
                  {"baseline", StageJson(s.m_baseline)},
                  {"conventional", StageJson(s.m_conventional)},
                  {"hinf", StageJson(s.m_hinf)},
                  {"ratios",
                   {{"hinf_vs_baseline", RatiosJson(Improvement(s.m_baseline, s.m_hinf))},
                    {"conventional_vs_baseline", RatiosJson(Improvement(s.m_baseline, s.m_conventional))},
                    {"hinf_vs_conventional", RatiosJson(Improvement(s.m_conventional, s.m_hinf))}}}};
  }
  const auto& c = r.conventional;
  return {{"scenarios", sc},
          {"conventional_dob",
           {{"nominal_model", c.integrator ? "k / (s (T s + 1))" : "k / (T s + 1)"},
            {"k", c.k},
            {"T_s", c.T},
            {"tau_s", c.tau},
            {"tau_steps", c.tau_steps},
            {"tuning", synth::ToString(c.rule)},
            {"tuning_result", c.message},
            {"required_disk_alpha", c.rule == synth::ConventionalTuning::kDiskMargin ? json(r.requirement.min_disk_alpha)
                                                                                      : json(nullptr)},
            {"required_max_noise_gain", c.rule == synth::ConventionalTuning::kPaper
                                            ? json(r.requirement.max_noise_gain)
                                            : json(nullptr)},
            {"hover_disk_alpha", c.margins.disk.alpha},
            {"hover_phase_margin_deg", FiniteOrNull(c.margins.phase_margin_deg)}}},
          {"hover_loop",
           {{"baseline_spectral_radius", r.baseline_hover_spectral_radius},
            {"conventional_spectral_radius", r.conventional_hover_spectral_radius},
            {"hinf_spectral_radius", r.hinf_hover_spectral_radius},
            {"hinf_disk_alpha", r.hinf_hover_margins.disk.alpha},
            {"baseline_disk_alpha", r.baseline_hover_margins.disk.alpha},
            {"noise_to_u_e_gain",
             {{"baseline", FiniteOrNull(r.baseline_noise_gain)},
              {"conventional", FiniteOrNull(r.conventional_noise_gain)},
              {"hinf", FiniteOrNull(r.hinf_noise_gain)}}}}},
          {"true_plant", r.on_true_plant},
          {"options",
           {{"position_gain", o.position_gain},
            {"wind_amplitude", o.wind_amplitude},
            {"noise_std", o.noise_std},
            {"seed", o.seed},
            {"actuator_limit", o.actuator_limit > 0 ? nlohmann::json(o.actuator_limit) : nlohmann::json(nullptr)},
            {"constant_duration_s", o.constant_duration_s},
            {"periodic_half_period_s", o.periodic_half_period_s},
            {"periodic_cycles", o.periodic_cycles}}},
          {"paper",
           {{"hinf_vs_baseline_constant", RatiosJson(kPaperHinfVsBaselineConstant)},
            {"hinf_vs_baseline_periodic", RatiosJson(kPaperHinfVsBaselinePeriodic)}}}};
}

std::string SimulationTables(const synth::SimulationResult& r, const synth::SimulationOptions& o) {
  std::string s;
  char buf[256];
  for (const auto& sc : r.scenarios) {
    const bool constant = sc.name == "constant";
    std::snprintf(buf, sizeof buf, "\n%s wind (%s), amplitude %g, noise %g m/s, seed %lld\n",
                  constant ? "Constant" : "Periodic",
                  constant ? (F("%g s on", o.constant_duration_s)).c_str()
                           : (F("%g s on/off", o.periodic_half_period_s) + ", " + std::to_string(o.periodic_cycles) +
                              " cycles")
                                 .c_str(),
                  o.wind_amplitude, o.noise_std, o.seed);
    s += buf;
    if (o.actuator_limit > 0)
      s += F("  actuator limited to +-%g", o.actuator_limit) +
           "; the DOBs are updated with the applied command (two-phase form)\n";
    std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", "", "baseline", "conventional [18]", "H-inf DOB");
    s += buf;
    const synth::StageMetrics* m[3] = {&sc.m_baseline, &sc.m_conventional, &sc.m_hinf};
    auto row = [&](const char* label, auto get, const char* fmt) {
      std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", label, F(fmt, get(*m[0])).c_str(),
                    F(fmt, get(*m[1])).c_str(), F(fmt, get(*m[2])).c_str());
      s += buf;
    };
    std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", "stage (s)",
                  (F("%.1f", m[0]->start_s) + "-" + F("%.1f", m[0]->end_s) + (m[0]->settled ? "" : "*")).c_str(),
                  (F("%.1f", m[1]->start_s) + "-" + F("%.1f", m[1]->end_s) + (m[1]->settled ? "" : "*")).c_str(),
                  (F("%.1f", m[2]->start_s) + "-" + F("%.1f", m[2]->end_s) + (m[2]->settled ? "" : "*")).c_str());
    s += buf;
    row("mean |error| (m)", [](const synth::StageMetrics& x) { return x.mean_abs_error; }, "%.4f");
    row("max position neg (m)", [](const synth::StageMetrics& x) { return x.max_neg_error; }, "%.4f");
    row("max position pos (m)", [](const synth::StageMetrics& x) { return x.max_pos_error; }, "%.4f");
    row("u_e RMS, no wind", [](const synth::StageMetrics& x) { return x.quiet_u_e_rms; }, "%.3g");
    std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", "u_e RMS, noise (H2)",
                  F("%.3g", r.baseline_noise_gain * o.noise_std).c_str(),
                  F("%.3g", r.conventional_noise_gain * o.noise_std).c_str(),
                  F("%.3g", r.hinf_noise_gain * o.noise_std).c_str());
    s += buf;
    auto ratio_row = [&](const char* label, const Ratios& a) {
      std::snprintf(buf, sizeof buf, "  %-40s %6.2f %6.2f %6.2f\n", label, a.pos, a.neg, a.mean);
      s += buf;
    };
    s += "  improvement (max pos, max neg, mean)\n";
    ratio_row("    H-inf vs baseline", Improvement(sc.m_baseline, sc.m_hinf));
    ratio_row("    H-inf vs baseline, paper (Table II)",
              constant ? kPaperHinfVsBaselineConstant : kPaperHinfVsBaselinePeriodic);
    ratio_row("    conventional vs baseline", Improvement(sc.m_baseline, sc.m_conventional));
    ratio_row("    H-inf vs conventional", Improvement(sc.m_conventional, sc.m_hinf));
  }
  const auto& c = r.conventional;
  std::snprintf(buf, sizeof buf,
                "\nconventional DOB [18]: Gn = %.4g / (s (%.4g s + 1)), Q = 1/((tau s)^2 + 2 tau s + 1), tau = %.4g s, "
                "hover disk margin %.3f\n",
                c.k, c.T, c.tau, c.margins.disk.alpha);
  s += buf;
  s += "  tuning '" + std::string(synth::ToString(c.rule)) + "': " + c.message + "\n";
  if (r.on_true_plant)
    s += "  both DOBs were designed for the spec's plant and run here on the true plant\n";
  s += "(* = not settled within the run)\n";
  return s;
}

void WriteSimulation(const StagedDir& out, const synth::SimulationResult& r, const synth::SimulationOptions& o) {
  out.WriteText("simulation.json", SimulationJson(r, o).dump(2) + "\n");
  Figure pe{"Hover position error in wind (cf. paper Fig. 14)", "time (s)", false, {}, 1000, 0};
  Figure dh{"Disturbance estimate against the true wind force (cf. paper Fig. 15)", "time (s)", false, {}, 1000, 0};
  for (const auto& s : r.scenarios) {
    std::string csv = "t_s,d,n,x_baseline,x_conventional,x_hinf,d_hat_conventional,d_hat_hinf,u_e_baseline,"
                      "u_e_conventional,u_e_hinf\n";
    char buf[320];
    for (size_t k = 0; k < s.t.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t[k], s.d[k],
                    s.n[k], s.baseline.x[k], s.conventional.x[k], s.hinf.x[k], s.conventional.d_hat[k],
                    s.hinf.d_hat[k], s.baseline.u_e[k], s.conventional.u_e[k], s.hinf.u_e[k]);
      csv += buf;
    }
    out.WriteText(s.name + ".csv", csv);
    const std::string wind = s.name == "constant" ? "constant wind" : "periodic wind";
    Panel p{"x error (m), " + wind, {}, true, 0.0, 0.0, {0.0}};
    p.series.push_back({"baseline", s.t, s.baseline.x, 0, true, false});
    p.series.push_back({"conventional DOB [18]", s.t, s.conventional.x, 1, false, false});
    p.series.push_back({"H-inf DOB", s.t, s.hinf.x, 2, false, false});
    pe.panels.push_back(p);
    Panel q{"force, " + wind, {}, true, 0.0, 0.0, {}};
    // drawn in this order: the noisy conventional estimate behind, the true force on top
    q.series.push_back({"d_hat, conventional [18]", s.t, s.conventional.d_hat, 5, false, false});
    q.series.push_back({"d_hat, H-inf", s.t, s.hinf.d_hat, 2, false, false});
    q.series.push_back({"d (true)", s.t, s.d, 7, true, false});
    dh.panels.push_back(q);
  }
  WriteSvg(pe, out.File("position_error.svg").string());
  WriteSvg(dh, out.File("d_hat.svg").string());
}

}  // namespace hinfdob::io
