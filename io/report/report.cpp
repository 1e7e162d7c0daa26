#include "io/report/report.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "io/format/json_path.h"
#include "lft/analysis.h"

namespace hinfdob::io {

namespace {
constexpr double kPi = 3.14159265358979323846;
// A pole this close to z = 0 is a delay (a double pole at 0 comes out of the
// eigenvalues at +-sqrt(eps) ~ 1e-8); this close to z = 1, an integrator.
constexpr double kPoleAtZeroTol = 1e-6, kPoleAtOneTol = 1e-9;
}  // namespace

using nlohmann::json;

json RootJson(const lft::Complex& r) {
  if (r.imag() == 0.0) return r.real();
  return json::array({r.real(), r.imag()});
}

json RootsJson(const lft::Roots& r) {
  json a = json::array();
  for (const auto& x : r) a.push_back(RootJson(x));
  return a;
}

json MatrixJson(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    a.push_back(row);
  }
  return a;
}

json PlantReportJson(const Spec& spec, const synth::GeneralizedPlant& gp) {
  const auto& c = gp.checks;
  json fixed = json::array();
  for (const auto& f : c.fixed_modes)
    fixed.push_back({{"pole", RootJson(f.pole)},
                     {"uncontrollable_from_d_hat", f.uncontrollable},
                     {"unobservable_from_measurements", f.unobservable}});
  json j;
  j["name"] = spec.name;
  j["sample_time"] = spec.sample_time;
  j["order"] = gp.P.order();
  j["expected_order"] = gp.expected_order;
  j["inputs"] = {"n'", "d'", "d_hat"};
  j["outputs"] = {"z", "u_e", "y_m"};
  j["poles"] = RootsJson(lft::Poles(gp.P));
  j["spectral_radius"] = lft::SpectralRadius(gp.P);
  j["baseline_poles"] = RootsJson(lft::Poles(gp.baseline_loop));
  j["estimation_order"] = gp.estimation.order();
  j["checks"] = {{"baseline_stable", c.baseline_stable},
                 {"baseline_spectral_radius", c.baseline_spectral_radius},
                 {"stabilizable", c.stabilizable},
                 {"detectable", c.detectable},
                 {"rank_D12", c.rank_D12},
                 {"rank_D21", c.rank_D21},
                 {"d21_full_row_rank", c.d21_full_row_rank},
                 {"norm_D22", c.norm_D22},
                 {"fixed_modes", fixed},
                 {"notes", c.notes}};
  j["discrete_models"] = DiscreteModelsJson(spec);
  j["models"] = {{"plant", spec.plant.form},
                 {"baseline", spec.baseline.form},
                 {"noise_weight", spec.noise_weight.form},
                 {"disturbance_weight", spec.disturbance_weight.form}};
  j["spec_sha256"] = spec.sha256;
  return j;
}

std::string PoleInHz(const lft::Complex& p, double ts) {
  char b[160];
  const double r = std::abs(p);
  // within rounding of z = 0 (a delay's poles, eigenvalues of a defective block) or of z = 1
  if (r < kPoleAtZeroTol) {
    std::snprintf(b, sizeof b, "%-24s a one-sample delay", synth::FormatRoot(p).c_str());
    return b;
  }
  const lft::Complex sp = lft::Complex(std::log(r), std::arg(p)) / ts;  // s = ln z / Ts
  const double wn = std::abs(sp), f = wn / (2.0 * kPi), zeta = wn > 0 ? -sp.real() / wn : 0.0;
  if (std::abs(p - 1.0) < kPoleAtOneTol) {
    std::snprintf(b, sizeof b, "%-24s an integrator", synth::FormatRoot(p).c_str());
    return b;
  }
  const char* kind = r >= 1.0 ? "  (UNSTABLE)" : "";
  if (p.imag() == 0.0 && p.real() > 0.0)
    std::snprintf(b, sizeof b, "%-24s %.4g Hz (time constant %.4g s)%s", synth::FormatRoot(p).c_str(), f,
                  wn > 0 ? 1.0 / wn : std::numeric_limits<double>::infinity(), kind);
  else
    std::snprintf(b, sizeof b, "%-24s %.4g Hz, damping %.3g%s", synth::FormatRoot(p).c_str(), f, zeta, kind);
  std::string s = b;
  for (auto pos = s.find("inf s"); pos != std::string::npos; pos = s.find("inf s")) s.replace(pos, 5, "none");
  return s;
}

