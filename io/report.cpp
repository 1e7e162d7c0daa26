#include "io/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "lft/analysis.h"

namespace hinfdob::io {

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
  j["models"] = {{"plant", spec.plant.form},
                 {"baseline", spec.baseline.form},
                 {"noise_weight", spec.noise_weight.form},
                 {"disturbance_weight", spec.disturbance_weight.form}};
  j["spec_sha256"] = spec.sha256;
  return j;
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
  os << "baseline loop (G, C)\n";
  os << "  poles   " << roots(lft::Poles(gp.baseline_loop)) << "\n";
  std::snprintf(buf, sizeof buf, "  %s, spectral radius %.6g\n", c.baseline_stable ? "stable" : "UNSTABLE",
                c.baseline_spectral_radius);
  os << buf;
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

}  // namespace hinfdob::io
