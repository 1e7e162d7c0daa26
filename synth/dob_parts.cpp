#include "synth/dob_parts.h"

#include <cmath>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/interconnect.h"

namespace hinfdob::synth {

namespace {
SisoPart Make(const lft::StateSpace& s) {
  SisoPart p;
  p.ss = lft::Balance(lft::MinimalRealization(s));
  p.zpk = lft::SsToZpk(p.ss);
  p.spectral_radius = lft::SpectralRadius(p.ss);
  p.stable = p.spectral_radius < 1.0;
  return p;
}
}  // namespace

DobParts SplitDob(const lft::StateSpace& dob) {
  DobParts d;
  const lft::StateSpace d1 = lft::SelectInputs(dob, {0});
  const lft::StateSpace d2 = lft::SelectInputs(dob, {1});
  d.D1 = Make(d1);
  d.D2 = Make(d2);
  lft::StateSpace q = d.D1.ss;
  q.C = -q.C;
  q.D = -q.D;
  d.Q = Make(q);
  d.d1_feedthrough = d1.D(0, 0);
  const double scale = std::max(1.0, d1.C.norm() + d1.B.norm());
  if (std::abs(d.d1_feedthrough) > kFeedthroughZeroTol * scale) {
    // D1^-1 = (A - B D^-1 C, B D^-1, -D^-1 C, D^-1); Gn^-1 = -(D1^-1 D2).
    const lft::StateSpace& a = d.D1.ss;
    const double di = 1.0 / a.D(0, 0);
    const lft::StateSpace inv(a.A - a.B * di * a.C, a.B * di, -di * a.C, Eigen::MatrixXd::Constant(1, 1, di), a.Ts);
    lft::StateSpace g = lft::Series(d.D2.ss, inv);
    g.C = -g.C;
    g.D = -g.D;
    d.Gn_inv = Make(g);
  } else {
    d.Gn_inv.proper = false;
    // zeros/poles of -D2/D1 from the parts' zpk: zeros of D2 and poles of D1 over zeros of D1 and poles of D2
    lft::Zpk z;
    z.Ts = dob.Ts;
    z.gain = -d.D2.zpk.gain / d.D1.zpk.gain;
    z.zeros = d.D2.zpk.zeros;
    z.zeros.insert(z.zeros.end(), d.D1.zpk.poles.begin(), d.D1.zpk.poles.end());
    z.poles = d.D1.zpk.zeros;
    z.poles.insert(z.poles.end(), d.D2.zpk.poles.begin(), d.D2.zpk.poles.end());
    lft::SortRoots(z.zeros);
    lft::SortRoots(z.poles);
    d.Gn_inv.zpk = z;
    double rho = 0.0;
    for (const auto& p : z.poles) rho = std::max(rho, std::abs(p));
    d.Gn_inv.spectral_radius = rho;
    d.Gn_inv.stable = rho < 1.0;
  }
  return d;
}

lft::Complex GnInvAt(const lft::StateSpace& dob, lft::Complex z) {
  const Eigen::MatrixXcd g = lft::FrequencyResponse(dob, z);
  return -g(0, 1) / g(0, 0);
}

}  // namespace hinfdob::synth
