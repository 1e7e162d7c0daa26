// hinfdob robust: the baseline, the conventional DOB [18] and the H-inf DOB on
// a family of plants, on the velocity loop and on the hover loop.
#include "io/cli/commands.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "io/format/json_path.h"
#include "io/format/staged_dir.h"
#include "io/report/plot.h"
#include "synth/robustness.h"
#include "synth/simulation.h"

namespace hinfdob::cli {

namespace {
using nlohmann::json;

struct Row {
  std::string controller, loop;
  synth::LoopRobustness r;
};

json RowJson(const Row& row) {
  const synth::LoopRobustness& r = row.r;
  json modes = json::array();
  for (const auto& p : r.modes)
    modes.push_back({{"freq_hz", p.mode.freq_hz}, {"damping", p.mode.damping}, {"stable", p.stable},
                     {"spectral_radius", p.spectral_radius}});
  return {{"nominal_stable", r.nominal_stable},
          {"gain_range_low", io::FiniteOrNull(r.gain_range.low)},
          {"gain_range_high", io::FiniteOrNull(r.gain_range.high)},
          {"delay_margin_samples", r.delay_margin_samples},
          {"delay_margin_s", r.delay_margin_s},
          {"multiplicative_margin", r.multiplicative_margin ? json(*r.multiplicative_margin) : json(nullptr)},
          {"multiplicative_w", r.multiplicative_margin ? json(r.multiplicative_w) : json(nullptr)},
          {"flexible_modes_stable_fraction", r.modes_stable_fraction},
          {"family_stable", r.family_stable},
          {"violations", r.violations},
          {"flexible_modes", modes}};
}

void WriteModeMap(const Row& row, const std::string& path) {
  io::Series st{"stable", {}, {}, 2, false, true}, un{"unstable", {}, {}, 1, false, true};
  for (const auto& p : row.r.modes) {
    io::Series& s = p.stable ? st : un;
    s.x.push_back(p.mode.freq_hz);
    s.y.push_back(std::log10(p.mode.damping));
  }
  io::Panel panel{"log10 damping", {}, true, 0, 0, {}, false};
  if (!st.x.empty()) panel.series.push_back(st);
  if (!un.x.empty()) panel.series.push_back(un);
  io::Figure f{"Flexible mode in series with G: " + row.controller + ", " + row.loop + " loop", "mode frequency (Hz)",
               true, {panel}, 900, 0};
  io::WriteSvg(f, path);
}

std::string Cell(double v, const char* fmt) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}
}  // namespace

int RunRobust(const std::string& result_path, const std::string& uncertainty_path, const std::string& out_dir,
              bool as_json) {
  using namespace hinfdob;
  const LoadedResult l = LoadResult(result_path);
  synth::Uncertainty u = l.spec.uncertainty;
  if (!uncertainty_path.empty()) {
    try {
      u = io::ParseUncertainty(io::ParseJsonFile(uncertainty_path), "", l.spec.sample_time);
    } catch (const io::InputError& e) {
      throw io::InputError(uncertainty_path + ": " + e.what());
    }
  }
  io::StagedDir out(out_dir, {result_path, uncertainty_path});
  const synth::DobModels m = l.spec.Models();
  const synth::SimulationOptions& so = l.spec.simulation;
  // The conventional DOB as simulate tunes it (to the H-inf DOB's hover disk margin).
  const lft::StateSpace Ch = synth::HoverController(m, so.position_gain);
  const double alpha = synth::RequiredDiskAlpha(so, lft::Margins(synth::DobLoopGain(m.plant, Ch, l.dob)));
  const synth::ConventionalDob conv = synth::DesignConventionalDob(m, so, alpha);
  if (!conv.ok) {
    std::cerr << "hinfdob: conventional DOB of [18]: " << conv.message << "\n";
    return kExitUnsolved;
  }
  std::vector<Row> rows;
  for (const auto& [loop, C] : {std::pair<std::string, lft::StateSpace>{"velocity", m.baseline}, {"hover", Ch}}) {
    rows.push_back({"baseline", loop, synth::AnalyzeLoopRobustness(m.plant, C, nullptr, u)});
    rows.push_back({"conventional", loop, synth::AnalyzeLoopRobustness(m.plant, C, &conv.dob, u)});
    rows.push_back({"hinf", loop, synth::AnalyzeLoopRobustness(m.plant, C, &l.dob, u)});
  }
  json j = {{"hinfdob_robust", 1},
            {"result", result_path},
            {"uncertainty",
             {{"gain_scale", {u.gain_low, u.gain_high}},
              {"extra_delay_samples", u.extra_delay_samples},
              {"flexible_modes", u.modes.size()},
              {"multiplicative", u.multiplicative.has_value()}}},
            {"conventional", {{"tuning", "disk_margin"}, {"tau_s", conv.tau}, {"disk_alpha", alpha}}}};
  std::vector<std::string> failing;
  for (const Row& r : rows) {
    j[r.controller][r.loop] = RowJson(r);
    const std::string svg = "modes_" + r.controller + "_" + r.loop + ".svg";
    if (!r.r.modes.empty()) WriteModeMap(r, out.File(svg).string());
    if (!r.r.family_stable) failing.push_back(r.controller + " (" + r.loop + " loop): " + [&] {
      std::string s;
      for (const auto& v : r.r.violations) s += (s.empty() ? "" : "; ") + v;
      return s;
    }());
  }
  j["family_stable"] = failing.empty();
  out.WriteText("robust.json", j.dump(2) + "\n");
  out.Commit();
  if (as_json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("robustness of '%s' on the plant family: gain %.3g-%.3g, up to %d samples of delay, %zu flexible "
                "modes%s\n",
                l.spec.name.c_str(), u.gain_low, u.gain_high, u.extra_delay_samples, u.modes.size(),
                u.multiplicative ? ", a multiplicative weight" : "");
    std::printf("conventional DOB [18]: tau %.4g s (tuned to the H-inf DOB's hover disk margin %.3f)\n\n", conv.tau,
                alpha);
    std::printf("%-13s %-8s  %-21s  %-14s  %-9s  %-12s  %s\n", "controller", "loop", "stable gain range",
                "delay margin", "mult.", "modes stable", "family");
    for (const Row& r : rows) {
      const auto& x = r.r;
      const std::string range = x.nominal_stable ? "(" + Cell(x.gain_range.low, "%.3g") + ", " +
                                                       Cell(x.gain_range.high, "%.3g") + ")"
                                                 : "unstable";
      char dm[32];
      std::snprintf(dm, sizeof dm, "%d (%.3f s)", x.delay_margin_samples, x.delay_margin_s);
      std::printf("%-13s %-8s  %-21s  %-14s  %-9s  %-12s  %s\n", r.controller.c_str(), r.loop.c_str(), range.c_str(),
                  dm, x.multiplicative_margin ? Cell(*x.multiplicative_margin, "%.3g").c_str() : "-",
                  Cell(100.0 * x.modes_stable_fraction, "%.0f %%").c_str(), x.family_stable ? "stable" : "UNSTABLE");
    }
    for (const auto& f : failing) std::printf("  unstable in the family: %s\n", f.c_str());
    std::printf("wrote %s/robust.json and the flexible-mode maps (modes_<controller>_<loop>.svg)\n", out_dir.c_str());
  }
  return failing.empty() ? kExitOk : kExitUnsolved;
}

}  // namespace hinfdob::cli
