#include "io/format/spec.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <regex>
#include <set>

#include "lft/analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "lft/robustness.h"
#include "io/report/report.h"
#include "lft/discretize.h"
#include "lft/pid.h"

namespace hinfdob::io {

using nlohmann::json;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Roots given by the user are conjugates when they agree to this relative
// precision (JSON numbers typed by hand are exact; computed ones carry ~1e-15).
constexpr double kConjugateRelTol = 1e-9;

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// A polynomial: a non-empty array of finite numbers, leading coefficient != 0,
// not all zero.
Eigen::VectorXd ParsePoly(const json& v, const std::string& path) {
  GetArray(v, path);
  if (v.empty()) Fail(path, "empty polynomial");
  if (v.size() > static_cast<size_t>(kMaxModelOrder) + 1)
    Fail(path, "degree " + std::to_string(v.size() - 1) + " is above the limit " + std::to_string(kMaxModelOrder));
  Eigen::VectorXd p(v.size());
  for (size_t i = 0; i < v.size(); ++i) p[i] = GetNumber(v[i], IndexPath(path, i));
  if (p.cwiseAbs().maxCoeff() == 0.0) Fail(path, "all-zero polynomial");
  if (p[0] == 0.0) Fail(IndexPath(path, 0), "leading coefficient is zero (drop leading zeros)");
  return p;
}

lft::Complex ParseRoot(const json& v, const std::string& path) {
  if (v.is_number()) return {GetNumber(v, path), 0.0};
  if (v.is_array()) {
    if (v.size() != 2) Fail(path, "a complex root is [re, im], got an array of " + std::to_string(v.size()));
    return {GetNumber(v[0], IndexPath(path, 0)), GetNumber(v[1], IndexPath(path, 1))};
  }
  Fail(path, "expected a number or [re, im], got " + TypeName(v));
}

lft::Roots ParseRoots(const json& v, const std::string& path) {
  GetArray(v, path);
  if (v.size() > static_cast<size_t>(kMaxModelOrder))
    Fail(path, std::to_string(v.size()) + " roots, above the limit " + std::to_string(kMaxModelOrder));
  lft::Roots r;
  for (size_t i = 0; i < v.size(); ++i) r.push_back(ParseRoot(v[i], IndexPath(path, i)));
  // Each complex root needs its conjugate; report the first that has none.
  std::vector<bool> used(r.size(), false);
  for (size_t i = 0; i < r.size(); ++i) {
    if (used[i] || r[i].imag() == 0.0) continue;
    bool found = false;
    for (size_t j = 0; j < r.size() && !found; ++j) {
      if (j == i || used[j]) continue;
      if (std::abs(r[j] - std::conj(r[i])) <= kConjugateRelTol * std::max(1.0, std::abs(r[i]))) {
        used[i] = used[j] = true;
        r[j] = std::conj(r[i]);
        found = true;
      }
    }
    if (!found)
      Fail(IndexPath(path, i), "complex root " + synth::FormatRoot(r[i]) + " has no conjugate");
  }
  lft::SortRoots(r);
  return r;
}

lft::Zpk ParseTf(const json& v, const std::string& path, double ts, bool z_domain = true) {
  CheckKeys(v, path, {"num", "den"}, {"num", "den"});
  lft::Tf tf{ParsePoly(v["num"], JoinPath(path, "num")), ParsePoly(v["den"], JoinPath(path, "den")), ts};
  // A polynomial whose value at z = 1 is the difference of coefficients more
  // than kMaxDcCancellation times larger has lost that many digits there: its
  // root near z = 1 (and the model's DC gain) is rounding, not the model.
  for (const char* side : {"num", "den"}) {
    if (!z_domain) break;  // in s the value at s = 0 is the last coefficient: nothing cancels
    const Eigen::VectorXd& c = std::string(side) == "num" ? tf.num : tf.den;
    const double at1 = std::abs(c.sum()), size = c.cwiseAbs().sum();
    if (at1 > kRootAtOneRelTol * size && size > kMaxDcCancellation * at1)
      Fail(JoinPath(path, side), "its value at z = 1 (" + Num(c.sum()) + ") is the difference of coefficients " +
                                     Num(size / at1) + " times larger: the root near z = 1 is lost to rounding; "
                                     "give the model as zpk or factors");
  }
  if (tf.num.size() > tf.den.size())
    Fail(path, "improper: numerator degree " + std::to_string(tf.num.size() - 1) + " > denominator degree " +
                   std::to_string(tf.den.size() - 1));
  return lft::TfToZpk(tf);
}

lft::Zpk ParseZpk(const json& v, const std::string& path, double ts) {
  CheckKeys(v, path, {"zeros", "poles", "gain"}, {"zeros", "poles", "gain"});
  lft::Zpk z;
  z.Ts = ts;
  z.zeros = ParseRoots(v["zeros"], JoinPath(path, "zeros"));
  z.poles = ParseRoots(v["poles"], JoinPath(path, "poles"));
  z.gain = GetNumber(v["gain"], JoinPath(path, "gain"));
  if (z.gain == 0.0) Fail(JoinPath(path, "gain"), "gain is zero");
  if (z.zeros.size() > z.poles.size())
    Fail(path, "improper: " + std::to_string(z.zeros.size()) + " zeros > " + std::to_string(z.poles.size()) +
                   " poles");
  return z;
}

lft::Zpk ParseFactors(const json& v, const std::string& path, double ts) {
  CheckKeys(v, path, {"gain", "num", "den"}, {"gain", "num", "den"});
  lft::Zpk z;
  z.Ts = ts;
  z.gain = GetNumber(v["gain"], JoinPath(path, "gain"));
  if (z.gain == 0.0) Fail(JoinPath(path, "gain"), "gain is zero");
  for (const char* side : {"num", "den"}) {
    const std::string sp = JoinPath(path, side);
    const json& list = GetArray(v[side], sp);
    size_t degree = 0;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string ip = IndexPath(sp, i);
      if (list[i].is_array()) degree += list[i].size() > 0 ? list[i].size() - 1 : 0;
      if (degree > static_cast<size_t>(kMaxModelOrder))
        Fail(ip, "total degree " + std::to_string(degree) + " is above the limit " + std::to_string(kMaxModelOrder));
      const Eigen::VectorXd p = ParsePoly(list[i], ip);
      const lft::Roots r = lft::PolyRoots(p);
      lft::Roots& dst = side[0] == 'n' ? z.zeros : z.poles;
      dst.insert(dst.end(), r.begin(), r.end());
      z.gain = side[0] == 'n' ? z.gain * p[0] : z.gain / p[0];
      // Each literal is finite; their product need not be.
      if (!std::isfinite(z.gain) || z.gain == 0.0)
        Fail(ip, "the gain times the leading coefficients " + std::string(z.gain == 0.0 ? "underflows to 0" : "overflows"));
    }
  }
  lft::SortRoots(z.zeros);
  lft::SortRoots(z.poles);
  if (z.zeros.size() > z.poles.size())
    Fail(path, "improper: numerator degree " + std::to_string(z.zeros.size()) + " > denominator degree " +
                   std::to_string(z.poles.size()));
  return z;
}

