// hinfdob identify LOG --list: what a flight log holds (ULog topics and fields
// with their data points, or a CSV's columns and rows).
#include "io/cli/commands.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <cmath>
#include <complex>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "io/format/json_path.h"
#include "io/format/spec.h"
#include "io/format/staged_dir.h"
#include "io/log/csv_log.h"
#include "io/log/signals.h"
#include "io/log/ulog.h"
#include "io/report/html.h"
#include "io/report/plot.h"
#include "io/report/report_sections.h"
#include "lft/discretize.h"
#include "lft/identification.h"

namespace hinfdob::cli {

namespace {
bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

int RunIdentifyList(const std::string& log_path, bool as_json) {
  using nlohmann::json;
  json j;
  if (EndsWith(log_path, ".csv")) {
    const io::CsvLog c = io::ReadCsvLog(log_path);
    j = {{"format", "csv"},
         {"columns", c.columns},
         {"rows", c.rows.size()},
         {"time_column", c.time_column >= 0 ? json(c.columns[static_cast<size_t>(c.time_column)]) : json(nullptr)}};
    if (!as_json) {
      std::printf("CSV log %s: %zu rows, time %s\n", log_path.c_str(), c.rows.size(),
                  c.time_column >= 0 ? c.columns[static_cast<size_t>(c.time_column)].c_str() : "(no time column)");
      for (const std::string& col : c.columns) std::printf("  %s\n", col.c_str());
    }
  } else {
    const io::UlogLog u = io::ReadUlogFile(log_path);
    json topics = json::array();
    std::vector<size_t> order(u.topics.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return u.topics[a].name != u.topics[b].name ? u.topics[a].name < u.topics[b].name
                                                  : u.topics[a].multi_id < u.topics[b].multi_id;
    });
    for (size_t i : order) {
      const io::UlogTopic& t = u.topics[i];
      json fields = json::array();
      for (const io::UlogField& f : t.format->fields)
        fields.push_back({{"name", f.name}, {"type", f.type + (f.array ? "[" + std::to_string(f.array) + "]" : "")}});
      topics.push_back({{"name", t.name},
                        {"multi_id", t.multi_id},
                        {"message_size", t.format->size},
                        {"data_points", t.records.size()},
                        {"fields", fields}});
    }
    j = {{"format", "ulog"},
         {"version", u.version},
         {"topics", topics},
         {"dropouts", {{"count", u.dropouts}, {"total_s", u.dropout_s}}},
         {"info", u.info},
         {"parameters", u.parameters.size()},
         {"logged_messages", u.messages.size()},
         {"warnings", u.warnings}};
    if (!as_json) {
      std::printf("ULog %s (version %d): %zu subscriptions, %d dropouts (%.3g s), %zu parameters\n", log_path.c_str(),
                  u.version, u.topics.size(), u.dropouts, u.dropout_s, u.parameters.size());
      std::printf("%-40s %-10s %s\n", "name (multi id, message size in bytes)", "data points", "fields");
      for (size_t i : order) {
        const io::UlogTopic& t = u.topics[i];
        char head[128];
        std::snprintf(head, sizeof head, "%s (%d, %d)", t.name.c_str(), t.multi_id, t.format->size);
        std::string fl;
        for (const io::UlogField& f : t.format->fields) fl += (fl.empty() ? "" : " ") + f.name;
        std::printf("%-40s %-10zu %s\n", head, t.records.size(), fl.c_str());
      }
      for (const std::string& w : u.warnings) std::printf("warning: %s\n", w.c_str());
    }
  }
  if (as_json) std::cout << j.dump(2) << "\n";
  return kExitOk;
}

int RunIdentify(const IdentifyArgs& a) {
  using nlohmann::json;
  using namespace hinfdob;
  const double ts = a.sample_time;
  if (!(ts >= io::kMinSampleTime && ts <= io::kMaxSampleTime))
    throw io::InputError("--sample-time: must be in [1e-6, 60] s");
  std::optional<io::Spec> spec;
  if (!a.spec_path.empty()) spec = io::ParseSpecFile(a.spec_path);
  if (spec && std::abs(spec->sample_time - ts) > 1e-12 * ts)
    throw io::InputError(a.spec_path + ": sample_time " + std::to_string(spec->sample_time) + " s differs from --sample-time");
  const io::FlightLog log(a.log_path);
  std::vector<io::LogSignal> sig{log.Signal(a.input), log.Signal(a.output)};
  if (!a.excitation.empty()) sig.push_back(log.Signal(a.excitation));
  io::StagedDir out(a.out_dir, {a.log_path, a.spec_path});
  double t0 = -1e300, t1 = 1e300;
  for (const auto& s : sig) {
    if (s.t.size() < 2) throw io::InputError(a.log_path + ": signal '" + s.name + "' has fewer than 2 samples");
    t0 = std::max(t0, s.t.front());
    t1 = std::min(t1, s.t.back());
  }
  if (!(t1 > t0)) throw io::InputError(a.log_path + ": the signals do not overlap in time");
  std::vector<io::Resampled> rs;
  json signals = json::array();
  for (const auto& s : sig) {
    rs.push_back(io::Resample(s, t0, t1, ts));
    const io::Resampled& r = rs.back();
    signals.push_back({{"name", s.name},
                       {"samples", s.t.size()},
                       {"rate_hz", 1.0 / r.source_dt},
                       {"moving_average_over_ts", r.averaged},
                       {"gaps", r.gaps},
                       {"longest_gap_s", r.longest_gap_s}});
  }
  const size_t N = rs[0].v.size();
  int segment = 64;
  while (segment * 2 <= static_cast<int>(N / 8) && segment < 4096) segment *= 2;
  if (N < static_cast<size_t>(4 * segment)) throw io::InputError(a.log_path + ": too short: " + std::to_string(N) + " samples at Ts");
  // fit on the first 75 %, validate on the rest
  const size_t nf = N * 3 / 4;
  auto part = [](const std::vector<double>& v, size_t b, size_t e) { return std::vector<double>(v.begin() + static_cast<long>(b), v.begin() + static_cast<long>(e)); };
  const std::vector<double> uf = part(rs[0].v, 0, nf), yf = part(rs[1].v, 0, nf);
  std::vector<double> rf;
  if (rs.size() > 2) rf = part(rs[2].v, 0, nf);
  const lft::FrequencyEstimate est = lft::WelchEstimate(uf, yf, ts, segment, rs.size() > 2 ? &rf : nullptr);
  const lft::IntegratorLagDelay fit = lft::FitIntegratorLagDelay(est);
  if (!fit.ok) {
    std::cerr << "hinfdob: identify: the fit failed (" << fit.points << " coherent points, at least 4 needed): "
              << "excite the plant over a wider band, or give --excitation\n";
    return kExitUnsolved;
  }
  // --structure: a general model, as factors in s (the default structure keeps its tf)
  std::optional<lft::FittedModel> general;
  if (!a.structure.empty()) {
    lft::ModelStructure st;
    try {
      st = lft::ParseStructure(a.structure);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(std::string("--structure: ") + e.what());
    }
    general = lft::FitStructure(est, st);
    if (!general->ok) {
      std::cerr << "hinfdob: identify: the fit of " << st.ToString() << " failed (" << general->points
                << " coherent points)\n";
      return kExitUnsolved;
    }
  }
  const std::function<std::complex<double>(double)> model_at = [&](double w) {
    return general ? general->At(w) : fit.At(w);
  };
  json validation = nullptr;
  const int vseg = std::max(64, segment / 4);
  if (N - nf >= static_cast<size_t>(4 * vseg)) {
    const std::vector<double> uv = part(rs[0].v, nf, N), yv = part(rs[1].v, nf, N);
    std::vector<double> rv;
    if (rs.size() > 2) rv = part(rs[2].v, nf, N);
    const lft::FrequencyEstimate ve = lft::WelchEstimate(uv, yv, ts, vseg, rs.size() > 2 ? &rv : nullptr);
    double se = 0, sw = 0;
    for (size_t i = 0; i < ve.freq_hz.size(); ++i)
      if (ve.coherence[i] >= lft::kFitMinCoherence) {
        const std::complex<double> e = std::log(ve.response[i] / model_at(2 * M_PI * ve.freq_hz[i]));
        se += std::norm(e);
        sw += 1;
      }
    // in time: the model (its ZOH, with the delay) on the held-out input, windows of 1 s
    lft::FittedModel fm;
    if (general) {
      fm = *general;
    } else {
      fm.K = fit.K, fm.tau = fit.tau, fm.lag_T = {fit.T};
    }
    const lft::StateSpace gd = lft::DiscretizeZoh(lft::ContinuousFromZpk(fm.ZpkS()), ts, std::max(0.0, fm.tau));
    const int window = std::max(8, static_cast<int>(std::lround(1.0 / ts)));
    validation = {{"held_out_fraction", 0.25},
                  {"rms_log_error", sw > 0 ? json(std::sqrt(se / sw)) : json(nullptr)},
                  {"points", sw},
                  {"nrmse_fit", lft::WindowedNrmse(gd, uv, yv, window)},
                  {"nrmse_window_s", window * ts}};
  }
  const lft::MultiplicativeCover cover = lft::CoverModelError(est, model_at);
  json model = {{"domain", "s"}, {"tf", {{"num", {fit.K}}, {"den", {fit.T, 1.0, 0.0}}}},
                {"delay", {{"seconds", std::max(0.0, fit.tau)}}}};
  json parameters = json::array();
  if (general) {
    json num = json::array(), den = json::array();
    for (double T : general->zero_T) num.push_back({T, 1.0});
    for (int k = 0; k < general->structure.integrators; ++k) den.push_back({1.0, 0.0});
    for (double T : general->lag_T) den.push_back({T, 1.0});
    for (size_t k = 0; k < general->pair_w.size(); ++k) {
      const double w = general->pair_w[k], z = general->pair_zeta[k];
      den.push_back({1.0 / (w * w), 2.0 * z / w, 1.0});
    }
    if (num.empty()) num.push_back({1.0});
    model = {{"domain", "s"}, {"factors", {{"gain", general->K}, {"num", num}, {"den", den}}}};
    if (general->structure.delay) model["delay"] = {{"seconds", std::max(0.0, general->tau)}};
    for (size_t k = 0; k < general->values.size(); ++k)
      parameters.push_back({{"name", general->values[k].first}, {"value", general->values[k].second},
                            {"sd", general->sd[k].second}});
  }
  const json wm = {{"makeweight", {{"dc", cover.dc}, {"hf", cover.hf}, {"freq_hz", cover.freq_hz}, {"mag", cover.mag}}},
                   {"discretization", "tustin"}};
  json points = json::array();
  std::string csv = "freq_hz,mag_db,phase_deg,coherence,model_mag_db,model_phase_deg\n";
  for (size_t i = 0; i < est.freq_hz.size(); ++i) {
    const std::complex<double> h = est.response[i], m = model_at(2 * M_PI * est.freq_hz[i]);
    points.push_back({est.freq_hz[i], 20 * std::log10(std::abs(h)), std::arg(h) * 180 / M_PI, est.coherence[i]});
    char line[200];
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", est.freq_hz[i], 20 * std::log10(std::abs(h)),
                  std::arg(h) * 180 / M_PI, est.coherence[i], 20 * std::log10(std::abs(m)), std::arg(m) * 180 / M_PI);
    csv += line;
  }
  const json j = {
      {"hinfdob_identified", 1},
      {"log", a.log_path},
      {"input", a.input},
      {"output", a.output},
      {"excitation", a.excitation.empty() ? json(nullptr) : json(a.excitation)},
      {"sample_time", ts},
      {"signals", signals},
      {"model", model},
      {"uncertainty", {{"multiplicative", wm}}},
      {"fit",
       {{"structure", general ? general->structure.ToString() : std::string("integrators=1,lags=1,zeros=0,pairs=0,delay")},
        {"parameters", parameters},
        {"K", fit.K}, {"sd_K", fit.sd_K}, {"T_s", fit.T}, {"sd_T_s", fit.sd_T}, {"tau_s", fit.tau}, {"sd_tau_s", fit.sd_tau},
        {"rms_log_error", fit.rms_log_error},
        {"points", fit.points},
        {"coherence_min", lft::kFitMinCoherence},
        {"coherent_band_hz", {cover.band_low_hz, cover.band_high_hz}},
        {"largest_relative_error", cover.max_error},
        {"validation", validation},
        {"welch", {{"segment", segment}, {"segments", est.segments}, {"window", "Hann, 50 % overlap"},
                   {"estimator", a.excitation.empty() ? "H1 = P_uy / P_uu" : "P_ry / P_ru (the excitation as instrument)"}}}}},
      {"estimate", {{"columns", {"freq_hz", "mag_db", "phase_deg", "coherence"}}, {"points", points}}}};
  out.WriteText("identified.json", j.dump(2) + "\n");
  const std::string report_name = a.output + " / " + a.input;
  out.WriteText("estimate.csv", csv);
  std::vector<io::Figure> figures;
  {  // the estimate against the model and W_m, and the coherence
    io::Series em{"estimate", {}, {}, 0, false, true}, mm{"model", {}, {}, 2, false, false},
        ep{"estimate", {}, {}, 0, false, true}, mp{"model", {}, {}, 2, false, false}, co{"coherence", {}, {}, 1, false, false},
        wmc{"W_m", {}, {}, 5, true, false}, err{"|H / model - 1|", {}, {}, 0, false, true};
    const lft::Zpk wz = lft::MakeWeight(cover.dc, cover.hf, cover.freq_hz, cover.mag);
    double model_phase = 0.0;  // unwrapped along the grid (the delay turns it through many cycles)
    for (size_t i = 0; i < est.freq_hz.size(); ++i) {
      const double f = est.freq_hz[i], w = 2 * M_PI * f;
      const std::complex<double> h = est.response[i], m = model_at(w);
      const double wrapped = std::arg(m) * 180 / M_PI;
      model_phase = i == 0 ? wrapped : wrapped + 360.0 * std::round((model_phase - wrapped) / 360.0);
      const bool coherent = est.coherence[i] >= lft::kFitMinCoherence;
      if (coherent) {
        em.x.push_back(f), em.y.push_back(20 * std::log10(std::abs(h)));
        ep.x.push_back(f), ep.y.push_back(std::arg(h / m) * 180 / M_PI + model_phase);
        err.x.push_back(f), err.y.push_back(std::abs(h / m - 1.0));
      }
      mm.x.push_back(f), mm.y.push_back(20 * std::log10(std::abs(m)));
      mp.x.push_back(f), mp.y.push_back(model_phase);
      co.x.push_back(f), co.y.push_back(est.coherence[i]);
      wmc.x.push_back(f), wmc.y.push_back(std::abs(lft::Evaluate(wz, std::complex<double>(0.0, w))));
    }
    if (!em.x.empty()) {
      io::Figure fr{"Identified plant, " + a.output + " / " + a.input + " (coherent points)", "frequency (Hz)", true,
                    {io::Panel{"magnitude (dB)", {em, mm}, true, 0, 0, {}}, io::Panel{"phase (deg)", {ep, mp}, true, 0, 0, {}},
                     io::Panel{"relative error", {err, wmc}, true, 0, 0, {}},
                     io::Panel{"coherence", {co}, true, 0.0, 1.0,
                               {io::Mark(lft::kFitMinCoherence, "fit uses coherence >= " +
                                                                    io::FormatValue(lft::kFitMinCoherence, 2))}}},
                    900, 0};
      fr.id = "identified";
      io::WriteSvg(fr, out.File("identified.svg").string());
      figures.push_back(fr);
    }
  }
  out.WriteText("report.html", io::ReportHtml(io::SingleReport(report_name, io::IdentifySection(j, figures))));
  if (spec) {
    json sj = spec->json;
    sj["plant"] = model;
    if (!sj.contains("uncertainty")) sj["uncertainty"] = json::object();
    sj["uncertainty"]["multiplicative"] = wm;
    try {
      (void)io::ParseSpec(sj);
    } catch (const io::InputError& e) {
      std::cerr << "hinfdob: identify: the identified spec is not valid: " << e.what() << "\n";
      return kExitUnsolved;
    }
    out.WriteText("identified_spec.json", sj.dump(2) + "\n");
  }
  out.Commit();
  if (a.as_json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("identified %s -> %s from %s (%zu samples at %g s, %d Welch segments of %d)\n", a.input.c_str(),
              a.output.c_str(), a.log_path.c_str(), nf, ts, est.segments, segment);
  if (general) {
    std::printf("  model                %s:", general->structure.ToString().c_str());
    for (size_t k = 0; k < general->values.size(); ++k)
      std::printf(" %s %.4g (sd %.2g)", general->values[k].first.c_str(), general->values[k].second, general->sd[k].second);
    std::printf("\n");
  }
  std::printf("  %s %.5g e^{-s %.4g} / (s (%.4g s + 1))\n", general ? "integrator-lag fit  " : "model               ", fit.K,
              fit.tau, fit.T);
  std::printf("  std. deviations      K %.2g, T %.2g s, tau %.2g s; rms log error %.3g over %d coherent points\n",
              fit.sd_K, fit.sd_T, fit.sd_tau, fit.rms_log_error, fit.points);
  if (!validation.is_null())
    std::printf("  held-out 25 %%        fit %.1f %% (NRMSE, 1 s windows), rms log error %s\n",
                100 * validation["nrmse_fit"].get<double>(),
                validation["rms_log_error"].is_null() ? "-" : std::to_string(validation["rms_log_error"].get<double>()).c_str());
  std::printf("  coherent band        %.3g to %.3g Hz (coherence >= %.2g)\n", cover.band_low_hz, cover.band_high_hz,
              lft::kFitMinCoherence);
  std::printf("  W_m                  %.3g at DC, 1 at %.3g Hz, %.3g beyond (covers a relative error of %.3g)\n",
              cover.dc, cover.freq_hz, cover.hf, cover.max_error);
  for (const auto& s : signals)
    if (s["gaps"].get<int>() > 0)
      std::printf("  GAPS                 %s: %d, the longest %.3g s (interpolated across)\n",
                  s["name"].get<std::string>().c_str(), s["gaps"].get<int>(), s["longest_gap_s"].get<double>());
  std::printf("wrote %s/report.html, identified.json, estimate.csv, identified.svg%s\n", a.out_dir.c_str(),
              spec ? ", identified_spec.json" : "");
  return kExitOk;
}

}  // namespace hinfdob::cli
