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
#include "io/report/report_sections.h"
#include "io/report/report.h"
#include "io/report/simulation_report.h"
#include "synth/family_hover.h"
#include "synth/robustness.h"
#include "synth/simulation.h"

namespace hinfdob::cli {

namespace {
using nlohmann::json;

struct Row {
  std::string controller, loop;
  synth::LoopRobustness r;
};

io::Figure ModeMap(const Row& row, const std::string& spec_name) {
  io::Series st{"stable", {}, {}, 2, false, true}, un{"unstable", {}, {}, 1, false, true};
  st.symbol = io::Symbol::kCircle;
  un.symbol = io::Symbol::kCross;
  for (const auto& p : row.r.modes) {
    io::Series& s = p.stable ? st : un;
    s.x.push_back(p.mode.freq_hz);
    s.y.push_back(p.mode.damping);
  }
  io::Panel panel{"mode damping ratio", {}};
  panel.log_y = true;
  if (!st.x.empty()) panel.series.push_back(st);
  if (!un.x.empty()) panel.series.push_back(un);
  io::Figure f{"Flexible mode in series with G, " + spec_name + ": " + row.controller + ", " + row.loop + " loop",
               "mode frequency (Hz)", true, {panel}, 900, 0};
  f.id = "modes_" + row.controller + "_" + row.loop;
  return f;
}

std::string Cell(double v, const char* fmt) {
  if (std::isnan(v)) return "-";
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}
json MemberJson(const synth::FamilyMember& f) {
  return {{"description", f.Describe()},
          {"gain", f.gain},
          {"delay_samples", f.delay},
          {"mode", f.has_mode ? json{{"freq_hz", f.mode.freq_hz}, {"damping", f.mode.damping}} : json(nullptr)}};
}

// The work of one controller's hover runs over the family, in state-samples:
// per member, 2 stages x stage samples x the loop's order with the member's
// delay, plus the stability check's eigenvalues, (order)^3 x kEigenPerCube.
// 4e9 is ~1 minute per controller on one core (1.6e-8 s per state-sample; the
// eigenvalues of a 1000-state loop take ~1 s, 6e7 state-samples), well above
// the default family's 6e7 on the example.
constexpr double kMaxRobustWork = 4e9;
constexpr double kEigenPerCube = 0.06;

// A controller of the comparison: the baseline (dob nullptr), a conventional DOB, the H-inf DOB.
struct Controller {
  std::string name;
  const lft::StateSpace* dob = nullptr;
};
}  // namespace

int RunRobust(const std::string& result_path, const std::string& uncertainty_path, const std::string& out_dir,
              bool as_json) {
  using namespace hinfdob;
  const LoadedResult l = LoadResult(result_path);
  synth::Uncertainty u = l.spec.uncertainty;
  if (!uncertainty_path.empty()) {
    const json doc = io::ParseJsonFile(uncertainty_path);  // its errors name the file
    try {
      u = io::ParseUncertainty(doc, "", l.spec.sample_time, l.spec.mode_low_hz);
    } catch (const io::InputError& e) {
      throw io::InputError(uncertainty_path + ": " + e.what());
    }
  }
  // The members of the hover runs: the family's corners, then the Monte-Carlo
  // members. Their cost is refused before any work when beyond the budget.
  std::vector<synth::FamilyMember> members = synth::FamilyCorners(u);
  const size_t corners = members.size();
  for (const synth::FamilyMember& f : synth::MonteCarloMembers(u)) members.push_back(f);
  const double stage_samples = l.spec.simulation.StageSamples(l.spec.sample_time);
  {
    // the largest loop: plant, baseline, the H-inf DOB, the position integrator (and a mode's 2 states)
    const double n0 = static_cast<double>(l.spec.plant.ss.order() + l.spec.baseline.ss.order() + l.dob.order() + 3);
    double work = 0.0, work_undelayed = 0.0;
    for (const synth::FamilyMember& f : members) {
      const double n = n0 + f.delay;
      work += 2.0 * stage_samples * n + kEigenPerCube * n * n * n;
      work_undelayed += 2.0 * stage_samples * n0 + kEigenPerCube * n0 * n0 * n0;
    }
    // the key that drives the cost: the delays when they more than double it, else the member count
    const std::string key = work > 2.0 * work_undelayed ? "extra_delay_samples" : "monte_carlo.samples";
    if (work > kMaxRobustWork)
      throw io::InputError((uncertainty_path.empty() ? result_path : uncertainty_path) + ": uncertainty." + key + ": " +
                           std::to_string(members.size()) + " members (extra delay up to " +
                           std::to_string(u.extra_delay_samples) + " samples) of 2 stages of " +
                           std::to_string(static_cast<long long>(stage_samples)) + " samples cost " +
                           Cell(work, "%.3g") + " state-samples per controller, above the limit " + Cell(kMaxRobustWork, "%.3g") +
                           " (fewer members, less delay or shorter stages)");
  }
  io::StagedDir out(out_dir, {result_path, uncertainty_path});
  const synth::DobModels m = l.spec.Models();
  synth::SimulationOptions so = l.spec.simulation;
  std::string wind_source;
  so.wind_amplitude = synth::ResolveWindAmplitude(m, l.spec.simulation, &wind_source);
  const lft::StateSpace Ch = synth::HoverController(m, so.position_gain);
  // The conventional DOB under both tuning rules, each for the design plant.
  std::vector<synth::ConventionalDob> conv;
  for (synth::ConventionalTuning rule : {synth::ConventionalTuning::kPaper, synth::ConventionalTuning::kDiskMargin}) {
    synth::SimulationOptions o = so;
    o.conventional_tuning = rule;
    conv.push_back(synth::DesignConventionalDob(m, o, synth::RequiredConventional(m, o, l.dob, u)));
  }
  std::vector<Controller> ctl{{"baseline", nullptr}};
  std::vector<std::string> failing;
  json j = {{"hinfdob_robust", 1},
            {"result", result_path},
            {"uncertainty",
             {{"gain_scale", {u.gain_low, u.gain_high}},
              {"extra_delay_samples", u.extra_delay_samples},
              {"flexible_modes", u.modes.size()},
              {"multiplicative", u.multiplicative.has_value()},
              {"monte_carlo", {{"samples", u.monte_carlo_samples}, {"seed", u.monte_carlo_seed}}}}}};
  for (const synth::ConventionalDob& c : conv) {
    const std::string rule = synth::ToString(c.rule);
    j["conventional_tuning"][rule] = {{"ok", c.ok},
                                      {"tau_s", c.ok ? json(c.tau) : json(nullptr)},
                                      {"tau_family_s", c.tau_family > 0 ? json(c.tau_family) : json(nullptr)},
                                      {"tau_quiet_s", c.tau_quiet > 0 ? json(c.tau_quiet) : json(nullptr)},
                                      {"noise_to_u_e_gain", c.ok ? json(c.noise_gain) : json(nullptr)},
                                      {"message", c.message}};
    if (c.ok)
      ctl.push_back({"conventional_" + rule, &c.dob});
    else
      failing.push_back("conventional DOB [18] tuned '" + rule + "': " + c.message);
  }
  ctl.push_back({"hinf", &l.dob});

  std::vector<Row> rows;
  std::vector<io::Figure> maps;
  for (const auto& [loop, C] : {std::pair<std::string, lft::StateSpace>{"velocity", m.baseline}, {"hover", Ch}})
    for (const Controller& c : ctl) rows.push_back({c.name, loop, synth::AnalyzeLoopRobustness(m.plant, C, c.dob, u)});
  for (const Row& r : rows) {
    j[r.controller][r.loop] = io::LoopRobustnessJson(r.r, /*with_modes=*/true);
    if (!r.r.modes.empty()) {
      maps.push_back(ModeMap(r, l.spec.name));
      io::WriteSvg(maps.back(), out.File(maps.back().id + ".svg").string());
    }
    if (!r.r.family_stable) failing.push_back(r.controller + " (" + r.loop + " loop): " + [&] {
      std::string s;
      for (const auto& v : r.r.violations) s += (s.empty() ? "" : "; ") + v;
      return s;
    }());
  }

  // Hover in wind over the family.
  std::vector<const lft::StateSpace*> dobs;
  for (const Controller& c : ctl) dobs.push_back(c.dob);
  const auto runs = synth::HoverOnFamily(m, dobs, members, so);
  struct HoverRow {
    synth::HoverSummary mc, all;
  };
  std::vector<HoverRow> hover;
  j["hover_family"] = {{"corners", corners},
                       {"monte_carlo_samples", members.size() - corners},
                       {"wind_amplitude", so.wind_amplitude},
                       {"wind_source", wind_source}};
  for (size_t c = 0; c < ctl.size(); ++c) {
    const std::vector<synth::MemberHover>& all = runs[c];
    const std::vector<synth::MemberHover> mc(all.begin() + static_cast<long>(corners), all.end());
    HoverRow h{synth::Summarize(mc), synth::Summarize(all)};
    json unstable = json::array();
    for (const auto& x : all)
      if (!x.stable && unstable.size() < 20) unstable.push_back(x.member.Describe());
    json worst = nullptr;
    if (h.all.worst >= 0) {
      const synth::MemberHover& w = all[static_cast<size_t>(h.all.worst)];
      worst = MemberJson(w.member);
      worst["constant"] = io::StageJson(w.constant);
      worst["periodic"] = io::StageJson(w.periodic);
    }
    j["hover_family"][ctl[c].name] = {
        {"monte_carlo",
         {{"unstable", h.mc.unstable},
          {"median_mean_abs_error", io::FiniteOrNull(h.mc.median_mean_error)},
          {"worst_mean_abs_error", io::FiniteOrNull(h.mc.worst_mean_error)}}},
        {"members", h.all.members},
        {"unstable", h.all.unstable},
        {"unstable_members_first_20", unstable},
        {"worst_plant", worst}};
    if (h.all.unstable > 0)
      failing.push_back(ctl[c].name + " (hover in wind): unstable on " + std::to_string(h.all.unstable) + " of " +
                        std::to_string(h.all.members) + " members, e.g. " + unstable.front().get<std::string>());
    hover.push_back(h);
  }
  // The verdict: what the H-inf DOB destabilizes that the baseline flies on
  // (members where the baseline is unstable too are in "failing", not here).
  std::vector<std::string> verdict;
  for (const std::string loop : {"velocity", "hover"}) {
    const Row *base = nullptr, *hinf = nullptr;
    for (const Row& r : rows) {
      if (r.loop != loop) continue;
      if (r.controller == "baseline") base = &r;
      if (r.controller == "hinf") hinf = &r;
    }
    for (const std::string& v : synth::NewInstabilities(hinf->r, base->r, u)) verdict.push_back(loop + " loop: " + v);
  }
  {
    const std::vector<synth::MemberHover>& b = runs.front();
    const std::vector<synth::MemberHover>& h = runs.back();
    int n = 0;
    std::string first;
    for (size_t i = 0; i < b.size(); ++i)
      if (b[i].stable && !h[i].stable && n++ == 0) first = b[i].member.Describe();
    if (n > 0)
      verdict.push_back("hover in wind: unstable on " + std::to_string(n) + " members where the baseline is stable, e.g. " +
                        first);
  }
  j["family_stable"] = failing.empty();
  j["failing"] = failing;
  j["hinf_new_instabilities"] = verdict;
  out.WriteText("robust.json", j.dump(2) + "\n");
  out.WriteText("report.html", io::ReportHtml(io::SingleReport(l.spec.name, io::RobustSection(j, l.spec.name, maps))));
  out.Commit();
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return verdict.empty() ? kExitOk : kExitUnsolved;
  }
  std::printf("robustness of '%s' on the plant family: gain %.3g-%.3g, up to %d samples of delay, %zu flexible "
              "modes%s\n",
              l.spec.name.c_str(), u.gain_low, u.gain_high, u.extra_delay_samples, u.modes.size(),
              u.multiplicative ? ", a multiplicative weight" : "");
  for (const synth::ConventionalDob& c : conv)
    std::printf("conventional DOB [18], tuning '%s': %s\n", synth::ToString(c.rule), c.message.c_str());
  std::printf("\n%-25s %-8s  %-21s  %-14s  %-9s  %-12s  %s\n", "controller", "loop", "stable gain range",
              "delay margin", "mult.", "modes stable", "family");
  for (const Row& r : rows) {
    const auto& x = r.r;
    const std::string range = x.nominal_stable ? "(" + Cell(x.gain_range.low, "%.3g") + ", " +
                                                     Cell(x.gain_range.high, "%.3g") + ")"
                                               : "unstable";
    char dm[32];
    std::snprintf(dm, sizeof dm, "%d (%.3f s)", x.delay_margin_samples, x.delay_margin_s);
    std::printf("%-25s %-8s  %-21s  %-14s  %-9s  %-12s  %s\n", r.controller.c_str(), r.loop.c_str(),
                range.c_str(), dm, x.multiplicative_margin ? Cell(*x.multiplicative_margin, "%.3g").c_str() : "-",
                Cell(100.0 * x.modes_stable_fraction, "%.0f %%").c_str(), x.family_stable ? "stable" : "UNSTABLE");
  }
  std::printf("\nhover in wind on the family (both DOBs designed for the design plant; mean |error| of the constant-wind"
              "\nstage in m; wind %s; Monte-Carlo: %d members, seed %llu; all: + %zu corners)\n",
              wind_source.c_str(), u.monte_carlo_samples, u.monte_carlo_seed, corners);
  std::printf("%-25s  %-22s  %-9s  %-9s  %s\n", "controller", "unstable (MC / all)", "median", "worst", "worst plant");
  for (size_t c = 0; c < ctl.size(); ++c) {
    const HoverRow& h = hover[c];
    const std::string unst = std::to_string(h.mc.unstable) + " / " + std::to_string(h.all.unstable) + " of " +
                             std::to_string(h.all.members);
    std::printf("%-25s  %-22s  %-9s  %-9s  %s\n", ctl[c].name.c_str(), unst.c_str(),
                Cell(h.mc.median_mean_error, "%.4f").c_str(), Cell(h.all.worst_mean_error, "%.4f").c_str(),
                h.all.worst >= 0 ? runs[c][static_cast<size_t>(h.all.worst)].member.Describe().c_str() : "-");
  }
  std::printf("\non each controller's worst plant     constant wind: mean |e|  max neg  max pos   periodic: mean |e|"
              "  u_e RMS no wind\n");
  for (size_t c = 0; c < ctl.size(); ++c) {
    if (hover[c].all.worst < 0) continue;
    const synth::MemberHover& w = runs[c][static_cast<size_t>(hover[c].all.worst)];
    std::printf("  %-34s %19s %8s %8s %20s %16s\n", ctl[c].name.c_str(), Cell(w.constant.mean_abs_error, "%.4f").c_str(),
                Cell(w.constant.max_neg_error, "%.4f").c_str(), Cell(w.constant.max_pos_error, "%.4f").c_str(),
                Cell(w.periodic.mean_abs_error, "%.4f").c_str(), Cell(w.constant.quiet_u_e_rms, "%.3g").c_str());
  }
  for (const auto& f : failing) std::printf("  unstable in the family: %s\n", f.c_str());
  if (verdict.empty())
    std::printf("verdict: the H-inf DOB is stable on every member of the family where the baseline is\n");
  for (const auto& v : verdict) std::printf("VERDICT: the H-inf DOB destabilizes what the baseline flies on: %s\n", v.c_str());
  std::printf("wrote %s/report.html, robust.json and the flexible-mode maps (modes_<controller>_<loop>.svg)\n",
              out_dir.c_str());
  return verdict.empty() ? kExitOk : kExitUnsolved;
}

}  // namespace hinfdob::cli