Eigen::MatrixXd ParseMatrix(const json& v, const std::string& path, Eigen::Index rows, Eigen::Index cols,
                            const std::string& why) {
  GetArray(v, path);
  // A 0-row matrix may be written [] and an n x 0 one as [[], ...].
  if (static_cast<Eigen::Index>(v.size()) != rows)
    Fail(path, "expected " + std::to_string(rows) + " rows (" + why + "), got " + std::to_string(v.size()));
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const std::string rp = IndexPath(path, i);
    const json& row = GetArray(v[i], rp);
    if (static_cast<Eigen::Index>(row.size()) != cols)
      Fail(rp, "expected " + std::to_string(cols) + " entries (" + why + "), got " + std::to_string(row.size()));
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = GetNumber(row[j], IndexPath(rp, j));
  }
  return m;
}

lft::StateSpace ParseSs(const json& v, const std::string& path, double ts) {
  CheckKeys(v, path, {"A", "B", "C", "D"}, {"A", "B", "C", "D"});
  const std::string pa = JoinPath(path, "A");
  const Eigen::Index n = static_cast<Eigen::Index>(GetArray(v["A"], pa).size());
  if (n > kMaxModelOrder) Fail(pa, "order " + std::to_string(n) + " is above the limit " + std::to_string(kMaxModelOrder));
  const std::string shape = "A is " + std::to_string(n) + "x" + std::to_string(n);
  Eigen::MatrixXd A = ParseMatrix(v["A"], pa, n, n, "A must be square");
  Eigen::MatrixXd B = ParseMatrix(v["B"], JoinPath(path, "B"), n, 1, shape + ", one input");
  Eigen::MatrixXd C = ParseMatrix(v["C"], JoinPath(path, "C"), 1, n, shape + ", one output");
  Eigen::MatrixXd D = ParseMatrix(v["D"], JoinPath(path, "D"), 1, 1, "one input, one output");
  return lft::StateSpace(A, B, C, D, ts);
}

lft::Pid ParsePid(const json& v, const std::string& path, double ts) {
  CheckKeys(v, path, {"kp", "ki", "kd", "derivative_filter_hz"}, {});
  lft::Pid pid;
  if (v.contains("kp")) pid.kp = GetNumber(v["kp"], JoinPath(path, "kp"));
  if (v.contains("ki")) pid.ki = GetNumber(v["ki"], JoinPath(path, "ki"));
  if (v.contains("kd")) pid.kd = GetNumber(v["kd"], JoinPath(path, "kd"));
  if (v.contains("derivative_filter_hz")) {
    const std::string fp = JoinPath(path, "derivative_filter_hz");
    pid.derivative_filter_hz = GetNumber(v["derivative_filter_hz"], fp);
    if (!(pid.derivative_filter_hz > 0.0)) Fail(fp, "must be > 0 (omit the key for no filter)");
    if (pid.derivative_filter_hz >= 0.5 / ts)
      Fail(fp, "must be below the Nyquist frequency " + Num(0.5 / ts) + " Hz");
  }
  if (pid.kp == 0.0 && pid.ki == 0.0 && pid.kd == 0.0) Fail(path, "all gains are zero");
  return pid;
}

// A random seed: a non-negative integer (of at most 63 bits).
long long GetSeed(const json& v, const std::string& path) {
  if (!v.is_number_integer() || v.get<long long>() < 0) Fail(path, "must be a non-negative integer");
  return v.get<long long>();
}

enum class Role { kPlant, kBaseline, kWeight };
void BuildModel(const json& body, const std::string& fp, double ts, SpecModel& m);
void BuildContinuousModel(const json& v, const json& body, const std::string& path, const std::string& fp, double ts,
                          SpecModel& m);
void ApplyWholeDelay(const json& v, const std::string& path, double ts, SpecModel& m);
void RoleChecks(const SpecModel& m, const std::string& fp, Role role);

