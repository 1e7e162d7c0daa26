// hinfdob: H-infinity disturbance-observer design for flight controllers. The
// command line: one subcommand per io/cli/<command>.cpp, wired here.
#include <cstdlib>
#include <iostream>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "io/cli/commands.h"
#include "io/format/json_path.h"

int main(int argc, char** argv) {
  using namespace hinfdob::cli;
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
  bool sdp_trace = false;
  sdp->add_flag("--trace-sdp", sdp_trace, "one line per iteration or barrier stage on stderr");

  std::string synth_spec, synth_out;
  bool synth_json = false, synth_trace = false, synth_strict = false;
  CLI::App* synth = app.add_subcommand("synth", "Synthesize the H-inf DOB of a spec: result.json (and header) into DIR");
  synth->add_option("SPEC", synth_spec, "spec file (JSON)")->required();
  synth->add_option("--out", synth_out, "output folder")->required();
  synth->add_flag("--json", synth_json, "print result.json to stdout");
  synth->add_flag("--trace-sdp", synth_trace, "one line per barrier stage of each SDP solve on stderr");
  synth->add_flag("--strict", synth_strict, "exit 1, writing nothing, when the design raises any warning (for CI)");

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

  std::string sim_spec, sim_result, sim_out, sim_plant;
  bool sim_json = false;
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Hover-in-wind simulation: baseline vs conventional DOB [18] vs H-inf DOB (paper Tables I-II)");
  simulate->add_option("SPEC", sim_spec, "spec file (JSON); its \"simulation\" object sets the experiment")->required();
  simulate->add_option("--result", sim_result, "result.json of synth (default: synthesize now)");
  simulate->add_option("--plant", sim_plant,
                       "true plant (JSON model: tf, zpk, factors or ss) to run the DOBs on instead of the spec's "
                       "(overrides simulation.true_plant)");
  simulate->add_option("--out", sim_out, "output folder")->required();
  simulate->add_flag("--json", sim_json, "print simulation.json to stdout");

  std::string rb_result, rb_unc, rb_out;
  bool rb_json = false;
  CLI::App* robust = app.add_subcommand(
      "robust", "Baseline, conventional DOB [18] and H-inf DOB on a plant family: gain range, delay, modes");
  robust->add_option("RESULT", rb_result, "result.json written by synth")->required();
  robust->add_option("--uncertainty", rb_unc, "plant family (JSON; default: the spec's \"uncertainty\" or the defaults)");
  robust->add_option("--out", rb_out, "output folder")->required();
  robust->add_flag("--json", rb_json, "print robust.json to stdout");

  std::string sw_spec, sw_grid, sw_out, sw_shard;
  int sw_threads = 0;
  CLI::App* sweep = app.add_subcommand("sweep", "Synthesize over a grid of spec values in parallel: sweep.jsonl, pareto.svg");
  sweep->add_option("SPEC", sw_spec, "base spec file (JSON)")->required();
  sweep->add_option("--grid", sw_grid, "grid file (JSON): spec paths and their values")->required();
  sweep->add_option("--out", sw_out, "output folder")->required();
  sweep->add_option("--threads", sw_threads, "worker processes (default: all cores)")->check(CLI::Range(0, 1024));
  sweep->add_option("--shard", sw_shard, "K/N: run only the points with index % N == K - 1");

  std::vector<std::string> rp_dirs;
  std::string rp_out, rp_title;
  CLI::App* report = app.add_subcommand(
      "report", "Merge the report.html of synth, simulate, robust and sweep folders into one page");
  report->add_option("DIR", rp_dirs, "output folders (or their report.html)")->required();
  report->add_option("--out", rp_out, "the page to write (FILE.html)")->required();
  report->add_option("--title", rp_title, "the page's title (default: the designs' names)");

  std::string id_log;
  bool id_list = false, id_json = false;
  IdentifyArgs id;
  CLI::App* identify = app.add_subcommand(
      "identify", "The plant from a flight log (PX4 ULog .ulg or CSV): frequency response, fit, W_m; or --list");
  identify->add_option("LOG", id_log, "flight log: .ulg (PX4 ULog) or .csv")->required();
  identify->add_flag("--list", id_list, "list the topics (name, multi id), fields and data-point counts");
  identify->add_option("--input", id.input, "the plant's input: topic.field[i] (ULog) or a column (CSV)");
  identify->add_option("--output", id.output, "the plant's output (the measured velocity)");
  identify->add_option("--excitation", id.excitation, "the injected excitation (a chirp): the estimate's instrument");
  identify->add_option("--sample-time", id.sample_time, "Ts of the design, seconds");
  identify->add_option("--structure", id.structure,
                       "the model: integrators=I,lags=L,zeros=M,pairs=P,delay|nodelay (default integrator,lags=1,delay)");
  identify->add_option("--spec", id.spec_path, "a spec: DIR/identified_spec.json gets the identified plant and W_m");
  identify->add_option("--out", id.out_dir, "output folder");
  identify->add_flag("--json", id_json, "print the list, or identified.json, as JSON");

  try {
    app.parse(argc, argv);
    if (*identify && !id_list && (id.input.empty() || id.output.empty() || id.out_dir.empty() || !(id.sample_time > 0))) {
      std::cerr << "hinfdob identify: needs --list, or --input, --output, --sample-time and --out\n";
      return kExitBadInput;
    }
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
    if (*sdp) return RunSdp(sdp_path, sdp_json, sdp_trace);
    if (*synth) {
      // HINFDOB_SDP_TRACE=1 is the flag's environment form (for synth inside scripts)
      const char* env = std::getenv("HINFDOB_SDP_TRACE");
      return RunSynth(synth_spec, synth_out, synth_json, synth_trace || (env && std::string(env) == "1"), synth_strict);
    }
    if (*exsdpa) return RunExportSdpa(ex_spec, ex_out);
    if (*bode) return RunBode(bode_result, bode_out, bode_json);
    if (*check) return RunCheck(check_result, check_base, check_write);
    if (*simulate) return RunSimulate(sim_spec, sim_result, sim_plant, sim_out, sim_json);
    if (*robust) return RunRobust(rb_result, rb_unc, rb_out, rb_json);
    if (*sweep) return RunSweep(sw_spec, sw_grid, sw_out, sw_threads, sw_shard);
    if (*report) return RunReport(rp_dirs, rp_out, rp_title);
    if (*identify && id_list) return RunIdentifyList(id_log, id_json);
    if (*identify) {
      id.log_path = id_log;
      id.as_json = id_json;
      return RunIdentify(id);
    }
  } catch (const hinfdob::io::InputError& e) {
    std::cerr << "hinfdob: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const nlohmann::json::exception& e) {
    // Every JSON the commands read is input; an access the checks did not
    // foresee is still bad input, reported in one line without nlohmann's tag.
    std::string what = e.what();
    const auto p = what.find("] ");
    std::cerr << "hinfdob: " << hinfdob::io::OneLine("invalid input: " + (p == std::string::npos ? what : what.substr(p + 2)))
              << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "hinfdob: error: out of memory (docs/spec.md, \"Limits\", gives the sizes that fit in 2 GiB)\n";
    return kExitUnsolved;
  } catch (const std::exception& e) {
    std::cerr << "hinfdob: error: " << hinfdob::io::OneLine(e.what()) << "\n";
    return kExitUnsolved;
  }
  return kExitBadInput;
}