std::string PlantReportText(const Spec& spec, const synth::GeneralizedPlant& gp) {
  const auto& c = gp.checks;
  std::ostringstream os;
  auto roots = [&](const lft::Roots& r) {
    std::string s;
    for (const auto& x : r) s += (s.empty() ? "" : ", ") + synth::FormatRoot(x);
    return s;
  };
  char buf[160];
  os << "generalized plant of '" << spec.name << "' (Ts = " << spec.sample_time << " s)\n";
  os << "  inputs  [n', d', d_hat]   outputs [z, u_e, y_m]\n";
  os << "  order   " << gp.P.order() << " (G " << spec.plant.ss.order() << " + C " << spec.baseline.ss.order()
     << " + Wn " << spec.noise_weight.ss.order() << " + Wd " << spec.disturbance_weight.ss.order() << ")\n";
  os << "  poles   " << roots(lft::Poles(gp.P)) << "\n";
  std::snprintf(buf, sizeof buf, "  spectral radius %.6g\n", lft::SpectralRadius(gp.P));
  os << buf;
  os << "models (poles in z, and as s = ln(z) / Ts: natural frequency and damping)\n";
  for (const auto& [label, model] : {std::pair<const char*, const SpecModel*>{"G ", &spec.plant},
                                     {"C ", &spec.baseline},
                                     {"Wn", &spec.noise_weight},
                                     {"Wd", &spec.disturbance_weight}}) {
    const lft::Roots ps = model->has_zpk ? model->zpk.poles : lft::Poles(model->ss);
    os << "  " << label << "      " << (ps.empty() ? "no poles (a static gain)" : "") << "\n";
    for (const auto& p : ps) {
      if (p.imag() < 0) continue;  // one line per conjugate pair
      os << "            " << PoleInHz(p, spec.sample_time) << "\n";
    }
  }
  os << "baseline loop (G, C)\n";
  os << "  poles   " << roots(lft::Poles(gp.baseline_loop)) << "\n";
  std::snprintf(buf, sizeof buf, "  %s, spectral radius %.6g\n", c.baseline_stable ? "stable" : "UNSTABLE",
                c.baseline_spectral_radius);
  os << buf;
  os << "estimation plant (G, Wn, Wd; u_e a known input: what the DOB observes)\n";
  os << "  order   " << gp.estimation.order() << ", inputs [n', d', d_hat, u_e], outputs [z, y_m]\n";
  os << "checks\n";
  os << "  (A, B2) stabilizable:  " << (c.stabilizable ? "yes" : "NO") << "\n";
  os << "  (C2, A) detectable:    " << (c.detectable ? "yes" : "NO") << "\n";
  os << "  rank D12 = " << c.rank_D12 << " (of 1), rank D21 = " << c.rank_D21 << " (of 2)"
     << (c.d21_full_row_rank ? "" : ": singular problem") << "\n";
  std::snprintf(buf, sizeof buf, "  ||D22|| = %.6g\n", c.norm_D22);
  os << buf;
  for (const auto& n : c.notes) os << "  note: " << n << "\n";
  return os.str();
}