SpecModel ParseModel(const json& v, const std::string& path, double ts, Role role) {
  std::vector<std::string> forms{"tf", "zpk", "factors", "ss", "makeweight"};
  if (role == Role::kBaseline) forms.push_back("pid");
  std::vector<std::string> keys = forms;
  for (const char* k : {"scale", "domain", "discretization", "prewarp_hz", "delay"}) keys.push_back(k);
  CheckKeys(v, path, keys, {});
  std::vector<std::string> given;
  for (const auto& f : forms)
    if (v.contains(f)) given.push_back(f);
  if (given.size() != 1) {
    std::string list;
    for (const auto& f : forms) list += (list.empty() ? "" : ", ") + f;
    if (given.empty()) Fail(path, "expected exactly one of " + list);
    Fail(path, "more than one model form given (" + given[0] + ", " + given[1] + ")");
  }
  SpecModel m;
  m.form = given[0];
  const std::string fp = JoinPath(path, m.form);
  const json& body = v[m.form];
  const std::string domain = v.contains("domain") ? GetString(v["domain"], JoinPath(path, "domain"))
                             : m.form == "makeweight"  ? "s"
                                                       : "z";
  if (domain != "s" && domain != "z") Fail(JoinPath(path, "domain"), "must be \"s\" or \"z\"");
  if (m.form == "makeweight" && domain != "s")
    Fail(JoinPath(path, "domain"), "makeweight is a continuous weight (domain \"s\")");
  if (m.form == "pid" && domain == "s") Fail(JoinPath(path, "domain"), "a pid is discrete (its own C(z)); give it in z");
  if (domain == "z")
    for (const char* k : {"discretization", "prewarp_hz"})
      if (v.contains(k)) Fail(JoinPath(path, k), "applies to a continuous model only (add \"domain\": \"s\")");
  try {
    if (domain == "s")
      BuildContinuousModel(v, body, path, fp, ts, m);
    else
      BuildModel(body, fp, ts, m);
    if (domain == "z") ApplyWholeDelay(v, path, ts, m);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // lft's checks of what it was given
    Fail(fp, std::string("cannot be realized: ") + e.what());
  }
  if (!m.continuous) {
    // a z-domain model with poles far outside the unit circle is likely a continuous one typed in z
    double worst = 0.0;
    for (const auto& p : lft::Poles(m.ss)) worst = std::max(worst, std::abs(p));
    if (worst > kLooksContinuousPole)
      Fail(path, "poles at |z| = " + Num(worst) + "; is this a continuous-time model? add \"domain\": \"s\"");
  }
  if (v.contains("scale")) {
    // "scale": k multiplies the model (its output), whatever its form.
    const std::string sp = JoinPath(path, "scale");
    const double k = GetNumber(v["scale"], sp);
    if (!(std::isfinite(k) && k != 0.0 && std::abs(k) >= 1e-9 && std::abs(k) <= 1e9))
      Fail(sp, "must be a nonzero number with 1e-9 <= |scale| <= 1e9");
    m.ss.C *= k;
    m.ss.D *= k;
    if (m.has_zpk) m.zpk.gain *= k;
  }
  if (m.ss.order() > kMaxModelOrder)
    Fail(fp, "order " + std::to_string(m.ss.order()) + " is above the limit " + std::to_string(kMaxModelOrder));
  const double big = std::max({m.ss.A.size() ? m.ss.A.cwiseAbs().maxCoeff() : 0.0,
                               m.ss.B.size() ? m.ss.B.cwiseAbs().maxCoeff() : 0.0,
                               m.ss.C.size() ? m.ss.C.cwiseAbs().maxCoeff() : 0.0, m.ss.D.cwiseAbs().maxCoeff()});
  if (!(big <= kMaxCoefficient))
    Fail(fp, "its realization has a coefficient of magnitude " + Num(big) + ", above the limit " +
                 Num(kMaxCoefficient) + " (rescale the signal units)");
  // Role-specific checks.
  RoleChecks(m, fp, role);
  return m;
}

void BuildModel(const json& body, const std::string& fp, double ts, SpecModel& m) {
  if (m.form == "ss") {
    m.ss = ParseSs(body, fp, ts);
  } else if (m.form == "pid") {
    const lft::Pid pid = ParsePid(body, fp, ts);
    m.ss = lft::PidToSs(pid, ts);
    m.has_zpk = true;
    m.zpk = lft::SsToZpk(m.ss);
  } else {
    m.zpk = m.form == "tf" ? ParseTf(body, fp, ts) : m.form == "zpk" ? ParseZpk(body, fp, ts)
                                                                    : ParseFactors(body, fp, ts);
    if (m.zpk.gain == 0.0) Fail(fp, "the model is identically zero");
    m.has_zpk = true;
    m.ss = lft::ZpkToSs(m.zpk);
  }
}

json SsJson(const lft::StateSpace& ss) {
  return {{"ss", {{"A", MatrixJson(ss.A)}, {"B", MatrixJson(ss.B)}, {"C", MatrixJson(ss.C)}, {"D", MatrixJson(ss.D)}}}};
}

// "delay": {"seconds": t} or {"samples": n}: the delay in seconds, checked.
double ParseDelay(const json& v, const std::string& path, double ts, bool continuous) {
  if (!v.contains("delay")) return 0.0;
  const std::string dp = JoinPath(path, "delay");
  const json& d = v["delay"];
  CheckKeys(d, dp, {"seconds", "samples"}, {});
  if (d.size() != 1) Fail(dp, "expected exactly one of seconds, samples");
  if (d.contains("seconds")) {
    const std::string sp = JoinPath(dp, "seconds");
    if (!continuous) Fail(sp, "a z-domain model's delay is in whole samples (\"samples\": n)");
    const double t = GetNumber(d["seconds"], sp);
    if (!(t >= 0)) Fail(sp, "must be >= 0");
    if (t > kMaxModelOrder * ts) Fail(sp, Num(t) + " s is more than " + std::to_string(kMaxModelOrder) + " samples (the model order limit)");
    return t;
  }
  const std::string np = JoinPath(dp, "samples");
  const double n = GetNumber(d["samples"], np);
  if (!(n >= 0) || n != std::floor(n)) Fail(np, "must be a whole number >= 0 (a fractional delay: \"seconds\", zoh)");
  if (n > kMaxModelOrder) Fail(np, "more than " + std::to_string(kMaxModelOrder) + " samples (the model order limit)");
  return n * ts;
}

