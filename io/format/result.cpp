#include "io/format/result.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/format/json_path.h"
#include "io/codegen/c_header.h"
#include "io/report/bode.h"
#include "io/report/report.h"
#include "lft/analysis.h"
#include "lft/hinf_norm.h"

namespace hinfdob::io {

using nlohmann::json;

namespace {

json Vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

json SolveJson(const lmi::SdpResult& r) {
  json d = json::object();
  static const char* names[6] = {"err1", "err2", "err3", "err4", "err5", "err6"};
  for (size_t k = 0; k < r.dimacs.size(); ++k) d[names[k]] = FiniteOrNull(r.dimacs[k]);
  return {{"status", lmi::ToString(r.status)}, {"message", r.message}, {"objective", FiniteOrNull(r.primal_objective)},
          {"dual_objective", FiniteOrNull(r.dual_objective)}, {"iterations", r.iterations}, {"time_s", r.time_s},
          {"dimacs", d}};
}
}  // namespace

json SisoJson(const synth::SisoPart& p) {
  json j;
  j["proper"] = p.proper;
  if (p.proper) {
    const lft::Tf tf = lft::ZpkToTf(p.zpk);
    j["num"] = Vec(tf.num);
    j["den"] = Vec(tf.den);
  }
  j["zeros"] = RootsJson(p.zpk.zeros);
  j["poles"] = RootsJson(p.zpk.poles);
  j["gain"] = p.zpk.gain;
  j["stable"] = p.stable;
  j["spectral_radius"] = p.spectral_radius;
  return j;
}

json WarningsJson(const synth::DesignWarnings& w) {
  json a = json::array();
  for (const auto& x : w)
    a.push_back({{"code", x.code}, {"message", x.message}, {"value", x.value ? FiniteOrNull(*x.value) : json(nullptr)}});
  return a;
}

synth::DesignWarnings AllWarnings(const synth::DobDesign& d, const synth::HeaderPlan* plan) {
  synth::DesignWarnings w = d.warnings;
  if (plan) w.insert(w.end(), plan->warnings.begin(), plan->warnings.end());
  return w;
}

json ResultJson(const Spec& spec, const synth::DobDesign& d, const synth::HeaderPlan* plan, const Timing& t) {
  const synth::GeneralizedPlant& gp = d.gp;
  const synth::SynthesisResult& r = d.synthesis;
  const synth::DobParts& parts = d.parts;
  json j;
  j["name"] = spec.name;
  j["gamma"] = r.gamma;
  j["gamma_peak_rad_s"] = r.gamma_peak_w;
  j["gamma_lmi"] = r.gamma_lmi;
  j["gamma_min_lmi"] = r.gamma_min_lmi;
  j["gamma_min_certified"] = r.gamma_min_certified;
  j["gamma_lower_bound"] = r.gamma_lower_bound ? json(*r.gamma_lower_bound) : json(nullptr);
  j["gamma_lower_bound_method"] = r.gamma_lower_bound ? json(r.gamma_lower_bound_method) : json(nullptr);
  {
    const auto& b = r.lower_bound;
    j["lower_bound"] = {{"method", r.gamma_lower_bound ? json(r.gamma_lower_bound_method) : json(nullptr)},
                        {"certificate", b.ok ? json("lower_bound.csv") : json(nullptr)},
                        {"horizon", b.ok ? json(b.horizon) : json(nullptr)},
                        {"route", b.ok ? json(b.route) : json(nullptr)},
                        {"residual", b.ok ? json(b.residual) : json(nullptr)},
                        {"head_energy", b.ok ? json(b.head_energy) : json(nullptr)},
                        {"gamma_shorter_horizon", b.ok && b.gamma_shorter > 0 ? json(b.gamma_shorter) : json(nullptr)},
                        {"why_not_certified", b.ok ? json(nullptr) : json(b.why)}};
  }
  const auto& K = r.dob;
  j["dob"] = {{"sample_time", K.Ts},   {"inputs", {"u_e", "y_m"}}, {"output", "d_hat"},
              {"order", K.order()},    {"A", MatrixJson(K.A)},     {"B", MatrixJson(K.B)},
              {"C", MatrixJson(K.C)},  {"D", MatrixJson(K.D)}};
  j["D1"] = SisoJson(parts.D1);
  j["D2"] = SisoJson(parts.D2);
  j["Q"] = SisoJson(parts.Q);
  j["Gn_inv"] = SisoJson(parts.Gn_inv);
  j["closed_loop"] = {{"spectral_radius", r.closed_loop_spectral_radius}, {"stable", r.closed_loop_stable}};
  j["conditioning"] = {{"cond_X", FiniteOrNull(r.conditioning.cond_X)},
                       {"cond_Y", FiniteOrNull(r.conditioning.cond_Y)},
                       {"cond_I_minus_XY", FiniteOrNull(r.conditioning.cond_I_minus_XY)},
                       {"kappa", r.conditioning.kappa},
                       {"cond_P", FiniteOrNull(r.conditioning.cond_P)},
                       {"norm_L", FiniteOrNull(r.conditioning.norm_L)},
                       {"norm_M", FiniteOrNull(r.conditioning.norm_M)},
                       {"backoff", r.conditioning.backoff},
                       {"loop_shift_rcond", r.loop_shift_rcond},
                       {"retries", r.retries}};
  j["conditioning"]["dob_spectral_radius"] = d.size.spectral_radius;
  j["conditioning"]["dob_fastest_pole_rad_s"] = d.size.fastest_pole_rad_s;
  j["conditioning"]["dob_peak_gain"] = FiniteOrNull(d.size.peak_gain);
  j["formulation"] = synth::ToString(r.formulation);
  j["solver"] = {{"name", "ipopt-barrier"},
                 {"status", lmi::ToString(r.gamma_solve.status)},
                 {"iterations", r.gamma_solve.iterations + r.conditioning_solve.iterations},
                 {"time_s", r.gamma_solve.time_s + r.conditioning_solve.time_s},
                 {"gamma_solve", SolveJson(r.gamma_solve)},
                 {"conditioning_solve", SolveJson(r.conditioning_solve)}};
  j["plant"] = {{"order", gp.P.order()}, {"rank_D21", gp.checks.rank_D21}, {"norm_D22", gp.checks.norm_D22}};
  j["synthesis_options"] = {{"tolerance", spec.synthesis.tolerance},
                            {"backoff", spec.synthesis.backoff},
                            {"verify_tolerance", spec.synthesis.verify_tolerance},
                            {"formulation", synth::ToString(spec.synthesis.formulation)},
                            {"lower_bound_max_horizon", spec.synthesis.lower_bound_max_horizon},
                            {"max_iterations", spec.synthesis.max_iterations},
                            {"time_limit_s", spec.synthesis.time_limit_s}};
  j["timing"] = {{"parse_s", t.parse_s}, {"plant_s", t.plant_s}, {"solve_s", t.solve_s},
                 {"lower_bound_s", t.lower_bound_s},
                 {"verify_s", t.verify_s}, {"analysis_s", t.analysis_s}, {"total_s", t.total_s}};
  j["provenance"] = {{"generator_version", HINFDOB_VERSION}, {"spec_sha256", spec.sha256}};
  j["gamma_baseline"] = d.gamma_baseline;
  const synth::Float32Check& f32 = d.float32;
  j["float32"] = {{"stable", f32.stable}, {"spectral_radius", f32.spectral_radius}, {"gamma", f32.gamma},
                  {"gamma_rel_change", f32.gamma_rel_change}, {"max_pole_shift", f32.max_pole_shift}};
  if (plan) j["header"] = HeaderJson(spec, *plan);
  if (d.analyzed) {
    const json aj = AnalysisJson(d.analysis);
    j["margins"] = {{"baseline", aj["baseline"]}, {"dob", aj["dob"]}};
    j["bandwidth"] = aj["bandwidth"];
  }
  if (d.robust_hinf) {
    j["robust"]["hinf"] = LoopRobustnessJson(*d.robust_hinf, /*with_modes=*/false);
    j["robust"]["hinf"]["loop"] = "velocity";
  }
  j["warnings"] = WarningsJson(AllWarnings(d, plan));
  j["discrete_models"] = DiscreteModelsJson(spec);
  j["spec"] = spec.json;  // result.json is self-contained: bode, check and simulate need the models
  return j;
}

lft::StateSpace DobFromResult(const json& result, const std::string& source, double sample_time) {
  try {
    if (!result.is_object() || !result.contains("dob")) Fail("dob", "missing (not a result.json of hinfdob synth?)");
    const json& d = GetObject(result["dob"], "dob");
    for (const char* k : {"A", "B", "C", "D", "sample_time"})
      if (!d.contains(k)) Fail("dob", std::string("missing required key '") + k + "'");
    const double ts = GetNumber(d["sample_time"], "dob.sample_time");
    if (std::abs(ts - sample_time) > 1e-12 * sample_time)
      Fail("dob.sample_time", "is " + json(ts).dump() + " s, the spec's sample_time is " + json(sample_time).dump() +
                                  " s");
    auto mat = [&](const char* k, long rows, long cols) {
      const std::string kp = std::string("dob.") + k;
      const json& a = GetArray(d[k], kp);
      if (rows >= 0 && static_cast<long>(a.size()) != rows)
        Fail(kp, "expected " + std::to_string(rows) + " rows, got " + std::to_string(a.size()));
      const long r = static_cast<long>(a.size());
      Eigen::MatrixXd m(r, cols);
      for (long i = 0; i < r; ++i) {
        const std::string rp = IndexPath(kp, static_cast<size_t>(i));
        const json& row = GetArray(a[static_cast<size_t>(i)], rp);
        if (static_cast<long>(row.size()) != cols)
          Fail(rp, "expected " + std::to_string(cols) + " entries, got " + std::to_string(row.size()));
        for (long jj = 0; jj < cols; ++jj) {
          const std::string ep = IndexPath(rp, static_cast<size_t>(jj));
          m(i, jj) = GetNumber(row[static_cast<size_t>(jj)], ep);
          if (std::abs(m(i, jj)) > kMaxDobEntry)
            Fail(ep, "magnitude " + json(m(i, jj)).dump() + " is above the limit 1e100 of a DOB's entries");
        }
      }
      return m;
    };
    const long n = static_cast<long>(GetArray(d["A"], "dob.A").size());
    if (n > kMaxDobOrder)
      Fail("dob.A", "order " + std::to_string(n) + " is above the limit " + std::to_string(kMaxDobOrder));
    Eigen::MatrixXd A = mat("A", n, n), B = mat("B", n, 2), C = mat("C", 1, n), D = mat("D", 1, 2);
    return lft::StateSpace(A, B, C, D, ts);
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(source + ": dob: " + e.what());
  }
}

std::string LowerBoundCsv(const synth::ZeroOutputBound& b) {
  std::string out = "k,n_prime,d_prime,z,u_e,y_m\n";
  char line[256];
  for (Eigen::Index k = 0; k < b.disturbance.rows(); ++k) {
    std::snprintf(line, sizeof line, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(k),
                  b.disturbance(k, 0), b.disturbance(k, 1), b.response(k, 0), b.response(k, 1), b.response(k, 2));
    out += line;
  }
  return out;
}

}  // namespace hinfdob::io
