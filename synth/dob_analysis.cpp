#include "synth/dob_analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;

lft::StateSpace One(double ts) { return lft::StateSpace::Gain(Eigen::MatrixXd::Identity(1, 1), ts); }

lft::StateSpace Negate(lft::StateSpace s) {
  s.C = -s.C;
  s.D = -s.D;
  return s;
}

double Db(double mag) { return 20.0 * std::log10(mag); }
}  // namespace

lft::StateSpace DobLoopGain(const lft::StateSpace& G, const lft::StateSpace& C, const lft::StateSpace& dob) {
  // Through Connect with ONE copy of the DOB's states: building it from D1 and
  // D2 separately would duplicate them, and an unstable DOB would then leave
  // hidden unstable modes that make 1/(1 + L) look unstable when the loop is not.
  const lft::StateSpace S = lft::Append(lft::Append(G, C), dob);
  // block inputs [g_in, c_in, dob_u_e, dob_y_m], outputs [v, u, d_hat]; w = the plant input
  Eigen::MatrixXd Hy(4, 3), Hw(4, 1), Ky(1, 3), Kw = Eigen::MatrixXd::Zero(1, 1);
  Hy << 0, 0, 0,  // g_in = w
      -1, 0, 0,   // c_in = -y_m (u = -C y_m)
      0, 1, -1,   // u_e = u - d_hat
      1, 0, 0;    // y_m = v
  Hw << 1, 0, 0, 0;
  Ky << 0, -1, 1;  // -u_e: negative-feedback loop gain
  return lft::Balance(lft::Connect(S, Hy, Hw, Ky, Kw));
}

DobLoops BuildDobLoops(const DobModels& m, const lft::StateSpace& dob) {
  DobLoops l;
  const double ts = m.plant.Ts;
  l.G = m.plant;
  l.C = m.baseline;
  l.D1 = lft::Select(dob, {0}, {0});
  l.D2 = lft::Select(dob, {0}, {1});
  l.L0 = lft::Series(l.G, l.C);
  l.L_dob = DobLoopGain(l.G, l.C, dob);
  l.S0 = lft::Feedback(One(ts), l.L0, -1);
  l.S_dob = lft::Feedback(One(ts), l.L_dob, -1);
  // The generalized plant with unit weights maps [n, d, d_hat] to [z = d - d_hat, u_e, y_m].
  const DobModels unit{m.plant, m.baseline, One(ts), One(ts)};
  const lft::StateSpace cl = lft::LftLower(BuildGeneralizedPlant(unit).P, dob);
  l.n_to_dhat = Negate(lft::Select(cl, {0}, {0}));
  l.d_to_dhat = lft::Parallel(One(ts), Negate(lft::Select(cl, {0}, {1})));
  return l;
}

EstimationBandwidth Bandwidth(const DobLoops& l) {
  EstimationBandwidth b;
  const double ts = l.G.Ts, to_hz = 1.0 / (2.0 * kPi);
  const lft::FrequencyEvaluator ev(l.d_to_dhat);
  auto mag_db = [&](double w) { return Db(std::abs(ev.AtFrequency(w)(0, 0))); };
  const double w_lo = 1e-6 * kPi / ts;  // the crossing search's lower end
  // +-1 dB band: walk the merged crossings of both levels from the low end.
  std::vector<double> cr = lft::MagnitudeCrossings(l.d_to_dhat, std::pow(10.0, kBandDb / 20.0));
  for (double w : lft::MagnitudeCrossings(l.d_to_dhat, std::pow(10.0, -kBandDb / 20.0))) cr.push_back(w);
  std::sort(cr.begin(), cr.end());
  bool inside = std::abs(mag_db(w_lo)) <= kBandDb;
  b.band_low_hz = inside ? 0.0 : std::nan("");
  b.band_high_hz = std::nan("");
  for (double w : cr) {
    if (!inside) {
      b.band_low_hz = w * to_hz;
      inside = true;
    } else {
      b.band_high_hz = w * to_hz;
      break;
    }
  }
  if (inside && std::isnan(b.band_high_hz)) b.band_high_hz = kPi / ts * to_hz;  // in band up to Nyquist
  {
    const lft::Complex dc = ev(lft::Complex(1.0, 0.0))(0, 0);
    b.dc_gain_db = std::isfinite(std::abs(dc)) ? Db(std::abs(dc)) : mag_db(w_lo);
  }
  char why[160];
  if (std::isnan(b.band_low_hz)) {
    std::snprintf(why, sizeof why, "d_hat never comes within +-%.0f dB of d (DC gain %.2f dB)", kBandDb, b.dc_gain_db);
    b.band_why = why;
  }
  // -3 dB: the first downward crossing
  b.bw_3db_hz = std::nan("");
  const double l3 = std::pow(10.0, -3.0 / 20.0);
  for (double w : lft::MagnitudeCrossings(l.d_to_dhat, l3))
    if (mag_db(w * 1.0001) < -3.0) {
      b.bw_3db_hz = w * to_hz;
      break;
    }
  if (std::isnan(b.bw_3db_hz)) {
    std::snprintf(why, sizeof why, "|d -> d_hat| never falls below -3 dB%s",
                  mag_db(w_lo) < -3.0 ? " from above: it starts below it" : " up to Nyquist");
    b.bw_3db_why = why;
  }
  const lft::HinfNormResult hd = lft::HinfNorm(l.d_to_dhat), hn = lft::HinfNorm(l.n_to_dhat);
  b.d_peak_db = Db(hd.value), b.d_peak_hz = hd.peak_w * to_hz;
  b.n_peak_db = Db(hn.value), b.n_peak_hz = hn.peak_w * to_hz;
  return b;
}

DobAnalysis AnalyzeDob(const DobModels& m, const lft::StateSpace& dob) { return Analyze(BuildDobLoops(m, dob)); }

DobAnalysis Analyze(const DobLoops& l) {
  DobAnalysis a;
  // The DOB loop's margins (the largest system: plant, PID and DOB) on a second
  // thread while the baseline's and the bandwidth are computed here; pure
  // functions of their inputs, the same numbers either way.
  std::future<lft::LoopMargins> with_dob = std::async(std::launch::async, [&l] { return lft::Margins(l.L_dob); });
  a.baseline = lft::Margins(l.L0);
  a.bandwidth = Bandwidth(l);
  a.with_dob = with_dob.get();
  return a;
}

}  // namespace hinfdob::synth