void ApplyWholeDelay(const json& v, const std::string& path, double ts, SpecModel& m) {
  m.delay_s = ParseDelay(v, path, ts, false);
  const int n = static_cast<int>(std::lround(m.delay_s / ts));
  if (n == 0) return;
  if (m.has_zpk) {
    for (int i = 0; i < n; ++i) m.zpk.poles.push_back(0.0);
    m.ss = lft::ZpkToSs(m.zpk);
  } else {
    m.ss = lft::WithDelay(m.ss, n);
  }
}

void BuildContinuousModel(const json& v, const json& body, const std::string& path, const std::string& fp, double ts,
                          SpecModel& m) {
  m.continuous = true;
  lft::ContinuousModel c;
  lft::Zpk zs;  // for matched (and the realization of tf/zpk/factors)
  if (m.form == "makeweight") {
    CheckKeys(body, fp, {"dc", "hf", "freq_hz", "mag"}, {"dc", "hf", "freq_hz", "mag"});
    const double a = GetNumber(body["dc"], JoinPath(fp, "dc")), b = GetNumber(body["hf"], JoinPath(fp, "hf"));
    const double f = GetNumber(body["freq_hz"], JoinPath(fp, "freq_hz")), mg = GetNumber(body["mag"], JoinPath(fp, "mag"));
    if (!(a >= 0)) Fail(JoinPath(fp, "dc"), "must be >= 0");
    if (!(b >= 0)) Fail(JoinPath(fp, "hf"), "must be >= 0 (0: a low-pass)");
    if (!(f > 0 && f < 0.5 / ts)) Fail(JoinPath(fp, "freq_hz"), "must be in (0, Nyquist = " + Num(0.5 / ts) + " Hz)");
    if (!(mg > std::min(a, b) && mg < std::max(a, b)))
      Fail(JoinPath(fp, "mag"), "must lie strictly between dc (" + Num(a) + ") and hf (" + Num(b) + ")");
    zs = lft::MakeWeight(a, b, f, mg);
    zs.Ts = ts;
  } else if (m.form == "ss") {
    const lft::StateSpace s = ParseSs(body, fp, ts);
    c = {s.A, s.B, s.C, s.D};
    zs = lft::SsToZpk(s);
  } else {
    zs = m.form == "tf" ? ParseTf(body, fp, ts, /*z_domain=*/false) : m.form == "zpk" ? ParseZpk(body, fp, ts)
                                                                                        : ParseFactors(body, fp, ts);
    if (zs.gain == 0.0) Fail(fp, "the model is identically zero");
  }
  if (m.form != "ss") c = lft::ContinuousFromZpk(zs);
  m.discretization = v.contains("discretization") ? GetString(v["discretization"], JoinPath(path, "discretization")) : "zoh";
  if (m.discretization != "zoh" && m.discretization != "tustin" && m.discretization != "matched")
    Fail(JoinPath(path, "discretization"), "must be \"zoh\", \"tustin\" or \"matched\"");
  double prewarp = 0.0;
  if (v.contains("prewarp_hz")) {
    const std::string pp = JoinPath(path, "prewarp_hz");
    if (m.discretization != "tustin") Fail(pp, "applies to \"discretization\": \"tustin\" only");
    prewarp = GetNumber(v["prewarp_hz"], pp);
    if (!(prewarp > 0 && prewarp < 0.5 / ts)) Fail(pp, "must be in (0, Nyquist = " + Num(0.5 / ts) + " Hz)");
  }
  for (const auto& p : lft::Poles(lft::StateSpace(c.A, c.B, c.C, c.D, ts)))
    if (std::abs(p.imag()) * ts >= kPi)
      Fail(fp, "a pole at " + Num(std::abs(p.imag()) / (2 * kPi)) + " Hz is at or above Nyquist (" + Num(0.5 / ts) +
                   " Hz): the sampled model cannot represent it");
  m.delay_s = ParseDelay(v, path, ts, true);
  // the delay: whole samples as poles at z = 0 (exactly), the fraction by the modified z-transform (zoh only)
  const double whole = std::floor(m.delay_s / ts + 1e-9);
  double frac = m.delay_s - whole * ts;
  if (std::abs(frac) <= 1e-9 * ts) frac = 0.0;
  if (frac > 0.0 && m.discretization != "zoh")
    Fail(JoinPath(JoinPath(path, "delay"), "seconds"), Num(m.delay_s) + " s is not a whole number of samples (Ts = " +
                                                            Num(ts) + " s): a fractional delay needs \"discretization\": \"zoh\"");
  if (m.discretization == "matched") {
    m.zpk = lft::DiscretizeMatched(zs, ts);
  } else {
    const lft::StateSpace core = m.discretization == "zoh" ? lft::DiscretizeZoh(c, ts, frac) : lft::DiscretizeTustin(c, ts, prewarp);
    m.zpk = lft::SsToZpk(core);
  }
  // z = 1 (an integrator's e^{0 ts}) and z = 0 (a delay) exactly, not their rounding
  for (lft::Roots* roots : {&m.zpk.poles, &m.zpk.zeros})
    for (lft::Complex& r : *roots) {
      if (std::abs(r - 1.0) < kSnapRootTol) r = 1.0;
      if (std::abs(r) < kSnapRootTol) r = 0.0;
    }
  for (int i = 0; i < static_cast<int>(whole); ++i) m.zpk.poles.push_back(0.0);
  m.zpk.Ts = ts;
  m.has_zpk = true;
  m.ss = lft::ZpkToSs(m.zpk);
  m.discretization_mismatch = lft::DiscretizationMismatch(c, m.ss, m.delay_s);
  if (!(m.discretization_mismatch <= 1.0)) {
    double fastest = 0.0;
    for (const auto& p : lft::Poles(lft::StateSpace(c.A, c.B, c.C, c.D, ts))) fastest = std::max(fastest, std::abs(p));
    const std::string why = fastest * ts > kPi ? "its pole at " + Num(fastest / (2 * kPi)) + " Hz is beyond Nyquist (" +
                                                     Num(0.5 / ts) + " Hz): move the corner below it"
                                               : m.discretization == "zoh" && std::abs(c.D(0, 0)) > 0
                                                     ? "a hold distorts a weight with feedthrough: use \"discretization\": \"tustin\""
                                                     : "a unit error?";
    Fail(path, "the " + m.discretization + " model differs from the continuous response it came from by " +
                   Num(m.discretization_mismatch) + " x the allowance below " + Num(0.3 / (2 * kPi * ts)) + " Hz; " + why);
  }
}

}  // namespace

