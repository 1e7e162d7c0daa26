#include "io/codegen/c_header.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "lft/analysis.h"
#include "lft/freq_response.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"

namespace hinfdob::io {

namespace {
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lft::Complex;

/// (I - A)^-1 is used for the steady-state reset only when the LU's reciprocal
/// condition number is above this: closer to a pole at z = 1 the steady state
/// of float32 inputs is not a number the recursion would hold.
constexpr double kSteadyMinRcond = 1e-12;

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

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


// sum_k |A^k B| elementwise for one diagonal block of A (size 1 or 2, or all
// of A when it is not modal); +inf when A is not stable or the sum does not
// converge within the iteration budget. For the modal 2x2 blocks (a scaled
// rotation, ||A^k|| = r^k) the tail bound |X_k| r / (1 - r) added at the end is
// exact; for a dense A it is the asymptotic one.
MatrixXd L1Sums(const MatrixXd& A, const MatrixXd& B) {
  const double inf = std::numeric_limits<double>::infinity();
  const lft::StateSpace blk(A, B, MatrixXd::Zero(0, A.rows()), MatrixXd::Zero(0, B.cols()), 1.0);
  const double r = lft::SpectralRadius(blk);
  if (!(r < 1.0)) return MatrixXd::Constant(B.rows(), B.cols(), inf);
  MatrixXd X = B, S = B.cwiseAbs();
  const double first = B.norm();
  if (first == 0.0) return S;
  const long budget = 1000000000L / static_cast<long>(A.rows() * A.rows() * B.cols());
  for (long k = 0; k < budget; ++k) {
    X = (A * X).eval();
    S += X.cwiseAbs();
    const double tail = X.norm() * r / (1.0 - r);
    if (tail <= kL1TailTol * first) return (S.array() + tail).matrix();
  }
  return MatrixXd::Constant(B.rows(), B.cols(), inf);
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

void SelfTestInput(int k, double* u, double* y_m) {
  *u = 0.05 + 0.1 * std::sin(0.3 * k);
  *y_m = -0.1 + 0.2 * std::cos(0.17 * k);
}

HeaderPlan PlanHeader(const Spec& spec, const lft::ModalRealization& modal, const lft::StateSpace& dob,
                      const synth::DobParts& parts) {
  HeaderPlan p;
  p.modal = modal;
  const lft::StateSpace& m = p.modal.ss;
  const int n = static_cast<int>(m.order());
  p.input_limit_u = spec.export_options.input_limit_u;
  p.input_limit_y = spec.export_options.input_limit_y;
  // Coefficient tables, each checked against its own state space.
  const bool gn_filter = parts.Gn_inv.proper && parts.Gn_inv.stable;
  const ExportOptions& x = spec.export_options;
  const struct {
    const char* tag;
    const char* what;
    const synth::SisoPart* part;
    bool filter, requested;
  } defs[] = {{"D1", "D1 (u_e -> d_hat)", &parts.D1, true, x.table_d1},
              {"D2", "D2 (y_m -> d_hat) = Q Gn^-1", &parts.D2, true, x.table_d2},
              {"Q", "Q = -D1", &parts.Q, true, x.table_q},
              {"GN_INV", "Gn^-1 = -D1^-1 D2", &parts.Gn_inv, gn_filter, x.table_gn_inv}};
  for (const auto& d : defs) {
    ExportedPart e;
    e.tag = d.tag;
    e.what = d.what;
    e.part = d.part;
    e.filter = d.filter;
    e.requested = d.requested;
    if (d.filter) {
      e.sos = lft::ZpkToSos(d.part->zpk);
      e.check = lft::CheckTables(d.part->ss, d.part->zpk, e.sos);
    } else if (!d.part->proper) {
      // Only its zpk goes out (result.json): checked against -D2/D1 of the DOB itself.
      e.check = lft::CheckZpk([&dob](Complex z) { return synth::GnInvAt(dob, z); }, d.part->zpk, "-D1^-1 D2");
    } else {
      const lft::FrequencyEvaluator ev(d.part->ss);
      e.check = lft::CheckZpk([&ev](Complex z) { return ev(z)(0, 0); }, d.part->zpk, "the state space");
    }
    if (!e.check.ok && e.requested) {
      const double err = std::max({e.check.zpk_error, e.check.sos_error, e.check.sos_f32_error, e.check.run_f32_error});
      p.warnings.push_back({"table_omitted",
                            "table " + e.tag + (e.filter ? " left out of the header: " : " (zpk in result.json) unverified: ") +
                                e.check.why + "; the DOB's step is checked on its own",
                            std::isfinite(err) ? std::optional<double>(err) : std::nullopt});
    }
    p.parts.push_back(std::move(e));
  }
  if (!x.input_limit_given) {
    char b[220];
    std::snprintf(b, sizeof b,
                  "the fault guard uses the default input limit %g: it catches non-finite samples only; set "
                  "export.input_limit to the mixer's and the sensor's range",
                  ExportOptions::kDefaultInputLimit);
    p.warnings.push_back({"default_input_limit", b, ExportOptions::kDefaultInputLimit});
  }
  // Fault guard: exact peak-to-peak bounds of each state for inputs within the limits.
  p.x_bound = VectorXd::Zero(n);
  std::vector<std::pair<int, int>> blocks;
  if (p.modal.modal) {
    for (int i = 0; i < p.modal.n_real; ++i) blocks.push_back({i, 1});
    for (int k = 0; k < p.modal.n_pairs; ++k) blocks.push_back({p.modal.n_real + 2 * k, 2});
  } else if (n > 0) {
    blocks.push_back({0, n});
  }
  for (const auto& [s0, sz] : blocks) {
    const MatrixXd S = L1Sums(m.A.block(s0, s0, sz, sz), m.B.middleRows(s0, sz));
    for (int i = 0; i < sz; ++i)
      p.x_bound(s0 + i) = kStateBoundMargin * (S(i, 0) * p.input_limit_u + S(i, 1) * p.input_limit_y);
  }
  const double lf = 1.0 / (1.0 + m.D(0, 0));
  p.d_hat_bound = std::max(1.0, std::abs(lf)) *
                  ((n > 0 ? m.C.cwiseAbs().row(0).dot(p.x_bound) : 0.0) + std::abs(m.D(0, 0)) * p.input_limit_u +
                   std::abs(m.D(0, 1)) * p.input_limit_y);
  if (n > 0) {
    const Eigen::FullPivLU<MatrixXd> lu(MatrixXd::Identity(n, n) - m.A);
    p.steady_available = lu.rcond() > kSteadyMinRcond;
    if (p.steady_available) {
      p.xss_u = lu.solve(m.B.col(0));
      p.xss_y = lu.solve(m.B.col(1));
    }
    const lft::StateSpace rec(m.A - lf * m.B.col(0) * m.C, m.B, m.C, m.D, m.Ts);
    p.recursion_radius = lft::SpectralRadius(rec);
  } else {
    p.steady_available = true;
  }
  // Multiply-adds: output C x + D [u; y] (n + 2), update per 1x1 block 3, per
  // 2x2 block 8 (4 for the block, 4 for B); dense: n^2 + 2n.
  p.macs_per_step = n + 2 + (p.modal.modal ? 3 * p.modal.n_real + 8 * p.modal.n_pairs : n * n + 2 * n);
  return p;
}

std::string GenerateHeader(const Spec& spec, const HeaderPlan& plan, double gamma, const synth::Float32Check& f32,
                           bool f64) {
  // stem: every identifier starts with it; the double variant can be included beside the float one.
  const std::string nm = spec.name + (f64 ? "_dob_f64" : "_dob"), NM = Upper(nm);
  const std::string T = f64 ? "double" : "float";
  const double big = f64 ? std::numeric_limits<double>::max() : static_cast<double>(std::numeric_limits<float>::max());
  auto F = [f64, big](double v) {
    v = std::clamp(v, -big, big);  // bounds of +inf become the type's largest value
    if (!f64) return io::F(v);
    std::string s = G17(v);
    if (s.find_first_of(".eE") == std::string::npos) s += ".0";
    return s;
  };
  const lft::ModalRealization& md = plan.modal;
  const lft::StateSpace& m = md.ss;
  const int n = static_cast<int>(m.order()), n1 = std::max(1, n);
  const double d1 = m.D(0, 0), d2 = m.D(0, 1);
  // The steady state the float recursion holds: from the coefficients as rounded.
  VectorXd xss_u = plan.xss_u, xss_y = plan.xss_y;
  if (!f64 && plan.steady_available && n > 0) {
    const Eigen::FullPivLU<MatrixXd> lu(MatrixXd::Identity(n, n) - lft::RoundToFloat32(m.A));
    const MatrixXd Bf = lft::RoundToFloat32(m.B);
    xss_u = lu.solve(Bf.col(0));
    xss_y = lu.solve(Bf.col(1));
  }
  const double rec_tau = plan.recursion_radius > 0 && plan.recursion_radius < 1
                             ? -spec.sample_time / std::log(plan.recursion_radius)
                             : std::numeric_limits<double>::infinity();
  std::ostringstream o;
  o << "/* " << nm << ".h: GENERATED by hinfdob " << HINFDOB_VERSION << ", DO NOT EDIT.\n"
    << " *\n"
    << " * spec sha256   " << spec.sha256 << "\n"
    << " * sample time   " << G17(spec.sample_time) << " s\n"
    << " * gamma         " << G17(gamma) << " (verified closed-loop H-inf norm, double precision)\n";
  if (md.modal)
    o << " * realization   real modal form: " << md.n_real << " 1x1 blocks, then " << md.n_pairs
      << " 2x2 [s w; -w s] blocks, states scaled so |B_i| = |C_i|\n";
  else
    o << " * realization   balanced dense A (the modal basis was too ill-conditioned)\n";
  o << " * cost          " << plan.macs_per_step << " multiply-adds per step\n"
    << " * signals       inputs u (baseline controller output this sample) and y_m (measurement);\n"
    << " *               output d_hat; the plant gets u_e = u - d_hat. The DOB itself is\n"
    << " *               d_hat = D1 u_e + D2 y_m.\n"
    << " * float32 check DOB rounded to float32, closed with the plant in double:\n"
    << " *               " << (f32.stable ? "stable" : "UNSTABLE") << ", spectral radius " << G6(f32.spectral_radius)
    << ", gamma " << G6(f32.gamma) << " (relative change " << G6(f32.gamma_rel_change) << "),\n"
    << " *               largest DOB pole shift " << G6(f32.max_pole_shift) << "\n"
    << " * tables        second-order sections checked against their state spaces on " << lft::kTableCheckPoints
    << " frequencies:\n";
  for (const ExportedPart& e : plan.parts) {
    if (!e.filter) continue;
    o << " *               " << e.tag << ": ";
    if (e.written())
      o << "double " << G6(std::max(e.check.zpk_error, e.check.sos_error)) << ", float32 coefficients "
        << G6(e.check.sos_f32_error) << ", float32 DF1 run " << G6(e.check.run_f32_error) << " (of peak)\n";
    else if (!e.requested)
      o << "not written (not in export.tables)\n";
    else
      o << "NOT WRITTEN: " << e.check.why << "\n";
  }
  o << " * precision     " << T << (f64 ? " (double-precision variant; the float32 check above is for the float header)" : "") << "\n"
    << " *\n"
    << " * Use: in EXACTLY ONE C file, #define " << NM << "_IMPLEMENTATION before including this header;\n"
    << " * every other file includes it plainly (declarations only).\n"
    << " *\n"
    << " * Unsaturated actuator: d_hat = " << nm << "_step(&s, u, y_m); send u - d_hat.\n"
    << " * Saturating actuator (two phases; the state must see what the mixer applied):\n"
    << " *   d_hat = " << nm << "_output(&s, u, y_m);  u_e = saturate(u - d_hat);\n"
    << " *   " << nm << "_update(&s, u_e, y_m);\n"
    << " * Engaging in flight: d0 = " << nm << "_reset_steady(&s, u_e_now, y_m_now) starts at the DOB's\n"
    << " *   steady state (d_hat = d0); add d0 to the baseline's integrator in the same sample,\n"
    << " *   so that u - d_hat, the command, does not jump.\n"
    << " * Faults: a non-finite input or |u|, |u_e| > " << G6(plan.input_limit_u) << ", |y_m| > " << G6(plan.input_limit_y)
    << " rejects the sample\n"
    << " *   (state held, the last d_hat returned, faults + 1); a state that leaves its bound\n"
    << " *   (" << G6(kStateBoundMargin) << " x its exact peak for inputs within the limits) or is non-finite resets it\n"
    << " *   (d_hat = 0, faults + 1). Do not build with -ffinite-math-only / -ffast-math: the\n"
    << " *   guards rely on NaN comparing false.\n"
    << " * Windup: the recursion _step runs (A - B_u C / (1 + D1(inf))) has spectral radius "
    << G6(plan.recursion_radius) << "\n"
    << " *   (time constant " << G6(rec_tau) << " s): under saturation use the two-phase form.\n"
    << " * C99, no allocation, no libc beyond <stdint.h>/<string.h>.\n"
    << " */\n";
  o << "#ifndef " << NM << "_H\n#define " << NM << "_H\n\n#include <stdint.h>\n#include <string.h>\n\n";
  o << "#define " << NM << "_N " << n << "\n";
  if (md.modal) {
    o << "#define " << NM << "_N_REAL " << md.n_real << "   /* states [0, N_REAL): 1x1 blocks */\n";
    o << "#define " << NM << "_N_PAIRS " << md.n_pairs << "  /* then 2x2 blocks [s w; -w s] */\n";
  }
  o << "#define " << NM << "_TS " << F(spec.sample_time) << "\n";
  o << "/* 1/(1 + D1(inf)): d_hat = (C x + D1(inf) u + D2(inf) y_m) * LOOP_FACTOR */\n";
  o << "#define " << NM << "_LOOP_FACTOR " << F(1.0 / (1.0 + d1)) << "\n";
  o << "#define " << NM << "_INPUT_LIMIT_U " << F(plan.input_limit_u) << "\n";
  o << "#define " << NM << "_INPUT_LIMIT_Y_M " << F(plan.input_limit_y) << "\n";
  o << "#define " << NM << "_D_HAT_BOUND " << F(plan.d_hat_bound) << "\n";
  o << "#define " << NM << "_MACS_PER_STEP " << plan.macs_per_step << "\n";
  o << "#define " << NM << "_HAS_RESET_STEADY " << (plan.steady_available ? 1 : 0) << "\n";
  for (const ExportedPart& e : plan.parts) {
    if (e.tag == "GN_INV") {
      const bool gn_ok = e.filter;
      o << "/* Gn^-1 = -D1^-1 D2 is " << (e.part->proper ? "proper" : "IMPROPER") << " and "
        << (e.part->stable ? "stable" : "UNSTABLE") << (gn_ok ? "" : ": not exported as a filter; use Q Gn^-1 = D2")
        << " */\n";
      o << "#define " << NM << "_GN_INV_PROPER " << (e.part->proper ? 1 : 0) << "\n";
      o << "#define " << NM << "_GN_INV_USABLE " << (gn_ok ? 1 : 0) << "\n";
    }
    o << "#define " << NM << "_HAS_" << e.tag << "_SOS " << (e.written() ? 1 : 0) << "\n";
    if (!e.written()) continue;
    o << "#define " << NM << "_" << e.tag << "_STABLE " << (e.part->stable ? 1 : 0) << "\n";
    o << "#define " << NM << "_" << e.tag << "_SECTIONS " << e.sos.size() << "\n";
  }
  const int ns = spec.export_options.self_test_samples;
  o << "#define " << NM << "_SELF_TEST_N " << ns << "\n\n";
  o << "typedef struct {\n  " << T << " x[" << n1 << "];\n  " << T
    << " d_hat;       /* the last estimate, returned again for a rejected sample */\n"
    << "  uint32_t faults; /* rejected samples and state resets since the last reset */\n} " << nm << "_state;\n\n";
  o << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n";
  o << "/* Zero state, zero faults. */\n";
  o << "void " << nm << "_reset(" << nm << "_state *s);\n";
  if (plan.steady_available) {
    o << "/* The steady state for constant inputs u_e0 (applied command) and y_m0; returns its d_hat. */\n";
    o << T << " " << nm << "_reset_steady(" << nm << "_state *s, " << T << " u_e0, " << T << " y_m0);\n";
  }
  o << "/* d_hat for this sample from u (baseline output) and y_m, before the command is final. */\n";
  o << T << " " << nm << "_output(const " << nm << "_state *s, " << T << " u, " << T << " y_m);\n";
  o << "/* Advances the state with the command the actuator really got and this sample's y_m. */\n";
  o << "void " << nm << "_update(" << nm << "_state *s, " << T << " u_e_applied, " << T << " y_m);\n";
  o << "/* _output then _update with u_e = u - d_hat: for an actuator that does not saturate. */\n";
  o << T << " " << nm << "_step(" << nm << "_state *s, " << T << " u, " << T << " y_m);\n\n";
  o << "/* Second-order sections, CMSIS-DSP biquad order {b0, b1, b2, a1, a2} with a1, a2 NEGATED\n"
    << " * (y = b0 x + b1 x1 + b2 x2 + a1 y1 + a2 y2); pairing and order as scipy's zpk2sos. */\n";
  for (const ExportedPart& e : plan.parts) {
    if (!e.written()) continue;
    o << "/* " << e.what << (e.part->stable ? "" : " -- UNSTABLE: poles outside the unit circle") << " */\n";
    o << "extern const " << T << " " << nm << "_" << e.tag << "_sos[" << std::max<size_t>(1, e.sos.size()) << "][5];\n";
  }
  o << "/* Self test: from _reset, _step(u[k], y_m[k]) gives d_hat[k] (computed in double;\n"
    << " * compare with a tolerance of ~1e-5 relative to max |d_hat|). */\n";
  for (const char* v : {"u", "y_m", "d_hat"})
    o << "extern const " << T << " " << nm << "_self_test_" << v << "[" << ns << "];\n";
  o << "#ifdef __cplusplus\n}\n#endif\n\n#endif /* " << NM << "_H */\n\n";

  // ---------------------------------------------------------------- implementation
  o << "#if defined(" << NM << "_IMPLEMENTATION) && !defined(" << NM << "_IMPLEMENTED)\n#define " << NM
    << "_IMPLEMENTED\n\n";
  auto arr = [&](const std::string& name, const VectorXd& a) {
    o << "static const " << T << " " << nm << "_" << name << "[" << std::max<Eigen::Index>(1, a.size()) << "] = {";
    if (a.size() == 0) o << F(0.0);
    for (Eigen::Index i = 0; i < a.size(); ++i) o << (i ? ", " : "") << F(a(i));
    o << "};\n";
  };
  if (md.modal) {
    VectorXd ar(md.n_real), ps(md.n_pairs), pw(md.n_pairs);
    for (int i = 0; i < md.n_real; ++i) ar(i) = m.A(i, i);
    for (int k = 0; k < md.n_pairs; ++k) {
      const int j = md.n_real + 2 * k;
      ps(k) = m.A(j, j);
      pw(k) = m.A(j, j + 1);
    }
    o << "/* x+ = A x + B_u u_e + B_y y_m, A = diag(a_real, [s w; -w s] per pair); d_hat = C x + D [u_e; y_m] */\n";
    arr("a_real", ar);
    arr("pair_s", ps);
    arr("pair_w", pw);
  } else {
    o << "/* x+ = A x + B_u u_e + B_y y_m (A row-major); d_hat = C x + D [u_e; y_m] */\n";
    o << "static const " << T << " " << nm << "_A[" << std::max<Eigen::Index>(1, m.A.size()) << "] = {";
    if (n == 0) o << F(0.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) o << ((i || j) ? ", " : "") << F(m.A(i, j));
    o << "};\n";
  }
  arr("B_u", n > 0 ? VectorXd(m.B.col(0)) : VectorXd());
  arr("B_y", n > 0 ? VectorXd(m.B.col(1)) : VectorXd());
  arr("C", n > 0 ? VectorXd(m.C.row(0).transpose()) : VectorXd());
  arr("D", (VectorXd(2) << d1, d2).finished());
  o << "/* fault guard: |x_i| <= x_bound[i] for every input sequence within the limits (x " << G6(kStateBoundMargin)
    << ") */\n";
  arr("x_bound", plan.x_bound);
  if (plan.steady_available) {
    o << "/* steady state for constant inputs: x = xss_u u_e + xss_y y_m, (I - A)^-1 B */\n";
    arr("xss_u", n > 0 ? xss_u : VectorXd());
    arr("xss_y", n > 0 ? xss_y : VectorXd());
  }
  o << "\n";
  for (const ExportedPart& e : plan.parts) {
    if (!e.written()) continue;
    o << "const " << T << " " << nm << "_" << e.tag << "_sos[" << std::max<size_t>(1, e.sos.size()) << "][5] = {";
    const lft::SosTable& t = f64 ? e.sos : e.check.sos_f32;  // float: the coefficients the check ran
    for (size_t k = 0; k < t.size(); ++k)
      o << (k ? ",\n    " : "\n    ") << "{" << F(t[k][0]) << ", " << F(t[k][1]) << ", " << F(t[k][2]) << ", "
        << F(-t[k][3]) << ", " << F(-t[k][4]) << "}";
    if (e.sos.empty()) o << "{" << F(0.0) << ", " << F(0.0) << ", " << F(0.0) << ", " << F(0.0) << ", " << F(0.0) << "}";
    o << "};\n";
  }
  // self-test vectors: the double modal DOB from rest, algebraic loop solved
  std::vector<double> us(ns), ys(ns), ds(ns);
  VectorXd x = VectorXd::Zero(n);
  for (int k = 0; k < ns; ++k) {
    SelfTestInput(k, &us[k], &ys[k]);
    const double dh = ((m.C * x)(0) + d1 * us[k] + d2 * ys[k]) / (1.0 + d1);
    ds[k] = dh;
    const Eigen::Vector2d in(us[k] - dh, ys[k]);
    VectorXd xn = m.A * x;
    xn.noalias() += m.B * in;
    x.swap(xn);
  }
  auto vec = [&](const std::string& name, const std::vector<double>& v) {
    o << "const " << T << " " << nm << "_self_test_" << name << "[" << ns << "] = {";
    for (int k = 0; k < ns; ++k) o << (k ? ", " : "") << F(v[k]);
    o << "};\n";
  };
  vec("u", us);
  vec("y_m", ys);
  vec("d_hat", ds);
  const std::string S = nm + "_state *s";
  const std::string in_range = nm + "_in_range";
  const std::string inputs_ok = nm + "_inputs_ok";
  o << "\n/* |v| <= lim, false for NaN (every comparison with NaN is false): no <math.h> needed. */\n"
    << "static int " << in_range << "(" << T << " v, " << T << " lim) { return v >= -lim && v <= lim; }\n"
    << "/* a command (u or u_e) and a measurement within the fault guard's limits */\n"
    << "static int " << inputs_ok << "(" << T << " cmd, " << T << " y_m) {\n  return " << in_range << "(cmd, " << NM
    << "_INPUT_LIMIT_U) && " << in_range << "(y_m, " << NM << "_INPUT_LIMIT_Y_M);\n}\n\n";
  o << "void " << nm << "_reset(" << S << ") { memset(s, 0, sizeof *s); }\n\n";
  // C x + D [a; b]
  auto dot_c = [&](const std::string& a, const std::string& b) {
    std::string r = "  " + T + " d = " + nm + "_D[0] * " + a + " + " + nm + "_D[1] * " + b + ";\n";
    if (n > 0) r += "  int i;\n  for (i = 0; i < " + std::to_string(n) + "; ++i) d += " + nm + "_C[i] * s->x[i];\n";
    return r;
  };
  if (plan.steady_available) {
    o << T << " " << nm << "_reset_steady(" << S << ", " << T << " u_e0, " << T << " y_m0) {\n";
    o << "  " << nm << "_reset(s);\n";
    o << "  if (!" << inputs_ok << "(u_e0, y_m0)) {\n    s->faults = 1u;\n    return s->d_hat;\n  }\n";
    o << "  {\n";
    if (n > 0)
      o << "    int k;\n    for (k = 0; k < " << n << "; ++k) s->x[k] = " << nm << "_xss_u[k] * u_e0 + " << nm
        << "_xss_y[k] * y_m0;\n";
    o << "  }\n  {\n" << dot_c("u_e0", "y_m0") << "  s->d_hat = d;\n  }\n  return s->d_hat;\n}\n\n";
  }
  const std::string guard = in_range + "(d, " + NM + "_D_HAT_BOUND) ? d : " + F(0.0);
  o << "/* d_hat for inputs already checked; 0 if it leaves its bound (a corrupt state) */\n"
    << "static " << T << " " << nm << "_estimate(const " << S << ", " << T << " u, " << T << " y_m) {\n"
    << dot_c("u", "y_m") << "  d *= " << NM << "_LOOP_FACTOR;\n  return " << guard << ";\n}\n\n";
  o << T << " " << nm << "_output(const " << S << ", " << T << " u, " << T << " y_m) {\n"
    << "  if (!" << inputs_ok << "(u, y_m)) {\n    const " << T << " d = s->d_hat;\n    return " << guard
    << ";\n  }\n  return " << nm << "_estimate(s, u, y_m);\n}\n\n";
  o << "/* 1: advanced; 0: the sample was rejected (state held) or the state was reset. */\n"
    << "static int " << nm << "_advance(" << S << ", " << T << " u_e, " << T << " y_m) {\n"
    << "  " << T << " xn[" << n1 << "];\n  int k;\n"
    << "  if (!" << inputs_ok << "(u_e, y_m)) {\n    s->faults++;\n    return 0;\n  }\n  {\n"
    << dot_c("u_e", "y_m");
  if (md.modal) {
    if (md.n_real > 0)
      o << "  for (k = 0; k < " << md.n_real << "; ++k)\n    xn[k] = " << nm << "_a_real[k] * s->x[k] + " << nm
        << "_B_u[k] * u_e + " << nm << "_B_y[k] * y_m;\n";
    if (md.n_pairs > 0)
      o << "  for (k = 0; k < " << md.n_pairs << "; ++k) {\n    const int j = " << md.n_real << " + 2 * k;\n"
        << "    const " << T << " x0 = s->x[j], x1 = s->x[j + 1], ps = " << nm << "_pair_s[k], pw = " << nm
        << "_pair_w[k];\n"
        << "    xn[j] = ps * x0 + pw * x1 + " << nm << "_B_u[j] * u_e + " << nm << "_B_y[j] * y_m;\n"
        << "    xn[j + 1] = ps * x1 - pw * x0 + " << nm << "_B_u[j + 1] * u_e + " << nm << "_B_y[j + 1] * y_m;\n  }\n";
  } else if (n > 0) {
    o << "  for (k = 0; k < " << n << "; ++k) {\n    " << T << " acc = " << nm << "_B_u[k] * u_e + " << nm
      << "_B_y[k] * y_m;\n    int j;\n    for (j = 0; j < " << n << "; ++j) acc += " << nm << "_A[k * " << n
      << " + j] * s->x[j];\n    xn[k] = acc;\n  }\n";
  }
  if (n > 0) {
    o << "  for (k = 0; k < " << n << "; ++k)\n    if (!" << in_range << "(xn[k], " << nm << "_x_bound[k])) {\n"
      << "      const uint32_t f = s->faults + 1u;\n      " << nm << "_reset(s);\n      s->faults = f;\n      return 0;\n"
      << "    }\n  memcpy(s->x, xn, sizeof s->x);\n";
  } else {
    o << "  (void)xn;\n  (void)k;\n";
  }
  o << "  s->d_hat = " << guard << ";\n  }\n  return 1;\n}\n\n";
  o << "void " << nm << "_update(" << S << ", " << T << " u_e_applied, " << T << " y_m) {\n  (void)" << nm
    << "_advance(s, u_e_applied, y_m);\n}\n\n";
  o << T << " " << nm << "_step(" << S << ", " << T << " u, " << T << " y_m) {\n"
    << "  " << T << " d, u_e;\n"
    << "  if (!" << inputs_ok << "(u, y_m)) {\n    s->faults++;\n    return s->d_hat;\n  }\n"
    << "  d = " << nm << "_estimate(s, u, y_m);\n  u_e = u - d;\n"
    << "  return " << nm << "_advance(s, u_e, y_m) ? d : s->d_hat;\n}\n\n";
  o << "#endif /* " << NM << "_IMPLEMENTATION */\n";
  return o.str();
}

nlohmann::json HeaderJson(const Spec& spec, const HeaderPlan& plan) {
  nlohmann::json t = nlohmann::json::object();
  for (const ExportedPart& e : plan.parts) {
    nlohmann::json c = {{"exported_as_sections", e.written()}, {"peak_gain", e.check.peak},
                        {"zpk_error", FiniteOrNull(e.check.zpk_error)}, {"passed", e.check.ok}};
    if (!e.check.ok) c["why"] = e.check.why;
    if (e.filter && !e.requested) c["why_not_written"] = "not in export.tables";
    if (e.filter) {
      c["sections"] = e.sos.size();
      c["sos_error"] = FiniteOrNull(e.check.sos_error);
      c["sos_float32_error"] = FiniteOrNull(e.check.sos_f32_error);
      c["float32_run_error"] = FiniteOrNull(e.check.run_f32_error);
    }
    t[e.tag] = c;
  }
  nlohmann::json j = {{"file", spec.name + "_dob.h"},
                      {"realization", plan.modal.modal ? "modal" : "dense"},
                      {"real_blocks", plan.modal.n_real},
                      {"complex_blocks", plan.modal.n_pairs},
                      {"macs_per_step", plan.macs_per_step},
                      {"input_limit", {{"u", plan.input_limit_u}, {"y_m", plan.input_limit_y}}},
                      {"recursion_spectral_radius", plan.recursion_radius},
                      {"reset_steady", plan.steady_available},
                      {"table_checks", t}};
  if (spec.export_options.source_file) j["source_file"] = spec.name + "_dob.c";
  return j;
}

std::string GenerateSource(const Spec& spec, bool f64) {
  const std::string nm = spec.name + (f64 ? "_dob_f64" : "_dob");
  return "/* " + nm + ".c: GENERATED by hinfdob " + HINFDOB_VERSION + ", DO NOT EDIT. The one translation unit\n" +
         " * that holds the tables and functions of " + nm + ".h (spec sha256 " + spec.sha256 + "). */\n" +
         "#define " + Upper(nm) + "_IMPLEMENTATION\n#include \"" + nm + ".h\"\n";
}

}  // namespace hinfdob::io
