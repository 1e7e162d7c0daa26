#include "lft/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/interconnect.h"

namespace hinfdob::lft {

Complex Evaluate(const Tf& h, Complex z) { return PolyEval(h.num, z) / PolyEval(h.den, z); }

Complex Evaluate(const Zpk& h, Complex z) {
  Complex v = h.gain;
  for (const auto& r : h.zeros) v *= (z - r);
  for (const auto& r : h.poles) v /= (z - r);
  return v;
}

Zpk TfToZpk(const Tf& h) {
  Zpk out;
  out.Ts = h.Ts;
  Eigen::Index d0 = 0;
  while (d0 < h.den.size() && h.den[d0] == 0.0) ++d0;
  if (d0 == h.den.size()) throw std::invalid_argument("TfToZpk: denominator is zero");
  Eigen::VectorXd den = h.den.tail(h.den.size() - d0);
  Eigen::Index n0 = 0;
  while (n0 < h.num.size() && h.num[n0] == 0.0) ++n0;
  out.poles = PolyRoots(den);
  if (n0 == h.num.size()) {
    out.gain = 0.0;
    return out;
  }
  Eigen::VectorXd num = h.num.tail(h.num.size() - n0);
  out.zeros = PolyRoots(num);
  out.gain = num[0] / den[0];
  return out;
}

Tf ZpkToTf(const Zpk& h) {
  Tf out;
  out.Ts = h.Ts;
  out.num = h.gain * PolyFromRoots(h.zeros);
  out.den = PolyFromRoots(h.poles);
  return out;
}

namespace {

struct Section {
  Roots poles;  // 1 real, 2 real, or a conjugate pair (+im first)
  Roots zeros;  // at most poles.size()
};

bool IsComplex(const Complex& r) { return r.imag() != 0.0; }

// Distance from a set of roots to another root, for pairing zeros with poles.
double Dist(const Roots& poles, const Complex& z) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& p : poles) d = std::min(d, std::abs(p - z));
  return d;
}

StateSpace RealizeSection(const Section& s, double ts) {
  Eigen::VectorXd num = PolyFromRoots(s.zeros);
  Eigen::VectorXd den = PolyFromRoots(s.poles);
  const Eigen::Index np = den.size() - 1;
  const Eigen::Index nz = num.size() - 1;
  const double d = (nz == np) ? 1.0 : 0.0;
  // remainder r(z) = num - d den, degree < np, stored as r[0] z^(np-1) + ... + r[np-1]
  Eigen::VectorXd padded = Eigen::VectorXd::Zero(np + 1);
  padded.tail(nz + 1) = num;
  Eigen::VectorXd r = (padded - d * den).tail(np);
  Eigen::MatrixXd A(np, np), B(np, 1), C(1, np), D(1, 1);
  D(0, 0) = d;
  if (np == 1) {
    A(0, 0) = s.poles[0].real();
    B(0, 0) = 1.0;
    C(0, 0) = r[0];
  } else if (IsComplex(s.poles[0])) {
    const double sig = s.poles[0].real(), om = std::abs(s.poles[0].imag());
    const double r1 = r[0], r0 = r[1];
    A << sig, om, -om, sig;
    B << 0.0, 1.0;
    C << (r0 + r1 * sig) / om, r1;
  } else {
    const double p1 = s.poles[0].real(), p2 = s.poles[1].real();
    const double r1 = r[0], r0 = r[1];
    A << p1, 1.0, 0.0, p2;
    B << 0.0, 1.0;
    C << r0 + r1 * p1, r1;
  }
  return StateSpace(A, B, C, D, ts);
}

}  // namespace

StateSpace ZpkToSs(const Zpk& h) {
  if (h.zeros.size() > h.poles.size())
    throw std::invalid_argument("ZpkToSs: improper model (" + std::to_string(h.zeros.size()) + " zeros, " +
                                std::to_string(h.poles.size()) + " poles)");
  if (h.gain == 0.0 || h.poles.empty()) {
    Eigen::MatrixXd d(1, 1);
    d(0, 0) = h.poles.empty() ? h.gain : 0.0;
    return StateSpace::Gain(d, h.Ts);
  }
  Roots poles = h.poles, zeros = h.zeros;
  SortRoots(poles);
  SortRoots(zeros);
  // Pole groups: conjugate pairs, then real poles.
  std::vector<Section> sections;
  std::vector<Complex> real_poles;
  for (size_t i = 0; i < poles.size(); ++i) {
    if (IsComplex(poles[i])) {
      sections.push_back({{poles[i], poles[i + 1]}, {}});
      ++i;
    } else {
      real_poles.push_back(poles[i]);
    }
  }
  std::vector<std::pair<Complex, Complex>> zpairs;
  std::vector<Complex> zreal;
  for (size_t i = 0; i < zeros.size(); ++i) {
    if (IsComplex(zeros[i])) {
      zpairs.push_back({zeros[i], zeros[i + 1]});
      ++i;
    } else {
      zreal.push_back(zeros[i]);
    }
  }
  // A complex zero pair needs a second-order section: merge real poles into pairs
  // when there are more complex zero pairs than complex pole pairs.
  const size_t complex_sections = sections.size();
  size_t need_merge = zpairs.size() > complex_sections ? zpairs.size() - complex_sections : 0;
  size_t rp = 0;
  for (; need_merge > 0 && rp + 1 < real_poles.size(); --need_merge, rp += 2)
    sections.push_back({{real_poles[rp], real_poles[rp + 1]}, {}});
  for (; rp < real_poles.size(); ++rp) sections.push_back({{real_poles[rp]}, {}});
  // Complex zero pairs to the nearest second-order section with room for two zeros.
  for (const auto& zp : zpairs) {
    size_t best = sections.size();
    for (size_t s = 0; s < sections.size(); ++s) {
      if (sections[s].poles.size() - sections[s].zeros.size() < 2) continue;
      if (best == sections.size() || Dist(sections[s].poles, zp.first) < Dist(sections[best].poles, zp.first))
        best = s;
    }
    if (best == sections.size()) throw std::logic_error("ZpkToSs: cannot place complex zero pair");
    sections[best].zeros.push_back(zp.first);
    sections[best].zeros.push_back(zp.second);
  }
  // Real zeros to the nearest section with room for one.
  for (const auto& z : zreal) {
    size_t best = sections.size();
    for (size_t s = 0; s < sections.size(); ++s) {
      if (sections[s].poles.size() == sections[s].zeros.size()) continue;
      if (best == sections.size() || Dist(sections[s].poles, z) < Dist(sections[best].poles, z)) best = s;
    }
    if (best == sections.size()) throw std::logic_error("ZpkToSs: cannot place real zero");
    sections[best].zeros.push_back(z);
  }
  StateSpace sys = RealizeSection(sections[0], h.Ts);
  for (size_t s = 1; s < sections.size(); ++s) sys = Series(sys, RealizeSection(sections[s], h.Ts));
  sys.C *= h.gain;
  sys.D *= h.gain;
  return Balance(sys);
}