json DiscreteModelJson(const SpecModel& m) {
  if (!m.has_zpk) return SsJson(m.ss);
  return {{"zpk", {{"zeros", RootsJson(m.zpk.zeros)}, {"poles", RootsJson(m.zpk.poles)}, {"gain", m.zpk.gain}}}};
}

namespace {


void RoleChecks(const SpecModel& m, const std::string& fp, Role role) {
  if (role == Role::kPlant) {
    const bool strictly_proper =
        m.has_zpk ? m.zpk.zeros.size() < m.zpk.poles.size() : m.ss.D(0, 0) == 0.0;
    if (!strictly_proper)
      Fail(fp, "the plant must be strictly proper (no direct feedthrough), so the loop has no algebraic loop");
    const lft::StateSpace mr = lft::MinimalRealization(m.ss);
    if (mr.order() == 0) Fail(fp, "the plant is identically zero");
  }
  if (role == Role::kWeight) {
    for (const auto& p : lft::Poles(m.ss))
      if (std::abs(p) >= 1.0)
        Fail(fp, "weights must be stable: pole " + synth::FormatRoot(p) + " has |z| = " + Num(std::abs(p)) +
                     " >= 1");
    if (lft::MinimalRealization(m.ss).order() == 0 && m.ss.D(0, 0) == 0.0)
      Fail(fp, "the weight is identically zero");
    const double peak = lft::HinfNorm(m.ss).value;
    if (!(peak >= kMinWeightPeak))
      Fail(fp, "the weight's peak gain " + Num(peak) + " is below " + Num(kMinWeightPeak) +
                   " (numerically zero; rescale the signal units)");
  }
}

const std::set<std::string>& CKeywords() {
  static const std::set<std::string> k{
      "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum",
      "extern", "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return",
      "short", "signed", "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void",
      "volatile", "while", "_Alignas", "_Alignof", "_Atomic", "_Bool", "_Complex", "_Generic",
      "_Imaginary", "_Noreturn", "_Static_assert", "_Thread_local", "alignas", "alignof", "and",
      "and_eq", "asm", "bitand", "bitor", "bool", "catch", "class", "compl", "constexpr", "const_cast",
      "decltype", "delete", "dynamic_cast", "explicit", "export", "false", "friend", "mutable",
      "namespace", "new", "noexcept", "not", "not_eq", "nullptr", "operator", "or", "or_eq", "private",
      "protected", "public", "reinterpret_cast", "static_assert", "static_cast", "template", "this",
      "thread_local", "throw", "true", "try", "typeid", "typename", "using", "virtual", "wchar_t", "xor",
      "xor_eq", "char16_t", "char32_t"};
  return k;
}

template <typename Options>
void ApplyValidate(const Options& o, const std::string& path) {
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const auto p = what.find(": ");
    Fail(JoinPath(path, what.substr(0, p)), p == std::string::npos ? what : what.substr(p + 2));
  }
}

synth::SynthesisOptions ParseSynthesis(const json& v, const std::string& path) {
  CheckKeys(v, path,
            {"tolerance", "backoff", "verify_tolerance", "formulation", "lower_bound_max_horizon", "max_iterations",
             "time_limit_s", "memory_limit_mib", "target_bandwidth_hz"},
            {});
  synth::SynthesisOptions o;
  if (v.contains("tolerance")) o.tolerance = GetNumber(v["tolerance"], JoinPath(path, "tolerance"));
  if (v.contains("backoff")) o.backoff = GetNumber(v["backoff"], JoinPath(path, "backoff"));
  if (v.contains("verify_tolerance"))
    o.verify_tolerance = GetNumber(v["verify_tolerance"], JoinPath(path, "verify_tolerance"));
  if (v.contains("formulation")) {
    const std::string fp = JoinPath(path, "formulation");
    if (!synth::ParseFormulation(GetString(v["formulation"], fp), &o.formulation))
      Fail(fp, "must be \"auto\", \"estimator\", \"observer\" or \"change_of_variables\"");
  }
  if (v.contains("lower_bound_max_horizon"))
    o.lower_bound_max_horizon = GetInt(v["lower_bound_max_horizon"], JoinPath(path, "lower_bound_max_horizon"));
  if (v.contains("max_iterations")) o.max_iterations = GetInt(v["max_iterations"], JoinPath(path, "max_iterations"));
  if (v.contains("time_limit_s")) o.time_limit_s = GetNumber(v["time_limit_s"], JoinPath(path, "time_limit_s"));
  if (v.contains("memory_limit_mib"))
    o.memory_limit_mib = GetNumber(v["memory_limit_mib"], JoinPath(path, "memory_limit_mib"));
  if (v.contains("target_bandwidth_hz")) {
    const std::string tp = JoinPath(path, "target_bandwidth_hz");
    o.target_bandwidth_hz = GetNumber(v["target_bandwidth_hz"], tp);
    if (!(o.target_bandwidth_hz > 0)) Fail(tp, "must be > 0 Hz");
  }
  ApplyValidate(o, path);
  return o;
}

