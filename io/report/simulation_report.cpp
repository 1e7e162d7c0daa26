#include "io/report/simulation_report.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "io/format/json_path.h"
#include "io/report/plot.h"

namespace hinfdob::io {

namespace {
using nlohmann::json;

double Ratio(double a, double b) { return std::abs(b) > 0 ? std::abs(a) / std::abs(b) : INFINITY; }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  if (!m.simulated)
    return {{"simulated", false},      {"not_run", m.not_run},    {"mean_abs_error", nullptr},
            {"max_neg_error", nullptr}, {"max_pos_error", nullptr}, {"stage_start_s", nullptr},
            {"stage_end_s", nullptr},   {"settled", nullptr},       {"quiet_u_e_rms", nullptr}};
  return {{"simulated", true},
          {"mean_abs_error", FiniteOrNull(m.mean_abs_error)},
          {"max_neg_error", FiniteOrNull(m.max_neg_error)},
          {"max_pos_error", FiniteOrNull(m.max_pos_error)},
          {"stage_start_s", m.start_s},
          {"stage_end_s", m.end_s},
          {"settled", m.settled},
          {"quiet_u_e_rms", FiniteOrNull(m.quiet_u_e_rms)}};
}

Ratios Improvement(const synth::StageMetrics& ref, const synth::StageMetrics& b) {
  if (!ref.simulated || !b.simulated) return {kNaN, kNaN, kNaN};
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
            {"hover_disk_alpha", c.ok ? FiniteOrNull(c.margins.disk.alpha) : json(nullptr)},
            {"hover_phase_margin_deg", c.ok ? FiniteOrNull(c.margins.phase_margin_deg) : json(nullptr)},
            {"found", c.ok}}},
          {"hover_loop",
           {{"baseline_spectral_radius", FiniteOrNull(r.baseline_hover_spectral_radius)},
            {"conventional_spectral_radius", FiniteOrNull(r.conventional_hover_spectral_radius)},
            {"hinf_spectral_radius", FiniteOrNull(r.hinf_hover_spectral_radius)},
            {"hinf_disk_alpha", FiniteOrNull(r.hinf_hover_margins.disk.alpha)},
            {"baseline_disk_alpha", FiniteOrNull(r.baseline_hover_margins.disk.alpha)},
            {"noise_to_u_e_gain",
             {{"baseline", FiniteOrNull(r.baseline_noise_gain)},
              {"conventional", FiniteOrNull(r.conventional_noise_gain)},
              {"hinf", FiniteOrNull(r.hinf_noise_gain)}}}}},
          {"true_plant", r.on_true_plant},
          {"options",
           {{"position_gain", o.position_gain},
            {"wind_amplitude", r.wind_amplitude},
            {"wind_source", r.wind_source},
            {"reference", o.reference_paper ? "paper" : "none"},
            {"noise_std", o.noise_std},
            {"seed", o.seed},
            {"actuator_limit", o.actuator_limit > 0 ? nlohmann::json(o.actuator_limit) : nlohmann::json(nullptr)},
            {"constant_duration_s", o.constant_duration_s},
            {"periodic_half_period_s", o.periodic_half_period_s},
            {"periodic_cycles", o.periodic_cycles}}},
          {"paper", o.reference_paper ? json{{"hinf_vs_baseline_constant", RatiosJson(kPaperHinfVsBaselineConstant)},
                                             {"hinf_vs_baseline_periodic", RatiosJson(kPaperHinfVsBaselinePeriodic)}}
                                       : json(nullptr)}};
}

// A number of a table cell, "-" where it is not finite.
std::string Num(const char* fmt, double v) { return std::isfinite(v) ? F(fmt, v) : "-"; }

