#include "io/report/bode.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "io/format/json_path.h"
#include "io/report/plot.h"
#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "synth/dob_parts.h"

namespace hinfdob::io {

namespace {
using nlohmann::json;
using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;


struct Response {
  std::string name;
  std::vector<Complex> h;
};

std::vector<double> Db(const std::vector<Complex>& h) {
  std::vector<double> d;
  for (const Complex& c : h) d.push_back(20.0 * std::log10(std::abs(c)));
  return d;
}

// Unwrapped phase in degrees: consecutive jumps above 180 deg are taken as wraps.
std::vector<double> Phase(const std::vector<Complex>& h) {
  std::vector<double> p;
  double offset = 0.0, prev = 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    const double a = std::arg(h[i]) * 180.0 / kPi;
    if (i > 0) {
      const double d = a + offset - prev;
      if (d > 180.0) offset -= 360.0 * std::round(d / 360.0);
      if (d < -180.0) offset += 360.0 * std::round(-d / 360.0);
    }
    prev = a + offset;
    p.push_back(prev);
  }
  return p;
}

// Phases of the responses of one figure on consistent branches: the first is
// shifted by a multiple of 360 so that it starts in (-270, 90]; each other one so
// that it lies within 180 deg of the first at mid-grid (curves that should agree,
// like Gn^-1 and G^-1, then overlay instead of sitting 360 deg apart).
std::vector<std::vector<double>> Phases(const std::vector<Response>& rs) {
  std::vector<std::vector<double>> ph;
  for (const auto& r : rs) ph.push_back(Phase(r.h));
  if (ph.empty() || ph[0].empty()) return ph;
  const double k0 = std::ceil((ph[0][0] - 90.0) / 360.0);
  for (double& v : ph[0]) v -= 360.0 * k0;
  const size_t mid = ph[0].size() / 2;
  for (size_t i = 1; i < ph.size(); ++i) {
    if (ph[i].size() <= mid || !std::isfinite(ph[i][mid]) || !std::isfinite(ph[0][mid])) continue;
    const double k = std::round((ph[i][mid] - ph[0][mid]) / 360.0);
    for (double& v : ph[i]) v -= 360.0 * k;
  }
  return ph;
}

std::string Csv(const std::vector<double>& f, const std::vector<Response>& rs) {
  std::string s = "freq_hz";
  for (const auto& r : rs) s += "," + r.name + "_mag_db," + r.name + "_phase_deg";
  s += "\n";
  std::vector<std::vector<double>> mags, phs = Phases(rs);
  for (const auto& r : rs) mags.push_back(Db(r.h));
  char buf[64];
  for (size_t i = 0; i < f.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.9g", f[i]);
    s += buf;
    for (size_t k = 0; k < rs.size(); ++k) {
      std::snprintf(buf, sizeof buf, ",%.9g,%.9g", mags[k][i], phs[k][i]);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

// The magnitude axis shows at most this many dB below the figure's peak (a
// response falling to -140 dB at Nyquist otherwise squashes its pass band).
constexpr double kMagnitudeSpanDb = 80.0;
constexpr double kEstimateSpanDb = 50.0;  ///< d -> d_hat: its band of +-1 dB must be readable
constexpr double kMagnitudeHeadroomDb = 5.0;
constexpr double kLoopGainRangeDb = 60.0;  ///< the loop gain's axis: +-60 dB around its crossover

std::string Fmt(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

Figure MakeBode(const std::string& id, const std::string& title, const std::vector<double>& f,
                const std::vector<Response>& rs, const std::vector<std::string>& labels,
                const std::vector<bool>& dashed, bool phase = true, double span_db = kMagnitudeSpanDb) {
  Figure fig;
  fig.id = id;
  fig.title = title;
  fig.x_label = "frequency (Hz)";
  fig.log_x = true;
  Panel mag{"magnitude (dB)", {}};
  Panel ph{"phase (deg)", {}};
  ph.legend = false;
  const auto phases = Phases(rs);
  double peak = -INFINITY, low = INFINITY;
  for (size_t k = 0; k < rs.size(); ++k) {
    const auto db = Db(rs[k].h);
    for (double v : db)
      if (std::isfinite(v)) peak = std::max(peak, v), low = std::min(low, v);
    mag.series.push_back({labels[k], f, db, static_cast<int>(k), dashed[k], false});
    ph.series.push_back({labels[k], f, phases[k], static_cast<int>(k), dashed[k], false});
  }
  if (std::isfinite(peak) && peak - low > span_db) {
    mag.y_max = std::ceil((peak + kMagnitudeHeadroomDb) / 10.0) * 10.0;
    mag.y_min = mag.y_max - span_db - kMagnitudeHeadroomDb;
  }
  fig.panels.push_back(mag);
  if (phase) fig.panels.push_back(ph);
  return fig;
}

// A series' value at x, interpolated linearly in log x (the Bode grid is log-spaced).
double At(const Series& s, double x) {
  for (size_t i = 1; i < s.x.size(); ++i)
    if (s.x[i] >= x) {
      const double t = (std::log(x) - std::log(s.x[i - 1])) / (std::log(s.x[i]) - std::log(s.x[i - 1]));
      return s.y[i - 1] + t * (s.y[i] - s.y[i - 1]);
    }
  return s.y.empty() ? 0.0 : s.y.back();
}

std::string Hz(double w_rad_s) { return Fmt("%.3g", w_rad_s / (2 * kPi)) + " Hz"; }

std::vector<Complex> Eval(const lft::StateSpace& s, const std::vector<double>& f) {
  const lft::FrequencyEvaluator ev(s);
  std::vector<Complex> h;
  for (double hz : f) h.push_back(ev.AtFrequency(2 * kPi * hz)(0, 0));
  return h;
}

json MarginsJson(const lft::LoopMargins& m) {
  json g = json::array(), p = json::array();
  for (const auto& c : m.gain_crossovers)
    g.push_back({{"w_rad_s", c.w}, {"phase_margin_deg", c.phase_margin_deg}, {"delay_margin_s", c.delay_margin_s}});
  for (const auto& c : m.phase_crossovers) p.push_back({{"w_rad_s", c.w}, {"gain_margin_db", FiniteOrNull(c.gain_margin_db)}});
  return {{"closed_loop_stable", m.closed_loop_stable},
          {"closed_loop_spectral_radius", m.closed_loop_spectral_radius},
          {"gain_margin_db", FiniteOrNull(m.gain_margin_db)},
          {"gain_margin_abs_db", FiniteOrNull(std::abs(m.gain_margin_db))},
          {"gain_margin_w_rad_s", FiniteOrNull(m.gain_margin_w)},
          {"phase_margin_deg", FiniteOrNull(m.phase_margin_deg)},
          {"phase_margin_w_rad_s", FiniteOrNull(m.phase_margin_w)},
          {"delay_margin_s", FiniteOrNull(m.delay_margin_s)},
          {"delay_margin_samples", FiniteOrNull(m.delay_margin_samples)},
          {"disk_margin",
           {{"alpha", m.disk.alpha},
            {"gain_margin_db", FiniteOrNull(m.disk.gain_margin_db)},
            {"phase_margin_deg", m.disk.phase_margin_deg},
            {"w_rad_s", m.disk.w}}},
          {"gain_crossovers", g},
          {"phase_crossovers", p}};
}
}  // namespace

json AnalysisJson(const synth::DobAnalysis& a) {
  const auto& b = a.bandwidth;
  return {{"baseline", MarginsJson(a.baseline)},
          {"dob", MarginsJson(a.with_dob)},
          {"bandwidth",
           {{"d_to_dhat_band_db", synth::kBandDb},
            {"d_to_dhat_band_low_hz", FiniteOrNull(b.band_low_hz)},
            {"d_to_dhat_band_high_hz", FiniteOrNull(b.band_high_hz)},
            {"d_to_dhat_3db_hz", FiniteOrNull(b.bw_3db_hz)},
            {"d_to_dhat_dc_gain_db", FiniteOrNull(b.dc_gain_db)},
            {"d_to_dhat_band_why", b.band_why.empty() ? json(nullptr) : json(b.band_why)},
            {"d_to_dhat_3db_why", b.bw_3db_why.empty() ? json(nullptr) : json(b.bw_3db_why)},
            {"d_to_dhat_peak_db", FiniteOrNull(b.d_peak_db)},
            {"d_to_dhat_peak_hz", FiniteOrNull(b.d_peak_hz)},
            {"n_to_dhat_peak_db", FiniteOrNull(b.n_peak_db)},
            {"n_to_dhat_peak_hz", FiniteOrNull(b.n_peak_hz)}}}};
}

std::vector<FigureFile> DesignFigures(const synth::DobLoops& l, const lft::StateSpace& dob,
                                      const synth::DobAnalysis& an, const std::string& name) {
  const std::string of = name.empty() ? std::string() : ", " + name;  // titles name the design
  const double ts = l.G.Ts, nyq = 0.5 / ts;
  std::vector<double> f;
  for (int i = 0; i < kBodePoints; ++i)
    f.push_back(kBodeMinHz * std::pow(nyq / kBodeMinHz, static_cast<double>(i) / (kBodePoints - 1)));
  std::vector<Complex> gn, ginv;
  const lft::FrequencyEvaluator eg(l.G);
  for (double hz : f) {
    const Complex z = std::polar(1.0, 2 * kPi * hz * ts);
    gn.push_back(synth::GnInvAt(dob, z));
    ginv.push_back(1.0 / eg(z)(0, 0));
  }
  std::vector<FigureFile> out;
  auto add = [&](const std::vector<Response>& rs, Figure fig) { out.push_back({fig.id, Csv(f, rs), std::move(fig)}); };

  const auto& b = an.bandwidth;
  const std::vector<Response> dr{{"d_to_dhat", Eval(l.d_to_dhat, f)}};
  Figure dfig = MakeBode("d_to_dhat", "Disturbance estimation d -> d_hat" + of, f, dr, {"d -> d_hat"}, {false},
                         true, kEstimateSpanDb);
  Panel& dm = dfig.panels[0];
  dm.y_marks = {Mark(synth::kBandDb, "+-" + Fmt("%g", synth::kBandDb) + " dB band"), Mark(-synth::kBandDb, ""),
                Mark(-3.0, "-3 dB")};
  if (std::isfinite(b.bw_3db_hz) && b.bw_3db_hz > 0) {
    dm.notes.push_back({b.bw_3db_hz, -3.0, "-3 dB at " + Fmt("%.3g", b.bw_3db_hz) + " Hz"});
    dfig.panels[0].x_marks.push_back(Mark(b.bw_3db_hz, ""));
    dfig.panels[1].x_marks.push_back(Mark(b.bw_3db_hz, ""));
  }
  if (std::isfinite(b.band_high_hz) && b.band_high_hz > 0)
    dm.notes.push_back(
        {b.band_high_hz, -synth::kBandDb, "+-1 dB band to " + Fmt("%.3g", b.band_high_hz) + " Hz", true, false});
  add(dr, dfig);

  const std::vector<Response> nr{{"n_to_dhat", Eval(l.n_to_dhat, f)}};
  Figure nfig = MakeBode("n_to_dhat", "Noise to estimate n -> d_hat" + of, f, nr, {"n -> d_hat"}, {false});
  if (std::isfinite(b.n_peak_db) && std::isfinite(b.n_peak_hz) && b.n_peak_hz > 0)
    nfig.panels[0].notes.push_back(
        {b.n_peak_hz, b.n_peak_db, "peak " + Fmt("%.3g", b.n_peak_db) + " dB at " + Fmt("%.3g", b.n_peak_hz) + " Hz"});
  add(nr, nfig);

  const std::vector<Response> lr{{"L_baseline", Eval(l.L0, f)}, {"L_dob", Eval(l.L_dob, f)}};
  Figure lfig = MakeBode("loop_gain", "Loop gain at the plant input" + of, f, lr,
                         {"baseline C G", "with DOB (C + D2) G / (1 + D1)"},
                         {true, false});
  // around 0 dB, where the margins are read (the integrator's low-frequency gain is clipped)
  lfig.panels[0].y_min = -kLoopGainRangeDb, lfig.panels[0].y_max = kLoopGainRangeDb;
  lfig.panels[0].y_marks = {Mark(0.0, "0 dB")};
  lfig.panels[1].y_marks = {Mark(-180.0, "-180 deg")};
  // the binding margins of both loops, marked where they are read
  auto mark_margins = [&](const lft::LoopMargins& m, const std::string& who, size_t k) {
    if (!m.closed_loop_stable) return;
    if (std::isfinite(m.phase_margin_deg) && std::isfinite(m.phase_margin_w) && m.phase_margin_w > 0) {
      const double hz = m.phase_margin_w / (2 * kPi);
      const std::string dm = std::isfinite(m.delay_margin_s) && m.delay_margin_s > 0
                                 ? ", DM " + Fmt("%.3g", m.delay_margin_s * 1e3) + " ms"
                                 : "";
      lfig.panels[1].notes.push_back({hz, At(lfig.panels[1].series[k], hz),
                                      who + " PM " + Fmt("%.1f", m.phase_margin_deg) + " deg at " + Hz(m.phase_margin_w) + dm});
      lfig.panels[0].x_marks.push_back(Mark(hz, ""));
    }
    if (std::isfinite(m.gain_margin_db) && std::isfinite(m.gain_margin_w) && m.gain_margin_w > 0) {
      const double hz = m.gain_margin_w / (2 * kPi);
      lfig.panels[0].notes.push_back({hz, At(lfig.panels[0].series[k], hz),
                                      who + " GM " + Fmt("%.1f", m.gain_margin_db) + " dB at " + Hz(m.gain_margin_w)});
      lfig.panels[1].x_marks.push_back(Mark(hz, ""));
    }
  };
  mark_margins(an.baseline, "baseline", 0);
  mark_margins(an.with_dob, "DOB", 1);
  add(lr, lfig);

  const std::vector<Response> sr{{"S_baseline", Eval(l.S0, f)}, {"S_dob", Eval(l.S_dob, f)}};
  Figure sfig = MakeBode("sensitivity", "Input sensitivity 1 / (1 + L)" + of, f, sr, {"baseline", "with DOB"},
                         {true, false}, false);
  sfig.panels[0].y_marks = {Mark(0.0, "0 dB")};
  add(sr, sfig);

  std::vector<Complex> d1 = Eval(l.D1, f), q;
  for (const Complex& c : d1) q.push_back(-c);
  const std::vector<Response> dobr{{"D1", d1}, {"D2", Eval(l.D2, f)}, {"Q", q}};
  add(dobr, MakeBode("dob", "H-inf DOB D = [D1 D2] and its filter Q = -D1" + of, f, dobr,
                     {"D1 (from u_e)", "D2 (from y_m)", "Q = -D1"}, {false, false, true}));
  const std::vector<Response> gr{{"G_inv", ginv}, {"Gn_inv", gn}};
  add(gr, MakeBode("gn_inv", "Reconstructed nominal inverse" + of, f, gr, {"G^-1 (true)", "Gn^-1 = -D1^-1 D2"},
                   {true, false}));

  // poles in the z-plane
  Figure pz;
  pz.id = "poles";
  pz.title = "Poles in the z-plane" + of;
  pz.x_label = "Re z";
  pz.z_plane = true;
  pz.width_px = 640;
  pz.height_px = 640;
  Panel pp{"Im z", {}};
  std::string csv = "set,re,im,abs\n";
  auto poles = [&](const std::string& set, const std::string& label, const lft::StateSpace& s, int color) {
    Series ser{label, {}, {}, color, false, true};
    ser.symbol = color == 0 ? Symbol::kCircle : color == 1 ? Symbol::kCross : Symbol::kPlus;
    for (const auto& p : lft::Poles(s)) {
      ser.x.push_back(p.real());
      ser.y.push_back(p.imag());
      csv += set + "," + Fmt("%.12g", p.real()) + "," + Fmt("%.12g", p.imag()) + "," + Fmt("%.12g", std::abs(p)) + "\n";
    }
    if (!ser.x.empty()) pp.series.push_back(ser);
  };
  poles("dob", "DOB D", dob, 0);
  poles("baseline_loop", "baseline closed loop", l.S0, 1);
  poles("dob_loop", "closed loop with DOB", l.d_to_dhat, 2);
  pz.panels.push_back(pp);
  if (!pp.series.empty()) out.push_back({"poles", csv, pz});
  return out;
}

std::vector<std::string> WriteFigures(const StagedDir& out, const std::string& subdir,
                                      const std::vector<FigureFile>& figures) {
  std::filesystem::create_directories(out.File(subdir));
  std::vector<std::string> files;
  for (const auto& ff : figures) {
    const std::string stem = subdir == "." ? ff.stem : subdir + "/" + ff.stem;
    out.WriteText(stem + ".csv", ff.csv);
    WriteSvg(ff.figure, out.File(stem + ".svg").string());
    files.push_back(stem + ".csv");
    files.push_back(stem + ".svg");
  }
  return files;
}

}  // namespace hinfdob::io
