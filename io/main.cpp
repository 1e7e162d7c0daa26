// hinfdob: H-infinity disturbance-observer design for flight controllers.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "io/json_path.h"
#include "io/report.h"
#include "io/spec.h"
#include "synth/generalized_plant.h"
#include "io/result.h"
#include "io/c_header.h"
#include "io/staged_dir.h"
#include "io/bode.h"
#include "io/check.h"
#include "io/simulation_report.h"
#include "io/sweep.h"
#include <unistd.h>
#include "synth/simulation.h"
#include "synth/dob_analysis.h"
#include "lft/hinf_norm.h"
#include "lft/interconnect.h"
#include "synth/design.h"
#include "synth/dob_parts.h"
#include "synth/hinf_synthesis.h"
#include <chrono>
#include "lmi/sdp_solver.h"
#include "lmi/sdpa_io.h"

namespace {

constexpr int kExitOk = 0, kExitUnsolved = 1, kExitBadInput = 2;

int RunPlant(const std::string& spec_path, bool as_json) {
  const hinfdob::io::Spec spec = hinfdob::io::ParseSpecFile(spec_path);
  const auto gp = hinfdob::synth::BuildGeneralizedPlant(spec.Models());
  if (as_json)
    std::cout << hinfdob::io::PlantReportJson(spec, gp).dump(2) << "\n";
  else
    std::cout << hinfdob::io::PlantReportText(spec, gp);
  const auto& c = gp.checks;
  return (c.stabilizable && c.detectable) ? kExitOk : kExitUnsolved;
}

int RunSdp(const std::string& path, bool as_json) {
  hinfdob::lmi::SdpProblem p;
  try {
    p = hinfdob::lmi::ReadSdpaFile(path);
  } catch (const hinfdob::lmi::SdpaFormatError& e) {
    throw hinfdob::io::InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw hinfdob::io::InputError(path + ": " + e.what());
  }
  const hinfdob::lmi::IpoptSdpSolver solver;
  const hinfdob::lmi::SdpResult r = solver.Solve(p);
  const nlohmann::json j = hinfdob::io::SdpReportJson(p, r, solver.name());
  if (as_json)
    std::cout << j.dump(2) << "\n";
  else
    std::cout << hinfdob::io::SdpReportText(p, r, solver.name());
  return r.status == hinfdob::lmi::SdpStatus::kOptimal ? kExitOk : kExitUnsolved;
}

double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void PrintMargins(const char* label, const hinfdob::lft::LoopMargins& m) {
  std::printf("  %-20s PM %.2f deg at %.4g rad/s, GM %.2f dB at %.4g rad/s, DM %.4g s, disk alpha %.4f "
              "(+-%.2f dB, +-%.2f deg)%s\n",
              label, m.phase_margin_deg, m.phase_margin_w, m.gain_margin_db, m.gain_margin_w, m.delay_margin_s,
              m.disk.alpha, m.disk.gain_margin_db, m.disk.phase_margin_deg,
              m.closed_loop_stable ? "" : "  CLOSED LOOP UNSTABLE");
  if (m.gain_crossovers.size() > 1 || m.phase_crossovers.size() > 1) {
    std::printf("  %-20s", "");
    for (const auto& g : m.gain_crossovers) std::printf(" |L|=1 at %.4g (PM %.1f)", g.w, g.phase_margin_deg);
    for (const auto& p : m.phase_crossovers) std::printf(" -180 at %.4g (GM %.1f dB)", p.w, p.gain_margin_db);
    std::printf("\n");
  }
}

void PrintAnalysis(const hinfdob::synth::DobAnalysis& a) {
  PrintMargins("margins, baseline", a.baseline);
  PrintMargins("margins, with DOB", a.with_dob);
  const auto& b = a.bandwidth;
  std::printf("  d -> d_hat           within +-%.0f dB from %.3g to %.3g Hz, -3 dB at %.3f Hz, peak %.2f dB\n",
              hinfdob::synth::kBandDb, b.band_low_hz, b.band_high_hz, b.bw_3db_hz, b.d_peak_db);
  std::printf("  n -> d_hat           peak %.2f dB at %.3f Hz\n", b.n_peak_db, b.n_peak_hz);
}

int RunSynth(const std::string& spec_path, const std::string& out_dir, bool as_json, bool trace) {
  using namespace hinfdob;
  const auto t0 = std::chrono::steady_clock::now();
  io::Timing timing;
  io::Spec spec = io::ParseSpecFile(spec_path);
  spec.synthesis.trace = trace;
  timing.parse_s = Since(t0);
  const synth::DobDesign d = synth::DesignDob(spec.Models(), spec.synthesis);
  const synth::SynthesisResult& r = d.synthesis;
  timing.plant_s = d.plant_s;
  timing.solve_s = r.time_solve_s;
  timing.verify_s = r.time_verify_s;
  timing.lower_bound_s = r.lower_bound.time_s;
  timing.analysis_s = d.analysis_s;
  if (!d.ok()) {
    const bool plant = d.status == synth::DesignStatus::kNotStabilizable || d.status == synth::DesignStatus::kNotDetectable;
    std::cerr << "hinfdob: " << (plant ? spec_path + ": " : std::string()) << d.message << "\n";
    return kExitUnsolved;
  }
  const synth::GeneralizedPlant& gp = d.gp;
  const synth::DobParts& parts = d.parts;
  const double gamma_baseline = d.gamma_baseline;
  const synth::Float32Check& f32 = d.float32;
  const synth::DobLoops& loops = d.loops;
  const synth::DobAnalysis& an = d.analysis;
  // Every exported coefficient is checked before anything is written.
  const io::HeaderPlan plan = io::PlanHeader(spec, d.modal, r.dob, parts);
  if (!plan.ok) {
    std::cerr << "hinfdob: synthesis failed: exported table " << plan.why << "; nothing written\n";
    return kExitUnsolved;
  }
  timing.total_s = Since(t0);
  nlohmann::json j = io::ResultJson(spec, gp, r, parts, timing);
  j["gamma_baseline"] = gamma_baseline;
  j["float32"] = {{"stable", f32.stable}, {"spectral_radius", f32.spectral_radius}, {"gamma", f32.gamma},
                  {"gamma_rel_change", f32.gamma_rel_change}, {"max_pole_shift", f32.max_pole_shift}};
  j["header"] = io::HeaderJson(spec, plan);
  const nlohmann::json aj = io::AnalysisJson(an);
  j["margins"] = {{"baseline", aj["baseline"]}, {"dob", aj["dob"]}};
  j["bandwidth"] = aj["bandwidth"];
  j["spec"] = spec.json;  // result.json is self-contained: bode, check and simulate need the models
  io::StagedDir out(out_dir);
  io::WriteBode(out, "plots", loops, r.dob);
  out.WriteText("result.json", j.dump(2) + "\n");
  if (r.lower_bound.ok) out.WriteText("lower_bound.csv", io::LowerBoundCsv(r.lower_bound));
  out.WriteText(spec.name + "_dob.h", io::GenerateHeader(spec, plan, r.gamma, f32));
  if (spec.export_options.source_file) out.WriteText(spec.name + "_dob.c", io::GenerateSource(spec));
  if (spec.export_options.double_precision) {
    out.WriteText(spec.name + "_dob_f64.h", io::GenerateHeader(spec, plan, r.gamma, f32, true));
    if (spec.export_options.source_file) out.WriteText(spec.name + "_dob_f64.c", io::GenerateSource(spec, true));
  }
  out.Commit();
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("synthesized the H-inf DOB of '%s' (order %d)\n", spec.name.c_str(), static_cast<int>(r.dob.order()));
  std::printf("  gamma (verified)     %.6f  at %.4g rad/s   [baseline D = 0: %.4f]\n", r.gamma, r.gamma_peak_w,
              gamma_baseline);
  std::printf("  gamma (LMI)          %.6f  (gamma_min %.6f, backoff %.3g)\n", r.gamma_lmi, r.gamma_min_lmi,
              r.conditioning.backoff);
  if (r.lower_bound.ok)
    std::printf("  lower bound          %.7f  (every causal DOB: a %d-sample disturbance that keeps u_e, y_m at\n"
                "                       zero, residual %.1e; within %.2g of gamma, in %s/lower_bound.csv)\n",
                r.gamma_lower_bound, r.lower_bound.horizon, r.lower_bound.residual,
                r.gamma / r.gamma_lower_bound - 1.0, out_dir.c_str());
  else if (r.gamma_lower_bound > 0)
    std::printf("  lower bound          %.6f  (pointwise bound only: %s)\n", r.gamma_lower_bound,
                r.lower_bound.why.c_str());
  else
    std::printf("  lower bound          none certified\n");
  std::printf("  closed loop          %s, spectral radius %.6f (the Wd pole stays)\n",
              r.closed_loop_stable ? "stable" : "UNSTABLE", r.closed_loop_spectral_radius);
  if (r.formulation == "observer" || r.formulation == "estimator")
    std::printf("  conditioning         %s LMI: cond(P) %.2g, |L| %.3g, |M| %.3g\n", r.formulation.c_str(),
                r.conditioning.cond_P, r.conditioning.norm_L, r.conditioning.norm_M);
  else
    std::printf("  conditioning         cond(X) %.2g, cond(Y) %.2g, cond(I-XY) %.2g, kappa %.4g\n",
                r.conditioning.cond_X, r.conditioning.cond_Y, r.conditioning.cond_I_minus_XY, r.conditioning.kappa);
  std::printf("  parts                D1 %s, D2 %s, Q %s, Gn^-1 %s\n", parts.D1.stable ? "stable" : "unstable",
              parts.D2.stable ? "stable" : "unstable", parts.Q.stable ? "stable" : "unstable",
              !parts.Gn_inv.proper ? "improper" : parts.Gn_inv.stable ? "stable" : "unstable");
  std::printf("  time                 %.2f s (parse %.3f, plant %.3f, solve %.2f, verify %.3f, lower bound %.2f on a\n"
              "                       second thread, float32 check + analysis %.2f)\n",
              timing.total_s, timing.parse_s, timing.plant_s, timing.solve_s, timing.verify_s, timing.lower_bound_s,
              timing.analysis_s);
  std::printf("  float32              %s, gamma %.6f (%.2g relative change)\n", f32.stable ? "stable" : "UNSTABLE",
              f32.gamma, f32.gamma_rel_change);
  PrintAnalysis(an);
  std::printf("  wrote                %s/result.json, %s/%s_dob.h, %s/plots/ (Bode CSV + SVG)\n", out_dir.c_str(),
              out_dir.c_str(), spec.name.c_str(), out_dir.c_str());
  return kExitOk;
}

// Reads result.json written by synth: the document, its spec and its DOB.
struct LoadedResult {
  nlohmann::json doc;
  hinfdob::io::Spec spec;
  hinfdob::lft::StateSpace dob;
};

LoadedResult LoadResult(const std::string& path) {
  using namespace hinfdob;
  LoadedResult l;
  l.doc = io::ParseJsonFile(path);
  if (!l.doc.is_object() || !l.doc.contains("spec"))
    throw io::InputError(path + ": spec: missing (not a result.json of hinfdob synth " HINFDOB_VERSION "?)");
  try {
    l.spec = io::ParseSpec(l.doc["spec"]);
  } catch (const io::InputError& e) {
    throw io::InputError(path + ": spec." + e.what());
  }
  l.dob = io::DobFromResult(l.doc, path);
  return l;
}

int RunBode(const std::string& result_path, const std::string& out_dir, bool as_json) {
  using namespace hinfdob;
  const LoadedResult l = LoadResult(result_path);
  const synth::DobModels models = l.spec.Models();
  const synth::DobLoops loops = synth::BuildDobLoops(models, l.dob);
  const synth::DobAnalysis an = synth::Analyze(loops);
  const nlohmann::json aj = io::AnalysisJson(an);
  io::StagedDir out(out_dir);
  const auto files = io::WriteBode(out, ".", loops, l.dob);
  out.WriteText("analysis.json", aj.dump(2) + "\n");
  out.Commit();
  if (as_json) {
    std::cout << aj.dump(2) << "\n";
    return kExitOk;
  }
  PrintAnalysis(an);
  std::printf("  wrote                %zu files into %s (CSV + SVG per response, analysis.json)\n", files.size() + 1,
              out_dir.c_str());
  return kExitOk;
}

int RunSimulate(const std::string& spec_path, const std::string& result_path, const std::string& out_dir,
                bool as_json) {
  using namespace hinfdob;
  const io::Spec spec = io::ParseSpecFile(spec_path);
  const synth::DobModels models = spec.Models();
  lft::StateSpace dob;
  std::string source;
  if (!result_path.empty()) {
    const LoadedResult l = LoadResult(result_path);
    for (const char* k : {"sample_time", "plant", "baseline", "weights"})
      if (l.doc["spec"][k] != spec.json[k])
        throw io::InputError(result_path + ": spec." + k + ": differs from " + spec_path +
                             " (the DOB was synthesized for other models)");
    dob = l.dob;
    source = result_path;
  } else {
    const synth::DobDesign d = synth::DesignDob(models, spec.synthesis, {/*analyze=*/false});
    if (!d.ok()) {
      std::cerr << "hinfdob: " << d.message << "\n";
      return kExitUnsolved;
    }
    dob = d.synthesis.dob;
    char buf[96];
    std::snprintf(buf, sizeof buf, "synthesized now (gamma %.6f)", d.synthesis.gamma);
    source = buf;
  }
  synth::SimulationResult sim;
  try {
    sim = synth::RunHoverExperiment(models, dob, spec.simulation);
  } catch (const std::runtime_error& e) {
    std::cerr << "hinfdob: simulation failed: " << e.what() << "\n";
    return kExitUnsolved;
  }
  io::StagedDir out(out_dir);
  io::WriteSimulation(out, sim, spec.simulation);
  out.Commit();
  if (as_json) {
    std::cout << io::SimulationJson(sim, spec.simulation).dump(2) << "\n";
    return kExitOk;
  }
  std::printf("hover-in-wind simulation of '%s' (H-inf DOB: %s)\n", spec.name.c_str(), source.c_str());
  std::printf("hover loop (position P %.3g closed): spectral radius baseline %.6f, H-inf %.6f%s\n",
              spec.simulation.position_gain, sim.baseline_hover_spectral_radius, sim.hinf_hover_spectral_radius,
              sim.hinf_hover_stable ? "" : "  UNSTABLE");
  std::cout << io::SimulationTables(sim, spec.simulation);
  std::printf("wrote %s/simulation.json, constant.csv, periodic.csv, position_error.svg, d_hat.svg\n",
              out_dir.c_str());
  return kExitOk;
}

int RunSweep(const std::string& spec_path, const std::string& grid_path, const std::string& out_dir, int threads,
             const std::string& shard) {
  using namespace hinfdob;
  const io::Spec spec = io::ParseSpecFile(spec_path);  // the base spec must be valid itself
  io::SweepGrid grid;
  try {
    grid = io::ParseGrid(io::ParseJsonFile(grid_path), spec.json);
  } catch (const io::InputError& e) {
    throw io::InputError(grid_path + ": " + e.what());
  }
  io::SweepOptions o;
  o.threads = threads;
  if (!shard.empty()) {
    int k = 0, n = 0;
    char extra = 0;
    if (std::sscanf(shard.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 1 || k > n)
      throw io::InputError("--shard: expected K/N with 1 <= K <= N, got '" + shard + "'");
    o.shard = k, o.shards = n;
  }
  const bool tty = ::isatty(2);
  if (tty)
    o.progress = [](size_t done, size_t total) {
      const int width = 40, filled = static_cast<int>(width * done / std::max<size_t>(total, 1));
      std::fprintf(stderr, "\r  [%s%s] %zu/%zu", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<nlohmann::json> lines = io::RunSweep(spec.json, grid, o);
  const double wall = Since(t0);
  std::string jsonl;
  for (const auto& l : lines) jsonl += l.dump() + "\n";
  const std::vector<size_t> front = io::ParetoFront(lines);
  io::StagedDir out(out_dir);
  out.WriteText("sweep.jsonl", jsonl);
  const int ok = io::WriteParetoSvg(lines, front, out.File("pareto.svg").string());
  out.Commit();
  int failed = 0;
  for (const auto& l : lines) failed += l["status"] != "ok";
  std::printf("swept %zu of %zu grid points (shard %d/%d) on %d workers in %.1f s: %d ok, %d failed\n",
              lines.size(), grid.size(), o.shard, o.shards,
              threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), wall, ok,
              failed);
  std::printf("Pareto front (max bandwidth, min noise peak): %zu points\n", front.size());
  std::vector<size_t> by_noise = front;
  std::sort(by_noise.begin(), by_noise.end(), [&](size_t a, size_t b) {
    return lines[a]["n_to_dhat_peak_db"].get<double>() < lines[b]["n_to_dhat_peak_db"].get<double>();
  });
  for (size_t i : by_noise)
    std::printf("  n -> d_hat peak %7.2f dB   d -> d_hat -3 dB %.3f Hz\n", lines[i]["n_to_dhat_peak_db"].get<double>(),
                lines[i]["d_to_dhat_3db_hz"].get<double>());
  std::printf("wrote %s/sweep.jsonl%s\n", out_dir.c_str(), ok > 0 ? ", pareto.svg" : "");
  return kExitOk;
}

int RunCheck(const std::string& result_path, const std::string& baseline, const std::string& write_baseline) {
  using namespace hinfdob;
  const nlohmann::json result = io::ParseJsonFile(result_path);
  if (!write_baseline.empty()) {
    const nlohmann::json b = io::WriteBaselineJson(result);
    io::ParseBaseline(b, write_baseline);  // what we write must read back
    const std::string tmp = write_baseline + ".tmp";
    {
      std::ofstream f(tmp);
      f << b.dump(2) << "\n";
      if (!f) throw std::runtime_error("cannot write " + write_baseline);
    }
    std::filesystem::rename(tmp, write_baseline);
    std::printf("wrote %s (%zu metrics)\n", write_baseline.c_str(), b["metrics"].size());
    if (baseline.empty()) return kExitOk;
  }
  const nlohmann::json bdoc = io::ParseJsonFile(baseline);
  std::vector<io::Bound> bounds;
  try {
    bounds = io::ParseBaseline(bdoc, baseline);
  } catch (const io::InputError& e) {
    throw io::InputError(baseline + ": " + e.what());
  }
  const auto rows = io::CheckResult(result, bounds);
  std::cout << io::FormatCheckTable(rows);
  for (const auto& r : rows)
    if (!r.ok) return kExitUnsolved;
  return kExitOk;
}

int RunExportSdpa(const std::string& spec_path, const std::string& out_file) {
  using namespace hinfdob;
  const io::Spec spec = io::ParseSpecFile(spec_path);
  const auto gp = synth::BuildGeneralizedPlant(spec.Models());
  int gi = -1;
  std::string why;
  const std::string formulation = synth::ChooseFormulation(gp, spec.synthesis, &why);
  if (formulation.empty()) {
    std::fprintf(stderr, "error: %s: synthesis.formulation \"%s\" does not apply: %s\n", spec_path.c_str(),
                 spec.synthesis.formulation.c_str(), why.c_str());
    return kExitUnsolved;
  }
  const lmi::SdpProblem p = synth::GammaSdp(gp, formulation, &gi);
  const std::string comment =
      "hinfdob " HINFDOB_VERSION ": gamma-minimizing LMI of spec '" + spec.name + "' (sha256 " + spec.sha256 +
      ", formulation " + formulation + ")\nminimize c'x = gamma = x_" + std::to_string(gi + 1) +
      " (1-based, SDPA numbering); the other variables are " +
      (formulation == "estimator" ? "P, W = P L, M of the estimation plant (states of G, Wn, Wd)"
       : formulation == "observer" ? "P, W = P L, M"
                                   : "X, Y, A_hat, B_hat, C_hat, D_hat");
  const std::string tmp = out_file + ".tmp";
  lmi::WriteSdpaFile(p, tmp, comment);
  std::filesystem::rename(tmp, out_file);
  std::printf("wrote %s (m = %d, block sizes", out_file.c_str(), p.num_vars());
  for (int b : p.block_sizes) std::printf(" %d", b);
  std::printf("; gamma is x_%d)\n", gi + 1);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hinfdob " HINFDOB_VERSION ": H-infinity disturbance observers for flight controllers"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(HINFDOB_VERSION));

  std::string spec_path;
  bool as_json = false;
  CLI::App* plant = app.add_subcommand("plant", "Build and check the DOB generalized plant of a spec");
  plant->add_option("SPEC", spec_path, "spec file (JSON)")->required();
  plant->add_flag("--json", as_json, "print a JSON report");

  std::string sdp_path;
  bool sdp_json = false;
  CLI::App* sdp = app.add_subcommand("sdp", "Solve an SDP in SDPA sparse format (min c'x, sum x_i F_i - F_0 PSD)");
  sdp->add_option("FILE", sdp_path, "problem file (.dat-s)")->required();
  sdp->add_flag("--json", sdp_json, "print a JSON report");

  std::string synth_spec, synth_out;
  bool synth_json = false, synth_trace = false;
  CLI::App* synth = app.add_subcommand("synth", "Synthesize the H-inf DOB of a spec: result.json (and header) into DIR");
  synth->add_option("SPEC", synth_spec, "spec file (JSON)")->required();
  synth->add_option("--out", synth_out, "output folder")->required();
  synth->add_flag("--json", synth_json, "print result.json to stdout");
  synth->add_flag("--trace-sdp", synth_trace, "one line per barrier stage of each SDP solve on stderr");

  std::string ex_spec, ex_out;
  CLI::App* exsdpa = app.add_subcommand("export-sdpa", "Write the gamma-minimizing LMI of a spec in SDPA sparse format");
  exsdpa->add_option("SPEC", ex_spec, "spec file (JSON)")->required();
  exsdpa->add_option("--out", ex_out, "output file (.dat-s)")->required();

  std::string bode_result, bode_out;
  bool bode_json = false;
  CLI::App* bode = app.add_subcommand("bode", "Bode data (CSV), plots (SVG) and margins of a synthesized DOB");
  bode->add_option("RESULT", bode_result, "result.json written by synth")->required();
  bode->add_option("--out", bode_out, "output folder")->required();
  bode->add_flag("--json", bode_json, "print the analysis (margins, bandwidths) as JSON");

  std::string check_result, check_base, check_write;
  CLI::App* check = app.add_subcommand(
      "check", "Check a result.json against a baseline of metric bounds: exit 1 when any bound fails");
  check->add_option("RESULT", check_result, "result.json written by synth")->required();
  auto* base_opt = check->add_option("--baseline", check_base, "baseline file (JSON): metrics and bounds");
  auto* write_opt =
      check->add_option("--write-baseline", check_write, "write a baseline from RESULT with default tolerances");
  (void)base_opt;
  (void)write_opt;

  std::string sim_spec, sim_result, sim_out;
  bool sim_json = false;
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Hover-in-wind simulation: baseline vs conventional DOB [18] vs H-inf DOB (paper Tables I-II)");
  simulate->add_option("SPEC", sim_spec, "spec file (JSON); its \"simulation\" object sets the experiment")->required();
  simulate->add_option("--result", sim_result, "result.json of synth (default: synthesize now)");
  simulate->add_option("--out", sim_out, "output folder")->required();
  simulate->add_flag("--json", sim_json, "print simulation.json to stdout");

  std::string sw_spec, sw_grid, sw_out, sw_shard;
  int sw_threads = 0;
  CLI::App* sweep = app.add_subcommand("sweep", "Synthesize over a grid of spec values in parallel: sweep.jsonl, pareto.svg");
  sweep->add_option("SPEC", sw_spec, "base spec file (JSON)")->required();
  sweep->add_option("--grid", sw_grid, "grid file (JSON): spec paths and their values")->required();
  sweep->add_option("--out", sw_out, "output folder")->required();
  sweep->add_option("--threads", sw_threads, "worker processes (default: all cores)")->check(CLI::Range(0, 1024));
  sweep->add_option("--shard", sw_shard, "K/N: run only the points with index % N == K - 1");

  try {
    app.parse(argc, argv);
    if (*check && check_base.empty() && check_write.empty()) {
      std::cerr << "hinfdob check: needs --baseline BASE.json or --write-baseline BASE.json\n";
      return kExitBadInput;
    }
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*plant) return RunPlant(spec_path, as_json);
    if (*sdp) return RunSdp(sdp_path, sdp_json);
    if (*synth) {
      // HINFDOB_SDP_TRACE=1 is the flag's environment form (for synth inside scripts)
      const char* env = std::getenv("HINFDOB_SDP_TRACE");
      return RunSynth(synth_spec, synth_out, synth_json, synth_trace || (env && std::string(env) == "1"));
    }
    if (*exsdpa) return RunExportSdpa(ex_spec, ex_out);
    if (*bode) return RunBode(bode_result, bode_out, bode_json);
    if (*check) return RunCheck(check_result, check_base, check_write);
    if (*simulate) return RunSimulate(sim_spec, sim_result, sim_out, sim_json);
    if (*sweep) return RunSweep(sw_spec, sw_grid, sw_out, sw_threads, sw_shard);
  } catch (const hinfdob::io::InputError& e) {
    std::cerr << "hinfdob: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "hinfdob: error: " << e.what() << "\n";
    return kExitUnsolved;
  }
  return kExitBadInput;
}
