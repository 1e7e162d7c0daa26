#include "synth/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "lft/analysis.h"
#include "lft/interconnect.h"
#include "lft/transfer_function.h"
#include "synth/dob_analysis.h"
#include "synth/splitmix.h"

namespace hinfdob::synth {

namespace {
using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kPi = 3.14159265358979323846;

lft::StateSpace One(double ts) { return lft::StateSpace::Gain(MatrixXd::Identity(1, 1), ts); }

lft::StateSpace PositionIntegrator(double ts) {
  return lft::StateSpace(MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Constant(1, 1, ts),
                         MatrixXd::Zero(1, 1), ts);
}

// One discrete block stepped in time.
struct Block {
  const lft::StateSpace& s;
  VectorXd x;
  explicit Block(const lft::StateSpace& sys) : s(sys), x(VectorXd::Zero(sys.order())) {}
  VectorXd Out(const VectorXd& u) const { return s.C * x + s.D * u; }
  void Step(const VectorXd& u) { x = (s.A * x + s.B * u).eval(); }
};

lft::StateSpace Row(const lft::StateSpace& d1, const lft::StateSpace& d2) {
  // [d1 d2]: inputs [u1, u2], output d1 u1 + d2 u2
  const lft::StateSpace a = lft::Append(d1, d2);
  return lft::Connect(a, MatrixXd::Zero(2, 2), MatrixXd::Identity(2, 2), (MatrixXd(1, 2) << 1, 1).finished(),
                      MatrixXd::Zero(1, 2));
}
}  // namespace

double GaussianNoise::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // uniform in (0, 1] (log of it finite) and in [0, 1): 53 random bits each
  const double u1 = (static_cast<double>(SplitMix64Next(state_) >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = SplitMix64Uniform(state_);
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

lft::StateSpace HoverController(const DobModels& m, double kp) {
  const double ts = m.plant.Ts;
  lft::StateSpace pos = PositionIntegrator(ts);
  pos.C *= kp;
  return lft::Series(lft::Parallel(One(ts), pos), m.baseline);
}

lft::StateSpace HoverLoop(const DobModels& m, const lft::StateSpace* dob, double kp) {
  const double ts = m.plant.Ts;
  const lft::StateSpace zero = lft::StateSpace::Gain(MatrixXd::Zero(1, 2), ts);
  // blocks: G (g_in -> v), C (c_in -> u), DOB ([u_e, y_m] -> d_hat), P (v -> x)
  const lft::StateSpace S =
      lft::Append(lft::Append(m.plant, m.baseline), lft::Append(dob ? *dob : zero, PositionIntegrator(ts)));
  // block outputs y = [v, u, d_hat, x]; block inputs [g_in, c_in, dob_ue, dob_y, p_in]; w = [d, n]
  MatrixXd Hy(5, 4), Hw(5, 2), Ky(4, 4), Kw(4, 2);
  Hy << 0, 1, -1, 0,   // g_in = u - d_hat + d
      -1, 0, 0, -kp,   // c_in = -kp x - (v + n)
      0, 1, -1, 0,     // dob u_e = u - d_hat
      1, 0, 0, 0,      // dob y_m = v + n
      1, 0, 0, 0;      // p_in = v
  Hw << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0;
  Ky << 0, 0, 0, 1,  // x
      0, 0, 1, 0,    // d_hat
      0, 1, -1, 0,   // u_e
      1, 0, 0, 0;    // y_m = v + n
  Kw << 0, 0, 0, 0, 0, 0, 0, 1;
  return lft::Connect(S, Hy, Hw, Ky, Kw);
}

double NoiseActuatorGain(const DobModels& m, const lft::StateSpace* dob, double kp) {
  const lft::StateSpace loop = HoverLoop(m, dob, kp);
  if (!(lft::SpectralRadius(loop) < 1.0)) return std::numeric_limits<double>::infinity();  // the noise grows without bound
  return lft::H2Norm(lft::Select(loop, {2}, {1}));  // n -> u_e
}

ConventionalRequirement ConventionalRequirement::DiskMargin(double alpha) {
  ConventionalRequirement r;
  r.rule = ConventionalTuning::kDiskMargin;
  r.min_disk_alpha = alpha;
  return r;
}

ConventionalRequirement RequiredConventional(const DobModels& m, const SimulationOptions& o, const lft::StateSpace& hinf,
                                             const Uncertainty& family) {
  const lft::StateSpace Ch = HoverController(m, o.position_gain);
  if (o.conventional_tuning == ConventionalTuning::kDiskMargin)
    return ConventionalRequirement::DiskMargin(RequiredDiskAlpha(o, lft::Margins(DobLoopGain(m.plant, Ch, hinf))));
  ConventionalRequirement r;
  r.rule = ConventionalTuning::kPaper;
  r.family = family;
  r.baseline_hover = AnalyzeLoopRobustness(m.plant, Ch, nullptr, family);
  r.max_noise_gain = NoiseActuatorGain(m, &hinf, o.position_gain);
  return r;
}

ConventionalDob DesignConventionalDob(const DobModels& m, const SimulationOptions& o, double min_alpha) {
  return DesignConventionalDob(m, o, ConventionalRequirement::DiskMargin(min_alpha));
}

ConventionalDob DesignConventionalDob(const DobModels& m, const SimulationOptions& o, const ConventionalRequirement& req) {
  ConventionalDob c;
  c.rule = req.rule;
  const double ts = m.plant.Ts;
  const lft::Zpk g = lft::SsToZpk(m.plant);
  // integrator gain and DC group delay of the rest: G = k Ts/(z - 1) * H(z), H(1) = 1
  int integrators = 0;
  lft::Complex num = g.gain, den = 1.0;
  double delay = 0.0;
  for (const auto& p : g.poles) {
    if (std::abs(p - 1.0) <= lft::kIntegratorPoleTol) {
      ++integrators;
      continue;
    }
    den *= 1.0 - p;
    delay += ts * (1.0 / (1.0 - p)).real();
  }
  for (const auto& z : g.zeros) {
    num *= 1.0 - z;
    delay -= ts * (1.0 / (1.0 - z)).real();
  }
  if (integrators > 1) {
    c.message = "the plant has " + std::to_string(integrators) + " poles at z = 1; the nominal model of [18] needs at most one";
    return c;
  }
  c.integrator = integrators == 1;
  const double kdc = (num / den).real();
  c.k = c.integrator ? kdc / ts : kdc;
  // continuous 1/s matches Ts/(z - 1) up to half a sample of delay
  c.T = std::max(ts, delay + (c.integrator ? 0.5 * ts : 0.0));
  const lft::StateSpace Ch = HoverController(m, o.position_gain);
  const bool fixed = o.conventional_tau_s > 0;
  const bool paper = req.rule == ConventionalTuning::kPaper;
  char buf[240];
  for (double tau = fixed ? o.conventional_tau_s : ts; tau <= kTauMax; tau *= kTauStep, ++c.tau_steps) {
    Eigen::VectorXd qden(3), qnum(1), gnum(3);
    qden << tau * tau, 2.0 * tau, 1.0;
    qnum << 1.0;
    // Q Gn^-1 = s (T s + 1) / (k (tau s + 1)^2), or (T s + 1) / (k (...)) without integrator
    if (c.integrator)
      gnum << c.T / c.k, 1.0 / c.k, 0.0;
    else
      gnum << 0.0, c.T / c.k, 1.0 / c.k;
    lft::StateSpace D1 = lft::TfToSs(lft::Bilinear(qnum, qden, ts));
    D1.C = -D1.C;
    D1.D = -D1.D;
    const lft::StateSpace D2 = lft::TfToSs(lft::Bilinear(gnum, qden, ts));
    const lft::StateSpace dob = Row(D1, D2);
    lft::LoopMargins mg;
    try {
      mg = lft::Margins(DobLoopGain(m.plant, Ch, dob));
    } catch (const std::exception&) {
      continue;  // ill-posed at this tau (1 + D1(inf) = 0)
    }
    if (fixed && !mg.closed_loop_stable) {
      c.message = "the given conventional_tau_s destabilizes the hover loop";
      return c;
    }
    if (!mg.closed_loop_stable) continue;
    // The noise gain decides the paper rule at every tau; the other rules need it at the accepted one only.
    double noise = paper && !fixed ? NoiseActuatorGain(m, &dob, o.position_gain) : 0.0;
    bool accept = fixed;
    if (!fixed && !paper) accept = mg.disk.alpha >= req.min_disk_alpha;
    if (!fixed && paper) {
      // Both criteria are evaluated at every tau so that the tau each alone needs is reported.
      const bool quiet = noise <= req.max_noise_gain;
      if (quiet && c.tau_quiet == 0.0) c.tau_quiet = tau;
      if (c.tau_family == 0.0 || quiet) {
        c.new_instabilities =
            NewInstabilities(AnalyzeLoopRobustness(m.plant, Ch, &dob, req.family), req.baseline_hover, req.family);
        if (c.new_instabilities.empty() && c.tau_family == 0.0) c.tau_family = tau;
      }
      accept = quiet && c.new_instabilities.empty();
    }
    if (!accept) continue;
    if (!paper || fixed) noise = NoiseActuatorGain(m, &dob, o.position_gain);
    c.ok = true;
    c.tau = tau;
    c.dob = dob;
    c.margins = mg;
    c.noise_gain = noise;
    if (fixed)
      std::snprintf(buf, sizeof buf, "tau = %.4g s as given (disk margin %.3f)", tau, mg.disk.alpha);
    else if (paper)
      std::snprintf(buf, sizeof buf,
                    "tau = %.4g s after %d steps from Ts: stable wherever the baseline is on the plant family from "
                    "tau %.4g s, noise gain n -> u_e at most the H-inf DOB's %.4g from tau %.4g s",
                    tau, c.tau_steps, c.tau_family, req.max_noise_gain, c.tau_quiet);
    else
      std::snprintf(buf, sizeof buf, "tau = %.4g s after %d steps from Ts (disk margin %.3f >= %.3f)", tau,
                    c.tau_steps, mg.disk.alpha, req.min_disk_alpha);
    c.message = buf;
    return c;
  }
  if (paper) {
    std::snprintf(buf, sizeof buf,
                  "no tau up to %g s makes the hover loop stable wherever the baseline is on the family with noise "
                  "gain n -> u_e at most the H-inf DOB's %.4g",
                  kTauMax, req.max_noise_gain);
    c.message = buf;
    if (!c.new_instabilities.empty()) c.message += " (at the last tau tried: " + c.new_instabilities.front() + ")";
  } else {
    c.message = "no tau up to 20 s gives a stable hover loop with the required disk margin";
  }
  return c;
}

Trace SimulateHover(const DobModels& m, const lft::StateSpace* dob, double kp, const std::vector<double>& d,
                    const std::vector<double>& n, double limit) {
  if (d.size() != n.size()) throw std::invalid_argument("SimulateHover: d and n differ in length");
  if (m.plant.D(0, 0) != 0.0) throw std::invalid_argument("SimulateHover: the plant must be strictly proper");
  const double ts = m.plant.Ts;
  Block G(m.plant), C(m.baseline);
  const lft::StateSpace zero = lft::StateSpace::Gain(MatrixXd::Zero(1, 2), ts);
  Block D(dob ? *dob : zero);
  const double d11 = D.s.D(0, 0), d12 = D.s.D(0, 1);
  double x = 0.0;
  Trace t;
  const size_t N = d.size();
  for (auto* v : {&t.x, &t.v, &t.y_m, &t.u, &t.d_hat, &t.u_e}) v->reserve(N);
  VectorXd in1(1), in2(2);
  for (size_t k = 0; k < N; ++k) {
    const double v = (G.s.C * G.x)(0);
    const double y_m = v + n[k];
    in1 << -kp * x - y_m;
    const double u = C.Out(in1)(0);
    const double d_hat = ((D.s.C * D.x)(0) + d11 * u + d12 * y_m) / (1.0 + d11);
    const double u_e = limit > 0 ? std::clamp(u - d_hat, -limit, limit) : u - d_hat;
    t.x.push_back(x), t.v.push_back(v), t.y_m.push_back(y_m), t.u.push_back(u), t.d_hat.push_back(d_hat),
        t.u_e.push_back(u_e);
    C.Step(in1);
    in2 << u_e, y_m;
    D.Step(in2);
    VectorXd g_in = VectorXd::Constant(1, u_e + d[k]);
    G.Step(g_in);
    x += ts * v;
  }
  return t;
}

StageMetrics Stage(const Trace& tr, double ts, double on, double off, const SimulationOptions& o) {
  StageMetrics s;
  s.simulated = true;
  const std::vector<double>& x = tr.x;
  const size_t k0 = static_cast<size_t>(std::llround(on / ts));
  const size_t koff = static_cast<size_t>(std::llround(off / ts));
  const size_t hold = static_cast<size_t>(std::llround(o.settle_hold_s / ts));
  size_t k1 = x.size() - 1;
  for (size_t k = koff; k + hold < x.size(); ++k) {
    bool quiet = true;
    for (size_t j = k; j <= k + hold && quiet; ++j) quiet = std::abs(x[j]) < o.settle_band_m;
    if (quiet) {
      k1 = k;
      s.settled = true;
      break;
    }
  }
  s.start_s = k0 * ts;
  s.end_s = k1 * ts;
  double sum = 0.0;
  s.max_neg_error = 0.0, s.max_pos_error = 0.0;
  for (size_t k = k0; k <= k1 && k < x.size(); ++k) {
    sum += std::abs(x[k]);
    s.max_neg_error = std::min(s.max_neg_error, x[k]);
    s.max_pos_error = std::max(s.max_pos_error, x[k]);
  }
  s.mean_abs_error = sum / static_cast<double>(k1 - k0 + 1);
  double sq = 0.0;
  for (size_t k = 0; k < k0 && k < tr.u_e.size(); ++k) sq += tr.u_e[k] * tr.u_e[k];
  s.quiet_u_e_rms = k0 > 0 ? std::sqrt(sq / static_cast<double>(k0)) : 0.0;
  return s;
}

double RequiredDiskAlpha(const SimulationOptions& o, const lft::LoopMargins& hinf_hover) {
  return o.conventional_min_disk_alpha > 0 ? o.conventional_min_disk_alpha : hinf_hover.disk.alpha;
}

std::vector<Scenario> WindScenarios(const SimulationOptions& o, double ts) {
  struct Def {
    const char* name;
    double wind_s;
    int cycles;
  };
  const Def defs[] = {{"constant", o.constant_duration_s, 1}, {"periodic", o.periodic_half_period_s, o.periodic_cycles}};
  GaussianNoise noise(static_cast<unsigned long long>(o.seed));
  std::vector<Scenario> out;
  for (const Def& def : defs) {
    Scenario s;
    s.name = def.name;
    s.wind_on_s = o.lead_in_s;
    // periodic: on for a half period, off for a half period, `cycles` times; the stage ends after the last off
    const double active = def.cycles == 1 ? def.wind_s : (2 * def.cycles - 1) * def.wind_s;
    s.wind_off_s = o.lead_in_s + active;
    const size_t N = static_cast<size_t>(std::llround((s.wind_off_s + o.settle_s) / ts)) + 1;
    for (size_t k = 0; k < N; ++k) {
      const double t = k * ts;
      s.t.push_back(t);
      bool on = t >= s.wind_on_s - 1e-9 && t < s.wind_off_s - 1e-9;
      if (on && def.cycles > 1) on = static_cast<long long>(std::floor((t - s.wind_on_s) / def.wind_s + 1e-9)) % 2 == 0;
      s.d.push_back(on ? o.wind_amplitude : 0.0);
      s.n.push_back(o.noise_std * noise.Next());
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Scenario> RunScenarios(const DobModels& m, const lft::StateSpace* conventional, const lft::StateSpace& hinf,
                                   const SimulationOptions& o, const std::string& conventional_missing) {
  const double ts = m.plant.Ts, kp = o.position_gain;
  std::vector<Scenario> out = WindScenarios(o, ts);
  auto stable = [&](const lft::StateSpace* dob) { return lft::SpectralRadius(HoverLoop(m, dob, kp)) < 1.0; };
  const bool run_b = stable(nullptr), run_c = conventional && stable(conventional), run_h = stable(&hinf);
  auto run = [&](const Scenario& s, const lft::StateSpace* dob, bool ok, const std::string& why, Trace* tr,
                 StageMetrics* mt) {
    if (!ok) {
      mt->not_run = why;
      return;
    }
    *tr = SimulateHover(m, dob, kp, s.d, s.n, o.actuator_limit);
    *mt = Stage(*tr, ts, s.wind_on_s, s.wind_off_s, o);
  };
  for (Scenario& s : out) {
    run(s, nullptr, run_b, "unstable", &s.baseline, &s.m_baseline);
    run(s, conventional, run_c, conventional ? "unstable" : conventional_missing, &s.conventional, &s.m_conventional);
    run(s, &hinf, run_h, "unstable", &s.hinf, &s.m_hinf);
  }
  return out;
}

double ResolveWindAmplitude(const DobModels& m, const SimulationOptions& o, std::string* how) {
  char b[200];
  if (o.wind_amplitude != 0.0) {
    std::snprintf(b, sizeof b, "%g (simulation.wind_amplitude)", o.wind_amplitude);
    *how = b;
    return o.wind_amplitude;
  }
  if (o.reference_paper) {
    std::snprintf(b, sizeof b, "%g (the paper's, simulation.reference \"paper\")", SimulationOptions::kPaperWindAmplitude);
    *how = b;
    return SimulationOptions::kPaperWindAmplitude;
  }
  SimulationOptions unit = o;
  unit.wind_amplitude = 1.0;
  unit.noise_std = 0.0;
  const Scenario s = WindScenarios(unit, m.plant.Ts).front();  // the constant stage
  double peak = 0.0;
  if (lft::SpectralRadius(HoverLoop(m, nullptr, o.position_gain)) < 1.0) {
    const Trace tr = SimulateHover(m, nullptr, o.position_gain, s.d, s.n);
    for (double x : tr.x) peak = std::max(peak, std::abs(x));
  }
  if (!(peak > 0) || !std::isfinite(peak)) {
    std::snprintf(b, sizeof b, "%g (the paper's: the baseline's hover loop gives no finite peak to scale by)",
                  SimulationOptions::kPaperWindAmplitude);
    *how = b;
    return SimulationOptions::kPaperWindAmplitude;
  }
  const double a = -SimulationOptions::kDefaultWindPeakErrorM / peak;
  std::snprintf(b, sizeof b, "%.4g (derived: moves the baseline %g m at worst in the constant stage)", a,
                SimulationOptions::kDefaultWindPeakErrorM);
  *how = b;
  return a;
}

SimulationResult RunHoverExperiment(const DobModels& m, const lft::StateSpace& hinf, const SimulationOptions& o_in,
                                    const Uncertainty& family, const lft::StateSpace* true_plant) {
  SimulationResult r;
  SimulationOptions o = o_in;
  o.wind_amplitude = r.wind_amplitude = ResolveWindAmplitude(m, o_in, &r.wind_source);
  const double kp = o.position_gain;
  // Both DOBs are designed (and the conventional one tuned) for the design plant.
  r.requirement = RequiredConventional(m, o, hinf, family);
  r.conventional = DesignConventionalDob(m, o, r.requirement);
  DobModels truth = m;
  if (true_plant) {
    truth.plant = *true_plant;
    r.on_true_plant = true;
  }
  const lft::StateSpace Ch = HoverController(truth, kp);
  r.hinf_hover_margins = lft::Margins(DobLoopGain(truth.plant, Ch, hinf));
  r.baseline_hover_margins = lft::Margins(lft::Series(truth.plant, Ch));
  r.baseline_hover_spectral_radius = lft::SpectralRadius(HoverLoop(truth, nullptr, kp));
  r.hinf_hover_spectral_radius = lft::SpectralRadius(HoverLoop(truth, &hinf, kp));
  r.baseline_hover_stable = r.baseline_hover_spectral_radius < 1.0;
  r.hinf_hover_stable = r.hinf_hover_spectral_radius < 1.0;
  const lft::StateSpace* conv = r.conventional.ok ? &r.conventional.dob : nullptr;
  r.conventional_hover_spectral_radius =
      conv ? lft::SpectralRadius(HoverLoop(truth, conv, kp)) : std::numeric_limits<double>::quiet_NaN();
  const bool conv_stable = conv && r.conventional_hover_spectral_radius < 1.0;
  auto gain = [&](const lft::StateSpace* dob, bool stable) {
    return stable ? NoiseActuatorGain(truth, dob, kp) : std::numeric_limits<double>::infinity();
  };
  r.baseline_noise_gain = gain(nullptr, r.baseline_hover_stable);
  r.conventional_noise_gain = conv ? gain(conv, conv_stable) : std::numeric_limits<double>::quiet_NaN();
  r.hinf_noise_gain = gain(&hinf, r.hinf_hover_stable);
  r.scenarios = RunScenarios(truth, conv, hinf, o, "not found: " + r.conventional.message);
  return r;
}

}  // namespace hinfdob::synth