StateSpace TfToSs(const Tf& h) { return ZpkToSs(TfToZpk(h)); }

Zpk SsToZpk(const StateSpace& sys) {
  if (sys.inputs() != 1 || sys.outputs() != 1)
    throw std::invalid_argument("SsToZpk: model must be SISO, got " + std::to_string(sys.outputs()) + "x" +
                                std::to_string(sys.inputs()));
  // Balance first: rank decisions of the staircase are relative to ||A||, ||B||,
  // and a badly scaled basis (states scaled by 1e3 and 1e-3) would lose modes.
  StateSpace m = MinimalRealization(Balance(sys));
  Zpk out;
  out.Ts = sys.Ts;
  if (m.order() == 0 || m.C.norm() == 0.0 || m.B.norm() == 0.0) {
    out.gain = m.D(0, 0);
    return out;
  }
  out.poles = Poles(m);
  double rpole = 1.0;
  for (const auto& r : out.poles) rpole = std::max(rpole, std::abs(r));
  // A numerically zero first Markov parameter (C B ~ 1e-15 |C| |B|) comes out
  // of the pencil as a huge finite zero; it is a zero at infinity.
  for (const auto& z : InvariantZeros(m))
    if (std::abs(z) <= kZeroAtInfinityRatio * rpole) out.zeros.push_back(z);
  // The gain by least squares over points on the unit circle, where both the
  // state space and the unit-gain zpk are evaluated at moderate magnitudes
  // (a single point outside every root would be at ~2 max|root| and lose the
  // gain to rounding when a root is large).
  Zpk unit = out;
  unit.gain = 1.0;
  const FrequencyEvaluator ev(m);
  double num = 0.0, den = 0.0;
  for (int i = 0; i < kGainMatchPoints; ++i) {
    const Complex z = std::polar(1.0, 3.14159265358979323846 * (i + 0.5) / kGainMatchPoints);
    const Complex g = ev(z)(0, 0), e = Evaluate(unit, z);
    if (!std::isfinite(std::abs(g)) || !std::isfinite(std::abs(e))) continue;
    num += (std::conj(e) * g).real();
    den += std::norm(e);
  }
  out.gain = den > 0 ? num / den : 0.0;
  return out;
}

Tf SsToTf(const StateSpace& sys) { return ZpkToTf(SsToZpk(sys)); }

Tf Bilinear(const Eigen::VectorXd& num_s, const Eigen::VectorXd& den_s, double ts) {
  if (den_s.size() == 0 || den_s[0] == 0.0 || num_s.size() > den_s.size() || !(ts > 0))
    throw std::invalid_argument("Bilinear: needs a proper H(s) with a nonzero leading denominator and ts > 0");
  const Eigen::Index N = den_s.size() - 1;
  const double c = 2.0 / ts;
  Eigen::VectorXd zm1(2), zp1(2);
  zm1 << 1.0, -1.0;
  zp1 << 1.0, 1.0;
  // sum_i a_i s^i  ->  sum_i a_i c^i (z-1)^i (z+1)^(N-i)
  auto map = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(N + 1);
    const Eigen::Index deg = p.size() - 1;
    for (Eigen::Index k = 0; k <= deg; ++k) {
      const Eigen::Index i = deg - k;  // p[k] multiplies s^i
      Eigen::VectorXd term = Eigen::VectorXd::Constant(1, p[k] * std::pow(c, static_cast<double>(i)));
      for (Eigen::Index a = 0; a < i; ++a) term = PolyMul(term, zm1);
      for (Eigen::Index b = 0; b < N - i; ++b) term = PolyMul(term, zp1);
      out += term;
    }
    return out;
  };
  Tf h;
  h.num = map(num_s);
  h.den = map(den_s);
  h.num /= h.den[0];
  h.den /= h.den[0];
  h.Ts = ts;
  return h;
}

}  // namespace hinfdob::lft