json LoopRobustnessJson(const synth::LoopRobustness& r, bool with_modes) {
  json j = {{"nominal_stable", r.nominal_stable},
            {"gain_range_low", FiniteOrNull(r.gain_range.low)},
            {"gain_range_high", FiniteOrNull(r.gain_range.high)},
            {"delay_margin_samples", r.delay_margin_samples},
            {"delay_margin_s", r.delay_margin_s},
            {"multiplicative_margin", r.multiplicative_margin ? json(*r.multiplicative_margin) : json(nullptr)},
            {"multiplicative_w", r.multiplicative_margin ? json(r.multiplicative_w) : json(nullptr)},
            {"flexible_modes_stable_fraction", r.modes_stable_fraction},
            {"family_stable", r.family_stable},
            {"violations", r.violations}};
  if (with_modes) {
    json modes = json::array();
    for (const auto& p : r.modes)
      modes.push_back({{"freq_hz", p.mode.freq_hz}, {"damping", p.mode.damping}, {"stable", p.stable},
                       {"spectral_radius", p.spectral_radius}});
    j["flexible_modes"] = modes;
  }
  return j;
}

bool HasFeasiblePoint(const lmi::SdpResult& r) {
  switch (r.status) {
    case lmi::SdpStatus::kOptimal:
    case lmi::SdpStatus::kInaccurate:
    case lmi::SdpStatus::kFeasible:
    case lmi::SdpStatus::kNotRun: return r.x.size() > 0;
    default: return false;
  }
}

json SdpReportJson(const lmi::SdpProblem& p, const lmi::SdpResult& r, const std::string& solver) {
  json j;
  j["solver"] = solver;
  j["status"] = lmi::ToString(r.status);
  j["message"] = r.message;
  j["m"] = p.num_vars();
  j["block_sizes"] = p.block_sizes;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  j["objective"] = HasFeasiblePoint(r) ? num(r.primal_objective) : json(nullptr);
  j["dual_objective"] = r.has_pair ? num(r.dual_objective) : json(nullptr);
  j["gap"] = r.has_pair ? num(r.gap) : json(nullptr);
  j["reason"] = r.reason.empty() ? json(nullptr) : json(r.reason);
  j["x"] = std::vector<double>(r.x.data(), r.x.data() + r.x.size());
  json d = json::object();
  static const char* names[6] = {"err1", "err2", "err3", "err4", "err5", "err6"};
  for (size_t k = 0; k < r.dimacs.size(); ++k) d[names[k]] = r.dimacs[k];
  j["dimacs"] = d;
  j["iterations"] = r.iterations;
  j["phase1_iterations"] = r.phase1_iterations;
  j["primal_dual_iterations"] = r.primal_dual_iterations;
  j["stages"] = r.stages;
  j["time_s"] = r.time_s;
  return j;
}

std::string SdpReportText(const lmi::SdpProblem& p, const lmi::SdpResult& r, const std::string& solver) {
  std::ostringstream os;
  char buf[256];
  os << "solver     " << solver << "\n";
  os << "problem    m = " << p.num_vars() << ", " << p.num_blocks() << " blocks, total dimension " << p.TotalDim()
     << "\n";
  os << "status     " << lmi::ToString(r.status) << "\n";
  os << "message    " << r.message << "\n";
  if (HasFeasiblePoint(r)) {
    if (r.has_pair)
      std::snprintf(buf, sizeof buf, "objective  %.10g (primal)  %.10g (dual), relative gap %.2g\n", r.primal_objective,
                    r.dual_objective, r.gap);
    else
      std::snprintf(buf, sizeof buf, "objective  %.10g (primal, strictly feasible; no certified dual)\n",
                    r.primal_objective);
    os << buf;
  }
  if (!r.reason.empty()) os << "reason     " << r.reason << "\n";
  if (r.dimacs.size() == 6) {
    std::snprintf(buf, sizeof buf, "DIMACS     %.1e %.1e %.1e %.1e %.1e %.1e\n", r.dimacs[0], r.dimacs[1],
                  r.dimacs[2], r.dimacs[3], r.dimacs[4], r.dimacs[5]);
    os << buf;
  }
  std::snprintf(buf, sizeof buf, "iterations %d (primal-dual %d, phase I %d), %d barrier stages, %.3f s\n",
                r.iterations, r.primal_dual_iterations, r.phase1_iterations, r.stages, r.time_s);
  os << buf;
  return os.str();
}

}  // namespace hinfdob::io