synth::SimulationOptions ParseSimulation(const json& v, const std::string& path) {
  CheckKeys(v, path,
            {"position_gain", "wind_amplitude", "noise_std", "seed", "constant_duration_s", "periodic_half_period_s",
             "periodic_cycles", "lead_in_s", "settle_s", "settle_band_m", "settle_hold_s",
             "conventional_min_disk_alpha", "conventional_tau_s", "actuator_limit", "conventional_tuning", "true_plant",
             "reference"},
            {});
  synth::SimulationOptions o;
  auto num = [&](const char* k, double& dst) {
    if (v.contains(k)) dst = GetNumber(v[k], JoinPath(path, k));
  };
  num("position_gain", o.position_gain);
  num("wind_amplitude", o.wind_amplitude);
  num("noise_std", o.noise_std);
  num("constant_duration_s", o.constant_duration_s);
  num("periodic_half_period_s", o.periodic_half_period_s);
  num("lead_in_s", o.lead_in_s);
  num("settle_s", o.settle_s);
  num("settle_band_m", o.settle_band_m);
  num("settle_hold_s", o.settle_hold_s);
  num("conventional_min_disk_alpha", o.conventional_min_disk_alpha);
  num("conventional_tau_s", o.conventional_tau_s);
  num("actuator_limit", o.actuator_limit);
  if (v.contains("conventional_tuning") &&
      !synth::ParseConventionalTuning(GetString(v["conventional_tuning"], JoinPath(path, "conventional_tuning")),
                                      &o.conventional_tuning))
    Fail(JoinPath(path, "conventional_tuning"), "must be \"paper\" or \"disk_margin\"");
  if (v.contains("reference")) {
    const std::string rp = JoinPath(path, "reference");
    const std::string ref = GetString(v["reference"], rp);
    if (ref != "paper" && ref != "none") Fail(rp, "must be \"paper\" or \"none\"");
    o.reference_paper = ref == "paper";
  }
  if (v.contains("periodic_cycles")) o.periodic_cycles = GetInt(v["periodic_cycles"], JoinPath(path, "periodic_cycles"));
  if (v.contains("seed")) o.seed = GetSeed(v["seed"], JoinPath(path, "seed"));
  ApplyValidate(o, path);
  return o;
}

ExportOptions ParseExport(const json& v, const std::string& path) {
  CheckKeys(v, path,
            {"double_precision", "self_test_samples", "input_limit", "source_file", "tables", "max_rejected_samples",
             "reengage_samples"},
            {});
  ExportOptions o;
  if (v.contains("tables")) {
    const std::string tp = JoinPath(path, "tables");
    const json& t = GetArray(v["tables"], tp);
    o.table_d1 = o.table_d2 = o.table_q = o.table_gn_inv = false;
    for (size_t i = 0; i < t.size(); ++i) {
      const std::string at = IndexPath(tp, i);
      const std::string name = GetString(t[i], at);
      bool* flag = name == "D1" ? &o.table_d1 : name == "D2" ? &o.table_d2 : name == "Q" ? &o.table_q
                 : name == "Gn_inv" ? &o.table_gn_inv : nullptr;
      if (!flag) Fail(at, "unknown table '" + name + "' (expected \"D1\", \"D2\", \"Q\" or \"Gn_inv\")");
      if (*flag) Fail(at, "table '" + name + "' is listed twice");
      *flag = true;
    }
  }
  if (v.contains("input_limit")) {
    const std::string lp = JoinPath(path, "input_limit");
    const json& l = v["input_limit"];
    o.input_limit_given = true;
    auto limit = [](const json& x, const std::string& at) {
      const double d = GetNumber(x, at);
      // the header compares in float32: the limit must be a normal float (>= FLT_MIN)
      if (!(std::isfinite(d) && d >= static_cast<double>(std::numeric_limits<float>::min()) && d <= 1e30))
        Fail(at, "must be a number in [1.2e-38, 1e30] (a normal float32: the header's guard compares in float)");
      return d;
    };
    if (l.is_object()) {
      CheckKeys(l, lp, {"u", "y_m"}, {"u", "y_m"});
      o.input_limit_u = limit(l["u"], JoinPath(lp, "u"));
      o.input_limit_y = limit(l["y_m"], JoinPath(lp, "y_m"));
    } else {
      o.input_limit_u = o.input_limit_y = limit(l, lp);
    }
  }
  if (v.contains("source_file")) o.source_file = GetBool(v["source_file"], JoinPath(path, "source_file"));
  if (v.contains("double_precision"))
    o.double_precision = GetBool(v["double_precision"], JoinPath(path, "double_precision"));
  if (v.contains("self_test_samples"))
    o.self_test_samples = GetInt(v["self_test_samples"], JoinPath(path, "self_test_samples"));
  if (v.contains("max_rejected_samples"))
    o.max_rejected_samples = GetInt(v["max_rejected_samples"], JoinPath(path, "max_rejected_samples"));
  if (v.contains("reengage_samples"))
    o.reengage_samples = GetInt(v["reengage_samples"], JoinPath(path, "reengage_samples"));
  ApplyValidate(o, path);
  return o;
}

}  // namespace