std::string SimulationTables(const synth::SimulationResult& r, const synth::SimulationOptions& o) {
  std::string s;
  char buf[320];
  for (const auto& sc : r.scenarios) {
    const bool constant = sc.name == "constant";
    std::snprintf(buf, sizeof buf, "\n%s wind (%s), amplitude %s, noise %g m/s, seed %lld\n",
                  constant ? "Constant" : "Periodic",
                  constant ? (F("%g s on", o.constant_duration_s)).c_str()
                           : (F("%g s on/off", o.periodic_half_period_s) + ", " + std::to_string(o.periodic_cycles) +
                              " cycles")
                                 .c_str(),
                  r.wind_source.c_str(), o.noise_std, o.seed);
    s += buf;
    if (o.actuator_limit > 0)
      s += F("  actuator limited to +-%g", o.actuator_limit) +
           "; the DOBs are updated with the applied command (two-phase form)\n";
    std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", "", "baseline", "conventional [18]", "H-inf DOB");
    s += buf;
    const synth::StageMetrics* m[3] = {&sc.m_baseline, &sc.m_conventional, &sc.m_hinf};
    // a loop that was not simulated shows why in every row of its column
    auto cell = [&](int i, const std::string& text) { return m[i]->simulated ? text : m[i]->not_run.substr(0, 18); };
    auto row = [&](const char* label, auto get, const char* fmt) {
      std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", label, cell(0, Num(fmt, get(*m[0]))).c_str(),
                    cell(1, Num(fmt, get(*m[1]))).c_str(), cell(2, Num(fmt, get(*m[2]))).c_str());
      s += buf;
    };
    auto stage = [&](int i) {
      return cell(i, F("%.1f", m[i]->start_s) + "-" + F("%.1f", m[i]->end_s) + (m[i]->settled ? "" : "*"));
    };
    std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", "stage (s)", stage(0).c_str(), stage(1).c_str(),
                  stage(2).c_str());
    s += buf;
    row("mean |error| (m)", [](const synth::StageMetrics& x) { return x.mean_abs_error; }, "%.4f");
    row("max position neg (m)", [](const synth::StageMetrics& x) { return x.max_neg_error; }, "%.4f");
    row("max position pos (m)", [](const synth::StageMetrics& x) { return x.max_pos_error; }, "%.4f");
    row("u_e RMS, no wind", [](const synth::StageMetrics& x) { return x.quiet_u_e_rms; }, "%.3g");
    std::snprintf(buf, sizeof buf, "  %-24s %14s %18s %14s\n", "u_e RMS, noise (H2)",
                  cell(0, Num("%.3g", r.baseline_noise_gain * o.noise_std)).c_str(),
                  cell(1, Num("%.3g", r.conventional_noise_gain * o.noise_std)).c_str(),
                  cell(2, Num("%.3g", r.hinf_noise_gain * o.noise_std)).c_str());
    s += buf;
    auto ratio_row = [&](const char* label, const Ratios& a) {
      std::snprintf(buf, sizeof buf, "  %-40s %6s %6s %6s\n", label, Num("%.2f", a.pos).c_str(),
                    Num("%.2f", a.neg).c_str(), Num("%.2f", a.mean).c_str());
      s += buf;
    };
    s += "  improvement (max pos, max neg, mean)\n";
    ratio_row("    H-inf vs baseline", Improvement(sc.m_baseline, sc.m_hinf));
    if (o.reference_paper)
      ratio_row("    H-inf vs baseline, paper (Table II)",
                constant ? kPaperHinfVsBaselineConstant : kPaperHinfVsBaselinePeriodic);
    ratio_row("    conventional vs baseline", Improvement(sc.m_baseline, sc.m_conventional));
    ratio_row("    H-inf vs conventional", Improvement(sc.m_conventional, sc.m_hinf));
  }
  const auto& c = r.conventional;
  if (c.ok) {
    std::snprintf(buf, sizeof buf,
                  "\nconventional DOB [18]: Gn = %.4g / (%s(%.4g s + 1)), Q = 1/((tau s)^2 + 2 tau s + 1), tau = %.4g s, "
                  "hover disk margin %.3f\n",
                  c.k, c.integrator ? "s " : "", c.T, c.tau, c.margins.disk.alpha);
    s += buf;
    s += "  tuning '" + std::string(synth::ToString(c.rule)) + "': " + c.message + "\n";
  } else {
    s += "\nconventional DOB [18]: not found (tuning '" + std::string(synth::ToString(c.rule)) + "'): " + c.message +
         "\n";
  }
  if (r.on_true_plant)
    s += "  both DOBs were designed for the spec's plant and run here on the true plant\n";
  s += "(* = not settled within the run)\n";
  return s;
}

