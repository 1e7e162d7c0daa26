#include "io/c_header.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::io {

namespace {
using Eigen::MatrixXd;
using lft::Complex;

// Above this condition number of the eigenvector basis the modal form would
// amplify rounding more than the balanced realization does: keep the latter.
constexpr double kModalBasisMaxCond = 1e8;

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

// "%.9g" as a C float literal (always with a '.' or an exponent).
std::string F(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.9g", static_cast<double>(static_cast<float>(v)));
  std::string s = b;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s + "f";
}
namespace {
std::string G17(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string G6(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

lft::StateSpace ModalForm(const lft::StateSpace& sys, std::vector<int>* near_integrator) {
  const int n = static_cast<int>(sys.order());
  if (near_integrator) near_integrator->clear();
  if (n == 0) return sys;
  Eigen::EigenSolver<MatrixXd> es(sys.A);
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  const auto& ev = es.eigenvalues();
  // Deterministic order: by real part, then |imag|; the +imag member represents a pair.
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    if (ev[a].real() != ev[b].real()) return ev[a].real() < ev[b].real();
    return ev[a].imag() > ev[b].imag();
  });
  MatrixXd T(n, n), Am = MatrixXd::Zero(n, n);
  int col = 0;
  std::vector<std::pair<int, int>> blocks;  // (start, size)
  for (int k : idx) {
    const Complex l = ev[k];
    if (l.imag() < 0) continue;
    const Eigen::VectorXcd v = es.eigenvectors().col(k);
    if (l.imag() == 0) {
      T.col(col) = v.real().normalized();
      Am(col, col) = l.real();
      blocks.push_back({col, 1});
      col += 1;
    } else {
      const double nv = v.norm();
      T.col(col) = v.real() / nv;
      T.col(col + 1) = v.imag() / nv;
      Am(col, col) = Am(col + 1, col + 1) = l.real();
      Am(col, col + 1) = l.imag();
      Am(col + 1, col) = -l.imag();
      blocks.push_back({col, 2});
      col += 2;
    }
  }
  Eigen::JacobiSVD<MatrixXd> svd(T);
  const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
  if (col != n || !(cond < kModalBasisMaxCond)) return lft::Balance(sys);
  Eigen::PartialPivLU<MatrixXd> lu(T);
  MatrixXd B = lu.solve(sys.B), C = sys.C * T;
  for (const auto& [s0, sz] : blocks) {
    const double nb = B.middleRows(s0, sz).norm(), nc = C.middleCols(s0, sz).norm();
    if (nb > 0 && nc > 0) {
      const double f = std::sqrt(nb / nc);  // x = f x~: B rows / f, C columns * f
      B.middleRows(s0, sz) /= f;
      C.middleCols(s0, sz) *= f;
    }
    if (near_integrator && std::abs(Complex(Am(s0, s0), sz == 2 ? Am(s0, s0 + 1) : 0.0) - 1.0) < kNearIntegratorDistance)
      for (int j = 0; j < sz; ++j) near_integrator->push_back(s0 + j);
  }
  return lft::StateSpace(Am, B, C, sys.D, sys.Ts);
}

std::vector<std::array<double, 5>> ZpkToSos(const lft::Zpk& h) {
  lft::Roots p = h.poles, z = h.zeros;
  // A strictly proper part (fewer zeros than poles, e.g. D1 and Q of the
  // estimator-form DOB) gets zeros at INFINITY: a missing factor (z - z_i) is a
  // delay in the z^-1 form. scipy pads zeros at the origin instead, which is
  // right for its z^-1 zpk convention but an advance of one sample per missing
  // zero for H = k prod(z - z_i) / prod(z - p_i), ours.
  const Complex kAtInfinity(std::numeric_limits<double>::infinity(), 0.0);
  while (z.size() < p.size()) z.push_back(kAtInfinity);
  while (p.size() < z.size()) p.push_back(0.0);
  if (p.size() % 2) {
    p.push_back(0.0);
    z.push_back(0.0);
  }
  const size_t ns = p.size() / 2;
  std::vector<std::array<double, 5>> sos(ns);
  auto take = [](lft::Roots& r, size_t i) {
    const Complex v = r[i];
    r.erase(r.begin() + static_cast<long>(i));
    return v;
  };
  auto nearest = [](const lft::Roots& r, Complex to, int kind) {  // kind: 0 any, 1 real only
    size_t best = r.size();
    for (size_t i = 0; i < r.size(); ++i) {
      if (kind == 1 && r[i].imag() != 0.0) continue;
      if (best == r.size() || std::abs(r[i] - to) < std::abs(r[best] - to)) best = i;
    }
    return best;
  };
  auto conj_of = [](const lft::Roots& r, Complex v) {
    size_t best = 0;
    for (size_t i = 0; i < r.size(); ++i)
      if (std::abs(r[i] - std::conj(v)) < std::abs(r[best] - std::conj(v))) best = i;
    return best;
  };
  for (size_t si = ns; si-- > 0;) {
    // pole closest to the unit circle goes last
    size_t i1 = 0;
    for (size_t i = 1; i < p.size(); ++i)
      if (std::abs(1.0 - std::abs(p[i])) < std::abs(1.0 - std::abs(p[i1]))) i1 = i;
    const Complex p1 = take(p, i1);
    Complex p2 = 0.0;
    if (p1.imag() != 0.0) {
      p2 = take(p, conj_of(p, p1));
    } else {
      const size_t j = nearest(p, p1, 1);
      p2 = j < p.size() ? take(p, j) : Complex(0.0);
    }
    const size_t k1 = nearest(z, p1, 0);
    const Complex z1 = take(z, k1);
    Complex z2 = 0.0;
    if (z1.imag() != 0.0) {
      z2 = take(z, conj_of(z, z1));
    } else {
      const size_t k2 = nearest(z, p2, 1);
      z2 = k2 < z.size() ? take(z, k2) : Complex(0.0);
    }
    const Complex as = -(p1 + p2), ap = p1 * p2;
    const bool inf1 = std::isinf(z1.real()), inf2 = std::isinf(z2.real());
    if (inf1 && inf2) {
      sos[si] = {0.0, 0.0, 1.0, as.real(), ap.real()};  // 1 / ((z - p1)(z - p2)) = z^-2 / (...)
    } else if (inf1 || inf2) {
      const Complex zf = inf1 ? z2 : z1;  // (z - zf) / ((z - p1)(z - p2))
      sos[si] = {0.0, 1.0, -zf.real(), as.real(), ap.real()};
    } else {
      const Complex bs = -(z1 + z2), bp = z1 * z2;
      sos[si] = {1.0, bs.real(), bp.real(), as.real(), ap.real()};
    }
  }
  for (int k = 0; k < 3; ++k) sos[0][k] *= h.gain;
  return sos;
}

Float32Check CheckFloat32(const synth::GeneralizedPlant& gp, const lft::StateSpace& m, double gamma) {
  Float32Check f;
  auto round = [](MatrixXd a) {
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = static_cast<double>(static_cast<float>(a.data()[i]));
    return a;
  };
  const lft::StateSpace kf(round(m.A), round(m.B), round(m.C), round(m.D), m.Ts);
  const lft::StateSpace cl = lft::LftLower(gp.P, kf);
  f.spectral_radius = lft::SpectralRadius(cl);
  f.stable = f.spectral_radius < 1.0;
  f.gamma = lft::HinfNorm(cl).value;
  f.gamma_rel_change = std::abs(f.gamma / gamma - 1.0);
  const lft::Roots a = lft::Poles(m), b = lft::Poles(kf);
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) f.max_pole_shift = std::max(f.max_pole_shift, std::abs(a[i] - b[i]));
  return f;
}

void SelfTestInput(int k, double* u, double* y_m) {
  *u = 0.05 + 0.1 * std::sin(0.3 * k);
  *y_m = -0.1 + 0.2 * std::cos(0.17 * k);
}

std::string GenerateHeader(const Spec& spec, const lft::StateSpace& m, const std::vector<int>& integrators,
                           const synth::DobParts& parts, double gamma, const Float32Check& f32, bool f64) {
  // stem: every identifier starts with it; the double variant can be included beside the float one.
  const std::string nm = spec.name + (f64 ? "_dob_f64" : "_dob"), NM = Upper(nm);
  const std::string T = f64 ? "double" : "float";
  auto F = [f64](double v) {
    if (!f64) return io::F(v);
    std::string s = G17(v);
    if (s.find_first_of(".eE") == std::string::npos) s += ".0";
    return s;
  };
  const int n = static_cast<int>(m.order());
  const double d1 = m.D(0, 0), d2 = m.D(0, 1);
  std::ostringstream o;
  o << "/* " << nm << ".h: GENERATED by hinfdob " << HINFDOB_VERSION << ", DO NOT EDIT.\n"
    << " *\n"
    << " * spec sha256   " << spec.sha256 << "\n"
    << " * sample time   " << G17(spec.sample_time) << " s\n"
    << " * gamma         " << G17(gamma) << " (verified closed-loop H-inf norm, double precision)\n"
    << " * realization   real modal form (1x1 / 2x2 [s w; -w s] blocks), states scaled so |B_i| = |C_i|\n"
    << " * signals       inputs u (baseline controller output this sample) and y_m (measurement);\n"
    << " *               output d_hat; send u_e = u - d_hat to the plant. The DOB itself is\n"
    << " *               d_hat = D1 u_e + D2 y_m; the algebraic loop through D1(inf) is solved inside.\n"
    << " * float32 check DOB rounded to float32, closed with the plant in double:\n"
    << " *               " << (f32.stable ? "stable" : "UNSTABLE") << ", spectral radius " << G6(f32.spectral_radius)
    << ", gamma " << G6(f32.gamma) << " (relative change " << G6(f32.gamma_rel_change) << "),\n"
    << " *               largest DOB pole shift " << G6(f32.max_pole_shift) << "\n"
    << " * precision     " << T << (f64 ? " (double-precision variant; the float32 check above is for the float header)" : "") << "\n"
    << " * C99, no allocation, no libc beyond <stdint.h>/<string.h>.\n"
    << " */\n";
  o << "#ifndef " << NM << "_H\n#define " << NM << "_H\n\n#include <stdint.h>\n#include <string.h>\n\n";
  o << "#define " << NM << "_N " << n << "\n";
  o << "#define " << NM << "_TS " << F(spec.sample_time) << "\n";
  o << "/* 1/(1 + D1(inf)): d_hat = (C x + D1(inf) u + D2(inf) y_m) * LOOP_FACTOR */\n";
  o << "#define " << NM << "_LOOP_FACTOR " << F(1.0 / (1.0 + d1)) << "\n";
  o << "/* states of modes within " << G6(kNearIntegratorDistance) << " of z = 1 (reset or clamp these) */\n";
  o << "#define " << NM << "_NUM_INTEGRATOR_STATES " << integrators.size() << "\n";
  o << "static const int " << nm << "_integrator_states[" << std::max<size_t>(1, integrators.size()) << "] = {";
  if (integrators.empty()) o << "-1";
  for (size_t i = 0; i < integrators.size(); ++i) o << (i ? ", " : "") << integrators[i];
  o << "};\n\n";
  auto arr = [&](const std::string& name, const MatrixXd& a) {
    o << "static const " << T << " " << nm << "_" << name << "[" << std::max<Eigen::Index>(1, a.size()) << "] = {";
    if (a.size() == 0) o << "0.0f";
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      for (Eigen::Index j = 0; j < a.cols(); ++j) o << ((i || j) ? ", " : "") << F(a(i, j));
    o << "};\n";
  };
  o << "/* row-major state space: x+ = A x + B [u_e; y_m], d_hat = C x + D [u_e; y_m] */\n";
  arr("A", m.A);
  arr("B", m.B);
  arr("C", m.C);
  arr("D", m.D);
  o << "\ntypedef struct { " << T << " x[" << std::max(1, n) << "]; } " << nm << "_state;\n\n";
  o << "static inline void " << nm << "_reset(" << nm << "_state *s) { memset(s, 0, sizeof *s); }\n\n";
  o << "/* u: baseline output this sample, y_m: measurement this sample. Returns d_hat. */\n";
  o << "static inline " << T << " " << nm << "_step(" << nm << "_state *s, " << T << " u, " << T << " y_m) {\n";
  o << "  " << T << " xn[" << std::max(1, n) << "];\n  " << T << " d_hat = " << nm << "_D[0] * u + " << nm << "_D[1] * y_m;\n";
  o << "  " << T << " u_e;\n  int i, j;\n";
  o << "  for (i = 0; i < " << n << "; ++i) d_hat += " << nm << "_C[i] * s->x[i];\n";
  o << "  d_hat *= " << NM << "_LOOP_FACTOR;\n  u_e = u - d_hat;\n";
  o << "  for (i = 0; i < " << n << "; ++i) {\n    " << T << " acc = " << nm << "_B[2 * i] * u_e + " << nm
    << "_B[2 * i + 1] * y_m;\n";
  o << "    for (j = 0; j < " << n << "; ++j) acc += " << nm << "_A[i * " << n << " + j] * s->x[j];\n";
  o << "    xn[i] = acc;\n  }\n";
  if (n > 0) o << "  memcpy(s->x, xn, sizeof s->x);\n";
  else o << "  (void)xn;\n";
  o << "  return d_hat;\n}\n\n";
  (void)d2;
  // SOS tables
  o << "/* Second-order sections, CMSIS-DSP biquad order {b0, b1, b2, a1, a2} with a1, a2 NEGATED\n"
    << " * (y = b0 x + b1 x1 + b2 x2 + a1 y1 + a2 y2); pairing and order as scipy's zpk2sos. */\n";
  auto sos = [&](const std::string& tag, const synth::SisoPart& part, const std::string& what) {
    const auto s = ZpkToSos(part.zpk);
    o << "/* " << what << (part.stable ? "" : " -- UNSTABLE: poles outside the unit circle") << " */\n";
    o << "#define " << NM << "_" << tag << "_STABLE " << (part.stable ? 1 : 0) << "\n";
    o << "#define " << NM << "_" << tag << "_SECTIONS " << s.size() << "\n";
    o << "static const " << T << " " << nm << "_" << Upper(tag) << "_sos[" << std::max<size_t>(1, s.size()) << "][5] = {";
    for (size_t k = 0; k < s.size(); ++k)
      o << (k ? ",\n    " : "\n    ") << "{" << F(s[k][0]) << ", " << F(s[k][1]) << ", " << F(s[k][2]) << ", "
        << F(-s[k][3]) << ", " << F(-s[k][4]) << "}";
    if (s.empty()) o << "{0.0f, 0.0f, 0.0f, 0.0f, 0.0f}";
    o << "};\n";
  };
  sos("D1", parts.D1, "D1 (u_e -> d_hat)");
  sos("D2", parts.D2, "D2 (y_m -> d_hat) = Q Gn^-1");
  sos("Q", parts.Q, "Q = -D1");
  const bool gn_ok = parts.Gn_inv.proper && parts.Gn_inv.stable;
  o << "/* Gn^-1 = -D1^-1 D2 is " << (parts.Gn_inv.proper ? "proper" : "IMPROPER") << " and "
    << (parts.Gn_inv.stable ? "stable" : "UNSTABLE") << (gn_ok ? "" : ": not exported as a filter; use Q Gn^-1 = D2 above")
    << " */\n";
  o << "#define " << NM << "_GN_INV_PROPER " << (parts.Gn_inv.proper ? 1 : 0) << "\n";
  o << "#define " << NM << "_GN_INV_USABLE " << (gn_ok ? 1 : 0) << "\n";
  if (gn_ok) sos("GN_INV", parts.Gn_inv, "Gn^-1 = -D1^-1 D2");
  // self-test vectors
  const int ns = spec.export_options.self_test_samples;
  o << "\n/* Self test: from the reset state, feeding u[k], y_m[k] below must give d_hat[k]\n"
    << " * (computed in double; compare with a tolerance of ~1e-5 relative to max |d_hat|). */\n";
  o << "#define " << NM << "_SELF_TEST_N " << ns << "\n";
  std::vector<double> us(ns), ys(ns), ds(ns);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < ns; ++k) {
    SelfTestInput(k, &us[k], &ys[k]);
    const double dh = ((m.C * x)(0) + d1 * us[k] + d2 * ys[k]) / (1.0 + d1);
    ds[k] = dh;
    const Eigen::Vector2d in(us[k] - dh, ys[k]);
    Eigen::VectorXd xn = m.A * x;
    xn.noalias() += m.B * in;
    x.swap(xn);
  }
  auto vec = [&](const std::string& name, const std::vector<double>& v) {
    o << "static const " << T << " " << nm << "_self_test_" << name << "[" << ns << "] = {";
    for (int k = 0; k < ns; ++k) o << (k ? ", " : "") << F(v[k]);
    o << "};\n";
  };
  vec("u", us);
  vec("y_m", ys);
  vec("d_hat", ds);
  o << "\n#endif /* " << NM << "_H */\n";
  return o.str();
}

}  // namespace hinfdob::io