synth::Uncertainty ParseUncertainty(const json& v, const std::string& path, double ts, double mode_low_hz) {
  CheckKeys(v, path, {"gain_scale", "extra_delay_samples", "flexible_modes", "multiplicative", "monte_carlo", "comment"},
            {});
  synth::Uncertainty u = synth::Uncertainty::Default(ts, mode_low_hz);
  const double nyquist = 0.5 / ts;
  if (v.contains("gain_scale")) {
    const std::string gp = JoinPath(path, "gain_scale");
    const json& g = GetArray(v["gain_scale"], gp);
    if (g.size() != 2) Fail(gp, "expected [low, high]");
    u.gain_low = GetNumber(g[0], IndexPath(gp, 0));
    u.gain_high = GetNumber(g[1], IndexPath(gp, 1));
    if (!(u.gain_low > 0 && u.gain_low <= 1 && u.gain_high >= 1 && u.gain_high <= 1e6))
      Fail(gp, "needs 0 < low <= 1 <= high <= 1e6 (the nominal gain 1 inside)");
  }
  if (v.contains("extra_delay_samples")) {
    const std::string dp = JoinPath(path, "extra_delay_samples");
    u.extra_delay_samples = GetInt(v["extra_delay_samples"], dp);
    if (u.extra_delay_samples < 0 || u.extra_delay_samples > 1000) Fail(dp, "must be in [0, 1000]");
  }
  if (v.contains("flexible_modes")) {
    const std::string mp = JoinPath(path, "flexible_modes");
    const json& m = v["flexible_modes"];
    u.modes.clear();
    auto mode = [&](double f, double z, const std::string& at) {
      if (!(f > 0 && f < nyquist)) Fail(at, "freq_hz must be in (0, Nyquist = " + Num(nyquist) + " Hz)");
      if (!(z > 0 && z < 1)) Fail(at, "damping must be in (0, 1)");
      u.modes.push_back({f, z});
    };
    if (m.is_array()) {
      if (m.size() > kMaxUncertaintyModes) Fail(mp, "more than " + std::to_string(kMaxUncertaintyModes) + " modes");
      for (size_t i = 0; i < m.size(); ++i) {
        const std::string ip = IndexPath(mp, i);
        CheckKeys(m[i], ip, {"freq_hz", "damping"}, {"freq_hz", "damping"});
        mode(GetNumber(m[i]["freq_hz"], JoinPath(ip, "freq_hz")), GetNumber(m[i]["damping"], JoinPath(ip, "damping")), ip);
      }
    } else {
      CheckKeys(m, mp, {"freq_hz", "damping"}, {"freq_hz", "damping"});
      auto range = [&](const char* k) {
        const std::string rp = JoinPath(mp, k);
        const json& r = GetArray(m[k], rp);
        if (r.size() != 3) Fail(rp, "expected [low, high, count] (log-spaced)");
        const double lo = GetNumber(r[0], IndexPath(rp, 0)), hi = GetNumber(r[1], IndexPath(rp, 1));
        const int n = GetInt(r[2], IndexPath(rp, 2));
        if (n < 1 || n > 100) Fail(IndexPath(rp, 2), "count must be in [1, 100]");
        if (!(lo > 0 && hi >= lo)) Fail(rp, "needs 0 < low <= high");
        std::vector<double> out;
        for (int i = 0; i < n; ++i) out.push_back(n == 1 ? lo : lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
        return out;
      };
      const std::vector<double> fs = range("freq_hz"), zs = range("damping");
      for (double f : fs)
        for (double z : zs) mode(f, z, mp);
    }
  }
  if (v.contains("multiplicative"))
    u.multiplicative = ParseModel(v["multiplicative"], JoinPath(path, "multiplicative"), ts, Role::kWeight).ss;
  if (v.contains("monte_carlo")) {
    const std::string mp = JoinPath(path, "monte_carlo");
    const json& m = v["monte_carlo"];
    CheckKeys(m, mp, {"samples", "seed"}, {});
    if (m.contains("samples")) {
      u.monte_carlo_samples = GetInt(m["samples"], JoinPath(mp, "samples"));
      if (u.monte_carlo_samples < 0 || u.monte_carlo_samples > kMaxMonteCarloSamples)
        Fail(JoinPath(mp, "samples"), "must be in [0, " + std::to_string(kMaxMonteCarloSamples) + "]");
    }
    if (m.contains("seed")) u.monte_carlo_seed = static_cast<unsigned long long>(GetSeed(m["seed"], JoinPath(mp, "seed")));
  }
  return u;
}

lft::StateSpace ParsePlantModel(const json& v, const std::string& path, double ts) {
  return ParseModel(v, path, ts, Role::kPlant).ss;
}


bool IsCKeyword(const std::string& s) { return CKeywords().count(s) > 0; }

std::string Sha256Hex(const std::string& bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += hex[md[i] >> 4];
    out += hex[md[i] & 15];
  }
  return out;
}

synth::DobModels Spec::Models() const {
  return {plant.ss, baseline.ss, noise_weight.ss, disturbance_weight.ss};
}

