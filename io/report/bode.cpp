#include "io/report/bode.h"

#include <cmath>
#include <complex>
#include <filesystem>
#include <functional>

#include "io/format/json_path.h"
#include "io/report/plot.h"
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

Figure BodeFigure(const std::string& title, const std::vector<double>& f, const std::vector<Response>& rs,
                  const std::vector<std::string>& labels, const std::vector<bool>& dashed, bool phase = true,
                  std::vector<double> marks = {}) {
  Figure fig;
  fig.title = title;
  fig.x_label = "frequency (Hz)";
  fig.log_x = true;
  Panel mag{"magnitude (dB)", {}, true, 0.0, 0.0, marks};
  Panel ph{"phase (deg)", {}, false, 0.0, 0.0, {}};
  const auto phases = Phases(rs);
  for (size_t k = 0; k < rs.size(); ++k) {
    mag.series.push_back({labels[k], f, Db(rs[k].h), static_cast<int>(k), dashed[k], false});
    ph.series.push_back({labels[k], f, phases[k], static_cast<int>(k), dashed[k], false});
  }
  fig.panels.push_back(mag);
  if (phase) fig.panels.push_back(ph);
  return fig;
}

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

std::vector<std::string> WriteBode(const StagedDir& out, const std::string& subdir, const synth::DobLoops& l,
                                   const lft::StateSpace& dob, const std::string& name) {
  const std::string of = name.empty() ? std::string() : ", " + name;  // titles name the design
  std::filesystem::create_directories(out.File(subdir));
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
  std::vector<std::string> files;
  auto emit = [&](const std::string& stem, const std::vector<Response>& rs, const Figure& fig) {
    out.WriteText(subdir + "/" + stem + ".csv", Csv(f, rs));
    WriteSvg(fig, out.File(subdir + "/" + stem + ".svg").string());
    files.push_back(subdir + "/" + stem + ".csv");
    files.push_back(subdir + "/" + stem + ".svg");
  };
  const std::vector<Response> dobr{{"D1", Eval(l.D1, f)}, {"D2", Eval(l.D2, f)}};
  emit("dob", dobr, BodeFigure("H-inf DOB D = [D1 D2]" + of, f, dobr, {"D1 (from u_e)", "D2 (from y_m)"}, {false, false}));
  const std::vector<Response> gr{{"G_inv", ginv}, {"Gn_inv", gn}};
  emit("gn_inv", gr,
       BodeFigure("Reconstructed nominal inverse" + of, f, gr, {"G^-1 (true)", "Gn^-1 = -D1^-1 D2"},
                  {true, false}));
  const std::vector<Response> dr{{"d_to_dhat", Eval(l.d_to_dhat, f)}};
  emit("d_to_dhat", dr,
       BodeFigure("Disturbance estimation d -> d_hat" + of, f, dr, {"d -> d_hat"}, {false}, true,
                  {-3.0, -synth::kBandDb, synth::kBandDb}));
  const std::vector<Response> nr{{"n_to_dhat", Eval(l.n_to_dhat, f)}};
  emit("n_to_dhat", nr, BodeFigure("Noise to estimate n -> d_hat" + of, f, nr, {"n -> d_hat"}, {false}));
  const std::vector<Response> lr{{"L_baseline", Eval(l.L0, f)}, {"L_dob", Eval(l.L_dob, f)}};
  emit("loop_gain", lr,
       BodeFigure("Loop gain at the plant input" + of, f, lr, {"baseline C G", "with DOB (C + D2) G / (1 + D1)"},
                  {true, false}, true, {0.0}));
  const std::vector<Response> sr{{"S_baseline", Eval(l.S0, f)}, {"S_dob", Eval(l.S_dob, f)}};
  emit("sensitivity", sr,
       BodeFigure("Input sensitivity 1 / (1 + L)" + of, f, sr, {"baseline", "with DOB"}, {true, false}, false, {0.0}));
  return files;
}

}  // namespace hinfdob::io
