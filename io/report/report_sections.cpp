#include "io/report/report_sections.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/sweep/sweep.h"

namespace hinfdob::io {

namespace {
using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
/// gamma, its bound and the LMI's: as many digits as the certificate carries.
constexpr int kGammaDigits = 10;

const json& At(const json& j, const std::string& pointer) {
  static const json null = nullptr;
  const json::json_pointer p(pointer);
  return j.contains(p) ? j.at(p) : null;
}

ReportValue V(const json& src, const std::string& label, const std::string& pointer, const std::string& unit = "",
              int digits = 6, const std::string& note = "") {
  ReportValue v{label, At(src, pointer), unit, pointer, digits};
  v.note = note;
  return v;
}

std::string F(double v, int digits = 4) { return FormatValue(v, digits); }
std::string F(const json& v, int digits = 4) { return v.is_number() ? F(v.get<double>(), digits) : "-"; }

std::string HzOf(const json& w_rad_s) {
  return w_rad_s.is_number() ? "at " + F(w_rad_s.get<double>() / (2 * kPi), 3) + " Hz" : "";
}

// A section's id is its kind (`report` makes merged ids unique).
ReportSection Section(const std::string& kind, const std::string& source, const std::string& title) {
  ReportSection s;
  s.id = s.kind = kind;
  s.source = source;
  s.title = title;
  return s;
}

std::vector<ReportValue> Margins(const json& r, const std::string& which) {
  const std::string m = "/margins/" + which;
  const json& j = At(r, m);
  const bool stable = j.value("closed_loop_stable", false);
  return {V(r, "closed loop", m + "/closed_loop_spectral_radius", "", 6, stable ? "stable (spectral radius)" : "UNSTABLE"),
          V(r, "gain margin", m + "/gain_margin_db", "dB", 4, HzOf(At(r, m + "/gain_margin_w_rad_s"))),
          V(r, "phase margin", m + "/phase_margin_deg", "deg", 4, HzOf(At(r, m + "/phase_margin_w_rad_s"))),
          V(r, "delay margin", m + "/delay_margin_s", "s", 4),
          V(r, "disk margin alpha", m + "/disk_margin/alpha", "", 4),
          V(r, "disk gain margin", m + "/disk_margin/gain_margin_db", "dB", 4)};
}
}  // namespace

ReportSection SynthSection(const json& r, const std::vector<FigureFile>& figures, const std::string& spec_file) {
  const std::string name = r.value("name", "");
  ReportSection s = Section("synth", "result.json", "Design: " + name);
  s.facts = {{"spec", spec_file}, {"spec SHA-256", At(r, "/provenance/spec_sha256").get<std::string>()},
             {"generator", "hinfdob " + At(r, "/provenance/generator_version").get<std::string>()}};
  if (At(r, "/spec/channel").is_string()) s.facts.push_back({"channel", At(r, "/spec/channel")});
  s.facts.push_back({"sample time", F(At(r, "/spec/sample_time"), 6) + " s"});
  s.facts.push_back({"DOB order", F(At(r, "/dob/order"), 3)});
  s.facts.push_back({"formulation", r.value("formulation", "")});
  s.facts.push_back({"solver", At(r, "/solver/name").get<std::string>() + ", " +
                                   At(r, "/solver/status").get<std::string>() + ", " +
                                   F(At(r, "/solver/iterations"), 6) + " iterations"});
  if (At(r, "/spec/comment").is_string()) s.facts.push_back({"comment", At(r, "/spec/comment")});

  const json& lb = At(r, "/gamma_lower_bound");
  const json& g = At(r, "/gamma");
  std::vector<ReportValue> hinf = {
      V(r, "gamma (verified)", "/gamma", "", kGammaDigits,
        At(r, "/closed_loop/stable").get<bool>() ? "closed loop stable" : "closed loop UNSTABLE"),
      V(r, "certified lower bound", "/gamma_lower_bound", "", kGammaDigits,
        r.value("gamma_min_certified", false) ? "no causal DOB does better" : "not certified"),
      {"gamma / bound - 1", lb.is_number() && g.is_number() ? json(g.get<double>() / lb.get<double>() - 1.0) : json(nullptr),
       "", "", 3},
      V(r, "gamma (LMI)", "/gamma_lmi", "", kGammaDigits),
      V(r, "gamma_min (LMI)", "/gamma_min_lmi", "", kGammaDigits),
      V(r, "gamma, D = 0", "/gamma_baseline", "", 6, "no DOB"),
      V(r, "gamma, float32", "/float32/gamma", "", kGammaDigits,
        At(r, "/float32/stable").get<bool>() ? "stable" : "UNSTABLE")};
  s.values.push_back({"H-inf norm", hinf});
  const json& why3 = At(r, "/bandwidth/d_to_dhat_3db_why");
  ReportValue bw = V(r, "-3 dB bandwidth", "/bandwidth/d_to_dhat_3db_hz", "Hz", 4);
  if (why3.is_string()) bw.missing = "none", bw.note = why3;
  ReportValue band = V(r, "+-1 dB band up to", "/bandwidth/d_to_dhat_band_high_hz", "Hz", 4);
  if (At(r, "/bandwidth/d_to_dhat_band_why").is_string()) band.note = At(r, "/bandwidth/d_to_dhat_band_why");
  s.values.push_back({"Estimation d -> d_hat",
                      {bw, band, V(r, "DC gain", "/bandwidth/d_to_dhat_dc_gain_db", "dB", 4),
                       V(r, "peak", "/bandwidth/d_to_dhat_peak_db", "dB", 4),
                       V(r, "n -> d_hat peak", "/bandwidth/n_to_dhat_peak_db", "dB", 4,
                         "at " + F(At(r, "/bandwidth/n_to_dhat_peak_hz"), 3) + " Hz")}});
  s.values.push_back({"Margins, baseline", Margins(r, "baseline")});
  s.values.push_back({"Margins, with the DOB", Margins(r, "dob")});
  if (At(r, "/robust/hinf").is_object()) {
    const std::string p = "/robust/hinf";
    s.values.push_back(
        {"Plant family (" + At(r, p + "/loop").get<std::string>() + " loop)",
         {V(r, "stable gains from", p + "/gain_range_low", "x", 4), V(r, "to", p + "/gain_range_high", "x", 4),
          V(r, "delay margin", p + "/delay_margin_samples", "samples", 4),
          V(r, "multiplicative margin", p + "/multiplicative_margin", "x W_m", 4),
          V(r, "flexible modes stable", p + "/flexible_modes_stable_fraction", "", 4)}});
  }
  for (const auto& w : At(r, "/warnings")) s.warnings.push_back("[" + w.value("code", "") + "] " + w.value("message", ""));

  const std::string h = "/header";
  std::vector<ReportValue> header = {
      V(r, "file", h + "/file"), V(r, "realization", h + "/realization"),
      V(r, "multiply-adds per step", h + "/macs_per_step", "", 6),
      V(r, "real / complex blocks", h + "/real_blocks", "", 3,
        F(At(r, h + "/complex_blocks"), 3) + " complex"),
      V(r, "input limit u", h + "/input_limit/u", "", 6), V(r, "input limit y_m", h + "/input_limit/y_m", "", 6),
      V(r, "d_hat bound", h + "/d_hat_bound", "", 6),
      V(r, "rejected in a row before off", h + "/max_rejected_samples", "samples", 6),
      V(r, "re-engage fade", h + "/reengage_samples", "samples", 6), V(r, "tables CRC-32", h + "/table_crc32")};
  s.values.push_back({"Header", header});
  ReportTable tc{"Coefficient tables of the header, each checked against the model it came from",
                 {"table", "written as", "sections", "zpk error", "SOS error", "SOS float32 error", "float32 run error",
                  "check"},
                 {}};
  for (const auto& [tag, t] : At(r, h + "/table_checks").items()) {
    const bool sos = t.value("exported_as_sections", false);
    const std::string why = t.value("why_not_written", t.value("why", ""));
    tc.rows.push_back({tag, sos ? "SOS sections" : t.contains("sections") ? "not written" + (why.empty() ? "" : ": " + why)
                                                                        : "zpk only (no SOS form)",
                       t.contains("sections") ? F(t["sections"], 3) : "-", F(t.value("zpk_error", json(nullptr)), 3),
                       F(t.value("sos_error", json(nullptr)), 3), F(t.value("sos_float32_error", json(nullptr)), 3),
                       F(t.value("float32_run_error", json(nullptr)), 3),
                       t.value("passed", false) ? "passed" : "failed: " + t.value("why", std::string("see result.json"))});
  }
  s.tables.push_back(tc);
  for (const auto& f : figures) s.figures.push_back(f.figure);
  return s;
}

ReportSection SimulationSection(const json& sim, const std::string& name, const std::vector<Figure>& figures) {
  ReportSection s = Section("simulate", "simulation.json", "Hover in wind: " + name);
  s.facts = {{"wind", At(sim, "/options/wind_source").is_string() ? At(sim, "/options/wind_source").get<std::string>()
                                                                  : F(At(sim, "/options/wind_amplitude"), 4)},
             {"noise std", F(At(sim, "/options/noise_std"), 4)},
             {"seed", F(At(sim, "/options/seed"), 6)}};
  const json& conv = At(sim, "/conventional_dob");
  s.facts.push_back({"conventional DOB [18]", conv.value("found", false)
                                                  ? "k " + F(conv["k"], 4) + ", T " + F(conv["T_s"], 4) + " s, tau " +
                                                        F(conv["tau_s"], 4) + " s (tuning '" +
                                                        conv.value("tuning", "") + "')"
                                                  : "not found: " + conv.value("tuning_result", "")});
  for (const auto& [scenario, sc] : At(sim, "/scenarios").items()) {
    const std::string p = "/scenarios/" + scenario;
    for (const char* loop : {"baseline", "conventional", "hinf"}) {
      const std::string q = p + "/" + loop;
      const bool ran = At(sim, q + "/simulated").is_boolean() && At(sim, q + "/simulated").get<bool>();
      const std::string who = std::string(loop) == "hinf" ? "H-inf DOB" : std::string(loop) == "conventional"
                                                                              ? "conventional DOB [18]"
                                                                              : "baseline";
      std::vector<ReportValue> v = {V(sim, "max positive error", q + "/max_pos_error", "m", 4),
                                    V(sim, "max negative error", q + "/max_neg_error", "m", 4),
                                    V(sim, "mean |error|", q + "/mean_abs_error", "m", 4)};
      if (!ran)
        for (auto& x : v) x.missing = At(sim, q + "/not_run").is_string() ? At(sim, q + "/not_run").get<std::string>()
                                                                           : "not simulated";
      s.values.push_back({scenario + " wind, " + who, v});
    }
    s.values.push_back({scenario + " wind, H-inf DOB against the baseline",
                        {V(sim, "max positive error ratio", p + "/ratios/hinf_vs_baseline/max_pos", "x", 3),
                         V(sim, "max negative error ratio", p + "/ratios/hinf_vs_baseline/max_neg", "x", 3),
                         V(sim, "mean |error| ratio", p + "/ratios/hinf_vs_baseline/mean_abs", "x", 3)}});
  }
  s.figures = figures;
  return s;
}

ReportSection RobustSection(const json& rob, const std::string& name, const std::vector<Figure>& figures) {
  ReportSection s = Section("robust", "robust.json", "Robustness on the plant family: " + name);
  const json& u = At(rob, "/uncertainty");
  s.facts = {{"gain scale", u.contains("gain_scale") ? F(u["gain_scale"][0], 3) + " to " + F(u["gain_scale"][1], 3) : "-"},
             {"extra delay", F(u.value("extra_delay_samples", json(nullptr)), 3) + " samples"},
             {"flexible modes", F(u.value("flexible_modes", json(nullptr)), 4)},
             {"W_m", u.value("multiplicative", false) ? "yes" : "no"}};
  ReportTable t{"Each controller in each loop (the hover loop closes the position loop too)",
                {"controller, loop", "nominal", "family", "stable gains", "delay margin (samples)",
                 "multiplicative margin", "flexible modes stable"},
                {}};
  for (const char* c : {"baseline", "conventional_paper", "conventional_disk_margin", "hinf"}) {
    if (!rob.contains(c)) continue;
    for (const char* loop : {"velocity", "hover"}) {
      const json& j = At(rob, std::string("/") + c + "/" + loop);
      if (!j.is_object()) continue;
      t.rows.push_back({std::string(c) + ", " + loop, j.value("nominal_stable", false) ? "stable" : "UNSTABLE",
                        j.value("family_stable", false) ? "stable" : "not all",
                        F(j.value("gain_range_low", json(nullptr)), 3) + " to " +
                            F(j.value("gain_range_high", json(nullptr)), 3),
                        F(j.value("delay_margin_samples", json(nullptr)), 4),
                        F(j.value("multiplicative_margin", json(nullptr)), 4),
                        F(j.value("flexible_modes_stable_fraction", json(nullptr)), 3)});
    }
  }
  s.tables.push_back(t);
  ReportTable h{"Hover in wind on the family", {"controller", "members", "unstable", "median mean |error| (m)",
                                                "worst mean |error| (m)"}, {}};
  for (const auto& [c, j] : At(rob, "/hover_family").items()) {
    if (!j.is_object() || !j.contains("members")) continue;
    h.rows.push_back({c, F(j["members"], 6), F(j["unstable"], 6),
                      F(At(j, "/monte_carlo/median_mean_abs_error"), 4), F(At(j, "/monte_carlo/worst_mean_abs_error"), 4)});
  }
  s.tables.push_back(h);
  s.values.push_back({"Verdict",
                      {{"new instabilities of the H-inf DOB", json(At(rob, "/hinf_new_instabilities").size()), "", "",
                        6, "none", "members the baseline flies and the H-inf DOB does not"}}});
  for (const auto& f : At(rob, "/failing")) s.warnings.push_back(f.get<std::string>());
  s.figures = figures;
  return s;
}

ReportSection SweepSection(const std::vector<json>& lines, const std::vector<size_t>& front, const std::string& name) {
  ReportSection s = Section("sweep", "sweep.jsonl", "Weight sweep: " + name);
  int ok = 0;
  for (const auto& l : lines) ok += l.value("status", "") == "ok";
  s.facts = {{"grid points", std::to_string(lines.size())}, {"ok", std::to_string(ok)},
             {"on the Pareto front", std::to_string(front.size())}};
  Figure f;
  if (ParetoFigure(lines, front, &f) > 0) s.figures.push_back(f);
  ReportTable t{"The Pareto front, by noise peak", {"point", "n -> d_hat peak (dB)", "d -> d_hat -3 dB (Hz)", "gamma"}, {}};
  std::vector<size_t> by = front;
  std::sort(by.begin(), by.end(), [&](size_t a, size_t b) {
    return lines[a]["n_to_dhat_peak_db"].get<double>() < lines[b]["n_to_dhat_peak_db"].get<double>();
  });
  for (size_t i : by)
    t.rows.push_back({"#" + std::to_string(lines[i].value("index", 0)) + ": " +
                          PointLabel(lines[i].value("params", json::object())),
                      F(lines[i]["n_to_dhat_peak_db"], 4), F(lines[i]["d_to_dhat_3db_hz"], 4),
                      F(lines[i].value("gamma", json(nullptr)), 6)});
  s.tables.push_back(t);
  return s;
}

ReportSection IdentifySection(const json& id, const std::vector<Figure>& figures) {
  ReportSection s = Section("identify", "identified.json",
                            "Identified plant: " + id.value("output", "") + " / " + id.value("input", ""));
  s.facts = {{"log", id.value("log", "")}, {"input", id.value("input", "")}, {"output", id.value("output", "")},
             {"excitation", At(id, "/excitation").is_string() ? At(id, "/excitation").get<std::string>() : "none"},
             {"sample time", F(At(id, "/sample_time"), 6) + " s"},
             {"structure", At(id, "/fit/structure").is_string() ? At(id, "/fit/structure").get<std::string>() : "-"},
             {"estimator", At(id, "/fit/welch/estimator").is_string() ? At(id, "/fit/welch/estimator").get<std::string>()
                                                                       : "-"}};
  s.values.push_back({"K e^{-s tau} / (s (T s + 1))",
                      {V(id, "K", "/fit/K", "", 5), V(id, "sd K", "/fit/sd_K", "", 3), V(id, "T", "/fit/T_s", "s", 5),
                       V(id, "sd T", "/fit/sd_T_s", "s", 3), V(id, "tau", "/fit/tau_s", "s", 5),
                       V(id, "sd tau", "/fit/sd_tau_s", "s", 3)}});
  s.values.push_back({"Fit and validation",
                      {V(id, "rms log error", "/fit/rms_log_error", "", 3),
                       V(id, "coherent points", "/fit/points", "", 6),
                       V(id, "coherent band from", "/fit/coherent_band_hz/0", "Hz", 4),
                       V(id, "to", "/fit/coherent_band_hz/1", "Hz", 4),
                       V(id, "largest relative error", "/fit/largest_relative_error", "", 3),
                       V(id, "held-out NRMSE fit", "/fit/validation/nrmse_fit", "", 3)}});
  for (const auto& sig : At(id, "/signals"))
    if (sig.value("gaps", 0) > 0)
      s.warnings.push_back(sig.value("name", "") + ": " + std::to_string(sig.value("gaps", 0)) +
                           " gaps, the longest " + F(sig.value("longest_gap_s", json(nullptr)), 3) +
                           " s (interpolated across)");
  s.figures = figures;
  return s;
}

Report SingleReport(const std::string& name, ReportSection section) {
  Report r;
  r.title = "hinfdob report: " + name + " (" + section.kind + ")";
  r.sections.push_back(std::move(section));
  return r;
}

}  // namespace hinfdob::io