Spec ParseSpec(const json& doc) {
  CheckKeys(doc, "",
            {"name", "sample_time", "plant", "baseline", "weights", "synthesis", "export", "simulation", "uncertainty",
             "channel", "comment"},
            {"name", "sample_time", "plant", "baseline", "weights"});
  Spec s;
  s.json = doc;
  s.name = GetString(doc["name"], "name");
  static const std::regex ident("[A-Za-z_][A-Za-z0-9_]{0,63}");
  if (!std::regex_match(s.name, ident))
    Fail("name", "must be a C identifier of at most 64 characters ([A-Za-z_][A-Za-z0-9_]*), got " +
                     json(s.name).dump());
  if (IsCKeyword(s.name)) Fail("name", "'" + s.name + "' is a C/C++ keyword");
  // The header's identifiers are <name>_dob_* and <NAME>_DOB_*: a leading '_'
  // makes the macros (_ and a capital) and the file-scope names reserved in C.
  if (s.name[0] == '_') {
    std::string upper = s.name;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    Fail("name", "'" + s.name + "': the header's identifiers " + s.name + "_dob_* and " + upper +
                     "_DOB_* would start with an underscore, reserved in C; start the name with a letter");
  }
  if (doc.contains("channel")) {
    s.channel = GetString(doc["channel"], "channel");
    static const std::regex label("[A-Za-z0-9][A-Za-z0-9 _.-]{0,31}");
    if (!std::regex_match(s.channel, label))
      Fail("channel", "must be a short label (1-32 letters, digits, ' ', '_', '.', '-'), got " + json(s.channel).dump());
  }
  s.sample_time = GetNumber(doc["sample_time"], "sample_time");
  if (!(s.sample_time >= kMinSampleTime && s.sample_time <= kMaxSampleTime))
    Fail("sample_time", "must be in [" + Num(kMinSampleTime) + ", " + Num(kMaxSampleTime) + "] seconds, got " +
                            Num(s.sample_time));
  const double ts = s.sample_time;
  s.plant = ParseModel(doc["plant"], "plant", ts, Role::kPlant);
  s.baseline = ParseModel(doc["baseline"], "baseline", ts, Role::kBaseline);
  const json& w = doc["weights"];
  CheckKeys(w, "weights", {"noise", "disturbance"}, {"noise", "disturbance"});
  s.noise_weight = ParseModel(w["noise"], "weights.noise", ts, Role::kWeight);
  s.disturbance_weight = ParseModel(w["disturbance"], "weights.disturbance", ts, Role::kWeight);
  if (doc.contains("synthesis")) s.synthesis = ParseSynthesis(doc["synthesis"], "synthesis");
  if (doc.contains("export")) s.export_options = ParseExport(doc["export"], "export");
  if (doc.contains("simulation")) {
    s.simulation = ParseSimulation(doc["simulation"], "simulation");
    if (doc["simulation"].contains("true_plant"))
      s.true_plant = ParsePlantModel(doc["simulation"]["true_plant"], "simulation.true_plant", ts);
  }
  if (s.synthesis.target_bandwidth_hz >= 0.5 / ts)
    Fail("synthesis.target_bandwidth_hz", "must be below Nyquist (" + Num(0.5 / ts) + " Hz)");
  if (s.simulation.conventional_tau_s > 0 && s.simulation.conventional_tau_s < kMinTauSamples * ts)
    Fail("simulation.conventional_tau_s", "must be 0 (tuned) or at least " + Num(kMinTauSamples * ts) +
                                              " s (a hundredth of a sample: Q's discretization is lost below)");
  const double samples = s.simulation.StageSamples(ts);
  if (samples > synth::SimulationOptions::kMaxStageSamples)
    Fail("simulation", "a stage of " + Num(samples) + " samples at sample_time " + Num(ts) + " s is above the limit " +
                           Num(synth::SimulationOptions::kMaxStageSamples) + " (shorten the durations)");

  // The baseline loop (G, C) must be stable.
  lft::StateSpace loop;
  try {
    loop = synth::BaselineLoop(s.Models());
  } catch (const std::exception& e) {
    Fail("baseline", std::string("the loop of plant and baseline cannot be formed: ") + e.what());
  }
  double worst = 0.0;
  lft::Complex worst_p = 0.0;
  for (const auto& p : lft::Poles(loop))
    if (p.imag() >= 0.0 && std::abs(p) >= worst) {  // the +im member of a pair
      worst = std::abs(p);
      worst_p = p;
    }
  if (worst >= 1.0)
    Fail("baseline", "baseline loop unstable: closed-loop pole " + synth::FormatRoot(worst_p) + " at " +
                         Num(std::abs(std::arg(worst_p)) / ts) + " rad/s (|z| = " + Num(worst) + ")");
  s.mode_low_hz = synth::DefaultModeLowHz(lft::Series(s.baseline.ss, s.plant.ss), ts);
  s.uncertainty = doc.contains("uncertainty") ? ParseUncertainty(doc["uncertainty"], "uncertainty", ts, s.mode_low_hz)
                                              : synth::Uncertainty::Default(ts, s.mode_low_hz);
  s.sha256 = Sha256Hex(doc.dump());
  return s;
}

json DiscreteModelsJson(const Spec& spec) {
  json j = {{"plant", DiscreteModelJson(spec.plant)},
            {"baseline", DiscreteModelJson(spec.baseline)},
            {"noise_weight", DiscreteModelJson(spec.noise_weight)},
            {"disturbance_weight", DiscreteModelJson(spec.disturbance_weight)}};
  if (spec.true_plant) j["true_plant"] = SsJson(*spec.true_plant);
  if (spec.uncertainty.multiplicative) j["multiplicative"] = SsJson(*spec.uncertainty.multiplicative);
  return j;
}

Spec ParseSpecFile(const std::string& path) {
  const json doc = ParseJsonFile(path);
  try {
    return ParseSpec(doc);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace hinfdob::io
