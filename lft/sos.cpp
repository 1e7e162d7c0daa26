#include "lft/sos.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "lft/freq_response.h"

namespace hinfdob::lft {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

SosTable ZpkToSos(const Zpk& h) {
  Roots p = h.poles, z = h.zeros;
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
  SosTable sos(ns);
  auto take = [](Roots& r, size_t i) {
    const Complex v = r[i];
    r.erase(r.begin() + static_cast<long>(i));
    return v;
  };
  auto nearest = [](const Roots& r, Complex to, int kind) {  // kind: 0 any, 1 real only
    size_t best = r.size();
    for (size_t i = 0; i < r.size(); ++i) {
      if (kind == 1 && r[i].imag() != 0.0) continue;
      if (best == r.size() || std::abs(r[i] - to) < std::abs(r[best] - to)) best = i;
    }
    return best;
  };
  auto conj_of = [](const Roots& r, Complex v) {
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

Complex SosResponse(const SosTable& sos, Complex z) {
  const Complex zi = 1.0 / z, zi2 = zi * zi;
  Complex h = 1.0;
  for (const Section& s : sos) h *= (s[0] + s[1] * zi + s[2] * zi2) / (1.0 + s[3] * zi + s[4] * zi2);
  return h;
}

std::vector<float> RunSosDf1Float32(const SosTable& sos, const std::vector<float>& x, bool contracted) {
  struct Df1 {
    float b0, b1, b2, a1, a2;  // a1, a2 negated, as CMSIS stores them
    float x1 = 0.0f, x2 = 0.0f, y1 = 0.0f, y2 = 0.0f;
  };
  std::vector<Df1> st;
  for (const Section& s : sos)
    st.push_back({static_cast<float>(s[0]), static_cast<float>(s[1]), static_cast<float>(s[2]),
                  static_cast<float>(-s[3]), static_cast<float>(-s[4])});
  std::vector<float> y(x.size());
  for (size_t k = 0; k < x.size(); ++k) {
    float in = x[k];
    for (Df1& q : st) {
      float acc = q.b0 * in;
      if (contracted) {
        acc = std::fma(q.b1, q.x1, acc);
        acc = std::fma(q.b2, q.x2, acc);
        acc = std::fma(q.a1, q.y1, acc);
        acc = std::fma(q.a2, q.y2, acc);
      } else {
        acc += q.b1 * q.x1;
        acc += q.b2 * q.x2;
        acc += q.a1 * q.y1;
        acc += q.a2 * q.y2;
      }
      q.x2 = q.x1;
      q.x1 = in;
      q.y2 = q.y1;
      q.y1 = acc;
      in = acc;
    }
    y[k] = in;
  }
  return y;
}

namespace {

// kTableCheckPoints points e^{j theta}, theta log-spaced in [kTableCheckThetaMin, pi].
std::vector<Complex> CheckGrid() {
  std::vector<Complex> z(kTableCheckPoints);
  const double l0 = std::log(kTableCheckThetaMin), l1 = std::log(kPi);
  for (int i = 0; i < kTableCheckPoints; ++i) z[i] = std::polar(1.0, std::exp(l0 + (l1 - l0) * i / (kTableCheckPoints - 1)));
  return z;
}

// max |h - ref| over the grid, relative to peak (a non-finite difference counts as +inf).
double MaxError(const std::vector<Complex>& h, const std::vector<Complex>& ref, double peak) {
  double e = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) {
    const double d = std::abs(h[i] - ref[i]);
    e = std::max(e, std::isfinite(d) ? d : std::numeric_limits<double>::infinity());
  }
  return peak > 0 ? e / peak : e;
}

std::string Exceeds(const char* what, double err, const char* of, double limit) {
  char b[200];
  std::snprintf(b, sizeof b, "%s by %.3g of the peak %s (limit %.0e)", what, err, of, limit);
  return b;
}

}  // namespace

SosTable RoundSosToFloat32(const SosTable& sos, const std::function<Complex(Complex)>& reference) {
  const std::vector<Complex> grid = CheckGrid();
  const size_t ng = grid.size(), ns = sos.size();
  std::vector<Complex> ref(ng), zi(ng);
  double peak = 0.0;
  for (size_t i = 0; i < ng; ++i) {
    ref[i] = reference(grid[i]);
    zi[i] = 1.0 / grid[i];
    peak = std::max(peak, std::abs(ref[i]));
  }
  SosTable t = sos;
  for (Section& sec : t)
    for (double& v : sec) v = static_cast<double>(static_cast<float>(v));
  if (!(peak > 0) || !std::isfinite(peak)) return t;
  // Each section's value on the grid; the cascade is their product.
  auto section_at = [&](const Section& c, size_t i) {
    const Complex z1 = zi[i], z2 = z1 * z1;
    return (c[0] + c[1] * z1 + c[2] * z2) / (1.0 + c[3] * z1 + c[4] * z2);
  };
  std::vector<std::vector<Complex>> hs(ns, std::vector<Complex>(ng));
  for (size_t k = 0; k < ns; ++k)
    for (size_t i = 0; i < ng; ++i) hs[k][i] = section_at(t[k], i);
  // The product of all sections but k, on the grid.
  auto others = [&](size_t k) {
    std::vector<Complex> o(ng, Complex(1.0, 0.0));
    for (size_t j = 0; j < ns; ++j)
      if (j != k)
        for (size_t i = 0; i < ng; ++i) o[i] *= hs[j][i];
    return o;
  };
  auto error_of = [&](const Section& c, const std::vector<Complex>& o) {
    double e = 0.0;
    for (size_t i = 0; i < ng; ++i) {
      const double d = std::abs(o[i] * section_at(c, i) - ref[i]);
      e = std::max(e, std::isfinite(d) ? d : std::numeric_limits<double>::infinity());
    }
    return e;
  };
  // The numerators absorb the rounding of the denominators: each section's
  // (b0, b1, b2), the others fixed, refitted in least squares on the grid to
  // the reference and rounded; kept where the cascade's largest error drops.
  // A numerator's float32 rounding is relative to its own O(1) coefficients,
  // 1 + a1 + a2 of a pole pair near z = 1 is not.
  for (size_t k = 0; k < ns; ++k) {
    const std::vector<Complex> o = others(k);
    std::vector<int> free;
    for (int c = 0; c < 3; ++c)
      if (t[k][c] != 0.0) free.push_back(c);
    if (free.empty()) continue;
    Eigen::MatrixXd M(2 * ng, static_cast<Eigen::Index>(free.size()));
    Eigen::VectorXd rhs(2 * ng);
    for (size_t i = 0; i < ng; ++i) {
      const Complex z1 = zi[i];
      const Complex den = 1.0 + t[k][3] * z1 + t[k][4] * z1 * z1;
      const Complex base = o[i] / den;
      for (size_t f = 0; f < free.size(); ++f) {
        const Complex col = base * std::pow(z1, free[f]);
        M(2 * i, f) = col.real();
        M(2 * i + 1, f) = col.imag();
      }
      rhs(2 * i) = ref[i].real();
      rhs(2 * i + 1) = ref[i].imag();
    }
    const Eigen::VectorXd b = M.colPivHouseholderQr().solve(rhs);
    if (!b.allFinite()) continue;
    Section trial = t[k];
    for (size_t f = 0; f < free.size(); ++f) trial[free[f]] = static_cast<double>(static_cast<float>(b(f)));
    if (error_of(trial, o) < error_of(t[k], o)) {
      t[k] = trial;
      for (size_t i = 0; i < ng; ++i) hs[k][i] = section_at(t[k], i);
    }
  }
  for (int pass = 0; pass < kFloat32SearchPasses; ++pass) {
    bool changed = false;
    for (size_t k = 0; k < ns; ++k) {
      const std::vector<Complex> o = others(k);
      double best = error_of(t[k], o);
      for (int c = 0; c < 5; ++c) {
        if (t[k][c] == 0.0) continue;  // structural zeros (first-order sections, zeros at infinity) stay
        const float v0 = static_cast<float>(t[k][c]);
        float down = v0, up = v0;
        for (int u = 1; u <= kFloat32SearchUlps; ++u) {
          down = std::nextafter(down, -std::numeric_limits<float>::infinity());
          up = std::nextafter(up, std::numeric_limits<float>::infinity());
          for (float cand : {down, up}) {
            Section trial = t[k];
            trial[c] = static_cast<double>(cand);
            const double e = error_of(trial, o);
            if (e < best) {
              best = e;
              t[k] = trial;
              changed = true;
            }
          }
        }
      }
      for (size_t i = 0; i < ng; ++i) hs[k][i] = section_at(t[k], i);
    }
    if (!changed) break;
  }
  return t;
}

TableCheck CheckZpk(const std::function<Complex(Complex)>& reference, const Zpk& zpk,
                    const std::string& reference_name) {
  TableCheck c;
  const std::vector<Complex> grid = CheckGrid();
  std::vector<Complex> ref(grid.size()), hz(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    ref[i] = reference(grid[i]);
    hz[i] = Evaluate(zpk, grid[i]);
    c.peak = std::max(c.peak, std::abs(ref[i]));
  }
  c.zpk_error = MaxError(hz, ref, c.peak);
  if (!(c.peak > 0) || !std::isfinite(c.peak))
    c.why = reference_name + " has no finite nonzero response on the check grid";
  else if (!(c.zpk_error <= kTableTolDouble))
    c.why = Exceeds(("zpk differs from " + reference_name).c_str(), c.zpk_error, "gain", kTableTolDouble);
  c.ok = c.why.empty();
  return c;
}

TableCheck CheckTables(const StateSpace& ss, const Zpk& zpk, const SosTable& sos) {
  if (ss.inputs() != 1 || ss.outputs() != 1)
    throw std::invalid_argument("CheckTables: model must be SISO");
  const FrequencyEvaluator ev(ss);
  TableCheck c = CheckZpk([&ev](Complex z) { return ev(z)(0, 0); }, zpk, "the state space");
  const std::vector<Complex> grid = CheckGrid();
  std::vector<Complex> ref(grid.size()), hs(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    ref[i] = ev(grid[i])(0, 0);
    hs[i] = SosResponse(sos, grid[i]);
  }
  c.sos_error = MaxError(hs, ref, c.peak);
  // The float32 run is compared with the double state space on the same (float) input.
  std::vector<float> u(kTableRunSamples);
  unsigned s = 12345u;
  for (float& v : u) {
    s = s * 1664525u + 1013904223u;
    v = static_cast<float>((s >> 8) * (1.0 / 16777216.0) - 0.5);
  }
  std::vector<double> y_ss(kTableRunSamples);
  double peak_y = 0.0;
  {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(ss.order());
    for (int k = 0; k < kTableRunSamples; ++k) {
      const double uk = u[k];
      y_ss[k] = (ss.C * x)(0) + ss.D(0, 0) * uk;
      x = (ss.A * x + ss.B * uk).eval();
      peak_y = std::max(peak_y, std::abs(y_ss[k]));
    }
  }
  // Two float32 tables, plain rounding and RoundSosToFloat32's: the one with the
  // smaller of the larger of its two errors is kept (the search lowers the
  // response error, the run also carries the arithmetic's rounding).
  const SosTable plain = [&] {
    SosTable t = sos;
    for (Section& sec : t)
      for (double& v : sec) v = static_cast<double>(static_cast<float>(v));
    return t;
  }();
  bool first = true;
  for (const SosTable& cand : {plain, RoundSosToFloat32(sos, [&ev](Complex z) { return ev(z)(0, 0); })}) {
    std::vector<Complex> hf(grid.size());
    for (size_t i = 0; i < grid.size(); ++i) hf[i] = SosResponse(cand, grid[i]);
    const double e_f = MaxError(hf, ref, c.peak);
    double e_run = 0.0;
    for (const bool fused : {false, true}) {
      const std::vector<float> yf = RunSosDf1Float32(cand, u, fused);
      for (int k = 0; k < kTableRunSamples; ++k) {
        const double d = std::abs(static_cast<double>(yf[k]) - y_ss[k]);
        e_run = std::max(e_run, std::isfinite(d) ? d : std::numeric_limits<double>::infinity());
      }
    }
    e_run = peak_y > 0 ? e_run / peak_y : e_run;
    if (first || std::max(e_f, e_run) < std::max(c.sos_f32_error, c.run_f32_error)) {
      c.sos_f32 = cand;
      c.sos_f32_error = e_f;
      c.run_f32_error = e_run;
    }
    first = false;
  }
  if (c.why.empty()) {
    if (!(c.sos_error <= kTableTolDouble))
      c.why = Exceeds("sections differ from the state space", c.sos_error, "gain", kTableTolDouble);
    else if (!(c.sos_f32_error <= kTableTolFloat32))
      c.why = Exceeds("sections rounded to float32 differ", c.sos_f32_error, "gain", kTableTolFloat32);
    else if (!(c.run_f32_error <= kTableTolFloat32))
      c.why = Exceeds("the float32 DF1 cascade run differs", c.run_f32_error, "output", kTableTolFloat32);
  }
  c.ok = c.why.empty();
  return c;
}

}  // namespace hinfdob::lft