std::vector<Figure> SimulationFigures(const synth::SimulationResult& r, const SimulationLabels& labels) {
  const std::string pos = labels.channel == "velocity" ? "position error (m)" : labels.channel + " position error (m)";
  Figure pe{"Hover in wind, " + labels.spec_name + ": " + pos, "time (s)", false, {}, 1000, 0};
  pe.id = "position_error";
  Figure dh{"Hover in wind, " + labels.spec_name + ": disturbance estimate and the true force", "time (s)", false, {},
            1000, 0};
  dh.id = "d_hat";
  Figure ue{"Hover in wind, " + labels.spec_name + ": the command u_e of each loop", "time (s)", false, {}, 1000, 0};
  ue.id = "u_e";
  for (const auto& s : r.scenarios) {
    const std::string wind = s.name == "constant" ? "constant wind" : "periodic wind";
    Panel p{pos + ", " + wind, {}};
    p.y_marks = {Mark(0.0)};
    // solid lines: PLplot draws a dashed line as one element per dash (a 100 s trace: thousands)
    if (!s.baseline.x.empty()) p.series.push_back({"baseline", s.t, s.baseline.x, 0, false, false});
    if (!s.conventional.x.empty()) p.series.push_back({"conventional DOB [18]", s.t, s.conventional.x, 1, false, false});
    if (!s.hinf.x.empty()) p.series.push_back({"H-inf DOB", s.t, s.hinf.x, 2, false, false});
    pe.panels.push_back(p);
    Panel q{"force (units of u), " + wind, {}};
    // drawn in this order: the noisy conventional estimate behind, the true force on top
    if (!s.conventional.d_hat.empty())
      q.series.push_back({"d_hat, conventional [18]", s.t, s.conventional.d_hat, 5, false, false});
    if (!s.hinf.d_hat.empty()) q.series.push_back({"d_hat, H-inf", s.t, s.hinf.d_hat, 2, false, false});
    q.series.push_back({"d (true)", s.t, s.d, 7, true, false});
    dh.panels.push_back(q);
    Panel u{"u_e (units of u), " + wind, {}};
    if (!s.baseline.u_e.empty()) u.series.push_back({"baseline", s.t, s.baseline.u_e, 0, false, false});
    if (!s.conventional.u_e.empty())
      u.series.push_back({"conventional DOB [18]", s.t, s.conventional.u_e, 1, false, false});
    if (!s.hinf.u_e.empty()) u.series.push_back({"H-inf DOB", s.t, s.hinf.u_e, 2, false, false});
    ue.panels.push_back(u);
  }
  // Without a simulated loop (all unstable) there is no position or command to plot; d_hat still shows d.
  std::vector<Figure> figs;
  bool any = false;
  for (const Panel& p : pe.panels) any = any || !p.series.empty();
  if (any) figs.push_back(pe);
  figs.push_back(dh);
  if (any) figs.push_back(ue);
  return figs;
}

void WriteSimulation(const StagedDir& out, const synth::SimulationResult& r, const synth::SimulationOptions& o,
                     const SimulationLabels& labels) {
  out.WriteText("simulation.json", SimulationJson(r, o).dump(2) + "\n");
  for (const auto& s : r.scenarios) {
    std::string csv = "t_s,d,n,x_baseline,x_conventional,x_hinf,d_hat_conventional,d_hat_hinf,u_e_baseline,"
                      "u_e_conventional,u_e_hinf\n";
    // a loop that was not simulated has empty fields
    auto at = [](const std::vector<double>& v, size_t k) {
      if (k >= v.size()) return std::string();
      char b[32];
      std::snprintf(b, sizeof b, "%.9g", v[k]);
      return std::string(b);
    };
    for (size_t k = 0; k < s.t.size(); ++k) {
      csv += at(s.t, k) + "," + at(s.d, k) + "," + at(s.n, k) + "," + at(s.baseline.x, k) + "," +
             at(s.conventional.x, k) + "," + at(s.hinf.x, k) + "," + at(s.conventional.d_hat, k) + "," +
             at(s.hinf.d_hat, k) + "," + at(s.baseline.u_e, k) + "," + at(s.conventional.u_e, k) + "," +
             at(s.hinf.u_e, k) + "\n";
    }
    out.WriteText(s.name + ".csv", csv);
  }
  for (const Figure& f : SimulationFigures(r, labels)) WriteSvg(f, out.File(f.id + ".svg").string());
}

}  // namespace hinfdob::io
