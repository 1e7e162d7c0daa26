// End-to-end: synth's plots and margins, `bode`, and `check` (issue 6).
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_util.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using hinfdob::testing::CmdResult;
using hinfdob::testing::Exec;
using hinfdob::testing::Slurp;

std::string Dir(const std::string& name) {
  return hinfdob::testing::Scratch(name);
}


const std::string kExample = std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json";
const char* kStems[] = {"dob", "gn_inv", "d_to_dhat", "n_to_dhat", "loop_gain", "sensitivity"};

TEST(AnalysisCli, SynthWritesPlotsMarginsAndBodeReproducesThem) {
  const std::string out = Dir("an_synth");
  ASSERT_EQ(Exec("synth " + kExample + " --out " + out).status, 0);
  const json j = json::parse(Slurp(out + "/result.json"));
  // the issue's independently computed baseline values
  const json& b = j.at("margins").at("baseline");
  EXPECT_NEAR(b.at("phase_margin_deg").get<double>(), 76.68, 0.005);
  EXPECT_NEAR(b.at("phase_margin_w_rad_s").get<double>(), 1.888, 0.0005);
  EXPECT_NEAR(b.at("gain_margin_db").get<double>(), 30.77, 0.005);
  EXPECT_NEAR(b.at("disk_margin").at("alpha").get<double>(), 1.578, 0.0005);
  EXPECT_TRUE(j.at("margins").at("dob").at("closed_loop_stable").get<bool>());
  const double bw = j.at("bandwidth").at("d_to_dhat_3db_hz").get<double>();
  EXPECT_NEAR(bw, 1.007, 0.01);  // as the README states; the crossing is checked in dob_analysis_test
  for (const char* s : kStems) {
    const std::string csv = Slurp(out + "/plots/" + s + ".csv");
    EXPECT_EQ(csv.rfind("freq_hz,", 0), 0u) << s;
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 601) << s;  // header + 600 points
    const std::string svg = Slurp(out + "/plots/" + s + ".svg");
    EXPECT_NE(svg.find("<svg"), std::string::npos) << s;
    EXPECT_GT(svg.size(), 5000u) << s;
  }
  // bode on the result gives the same analysis and the same data files
  const std::string bdir = Dir("an_bode");
  const CmdResult r = Exec("bode " + out + "/result.json --out " + bdir);
  ASSERT_EQ(r.status, 0) << r.err;
  const json a = json::parse(Slurp(bdir + "/analysis.json"));
  EXPECT_EQ(a.at("baseline"), j.at("margins").at("baseline"));
  EXPECT_EQ(a.at("bandwidth"), j.at("bandwidth"));
  for (const char* s : kStems) EXPECT_EQ(Slurp(bdir + "/" + s + ".csv"), Slurp(out + "/plots/" + s + ".csv")) << s;
  // a result without its spec is bad input: exit 2, nothing written
  json broken = j;
  broken.erase("spec");
  const std::string bad = hinfdob::testing::ScratchRoot() + "/an_broken.json";
  std::ofstream(bad) << broken.dump();
  const std::string bdir2 = Dir("an_bode2");
  const CmdResult r2 = Exec("bode " + bad + " --out " + bdir2);
  EXPECT_EQ(r2.status, 2);
  EXPECT_NE(r2.err.find("spec"), std::string::npos) << r2.err;
  EXPECT_FALSE(fs::exists(bdir2));
}

TEST(AnalysisCli, CheckPassesFailsAndRejectsBadBaselines) {
  const std::string out = Dir("an_ref");
  ASSERT_EQ(Exec("synth " + kExample + " --out " + out).status, 0);
  const std::string result = out + "/result.json";
  const std::string base = hinfdob::testing::ScratchRoot() + "/an_base.json";
  ASSERT_EQ(Exec("check " + result + " --write-baseline " + base).status, 0);
  const json bj = json::parse(Slurp(base));
  EXPECT_GE(bj.at("metrics").size(), 8u);
  CmdResult r = Exec("check " + result + " --baseline " + base);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("FAIL"), std::string::npos) << r.out;

  // A DOB that genuinely regresses: ten times the noise weight buys noise
  // rejection with disturbance bandwidth, which the baseline forbids.
  json spec = json::parse(Slurp(kExample));
  for (auto& c : spec["weights"]["noise"]["tf"]["num"]) c = c.get<double>() * 10.0;
  const std::string heavy = hinfdob::testing::ScratchRoot() + "/an_heavy.json";
  std::ofstream(heavy) << spec.dump();
  const std::string out2 = Dir("an_heavy");
  ASSERT_EQ(Exec("synth " + heavy + " --out " + out2).status, 0);
  r = Exec("check " + out2 + "/result.json --baseline " + base);
  EXPECT_EQ(r.status, 1) << r.out;
  size_t pos = r.out.find("bandwidth.d_to_dhat_3db_hz");
  ASSERT_NE(pos, std::string::npos) << r.out;
  EXPECT_NE(r.out.substr(pos, r.out.find('\n', pos) - pos).find("FAIL"), std::string::npos) << r.out;

  // hand-written bounds: reference +- tolerance, and a bound that fails
  const std::string hand = hinfdob::testing::ScratchRoot() + "/an_hand.json";
  std::ofstream(hand) << json({{"metrics", {{"gamma", {{"reference", 0.9528}, {"rel_tol", 1e-3}}},
                                            {"margins.baseline.phase_margin_deg", {{"min", 76.0}, {"max", 77.0}}}}}})
                             .dump();
  EXPECT_EQ(Exec("check " + result + " --baseline " + hand).status, 0);
  std::ofstream(hand) << json({{"metrics", {{"gamma", {{"max", 0.5}}}}}}).dump();
  r = Exec("check " + result + " --baseline " + hand);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("FAIL"), std::string::npos);

  // malformed baselines: exit 2 with the JSON path
  const std::pair<json, std::string> bad[] = {
      {json({{"metrics", {{"gama", {{"max", 1}}}}}}), "metrics.gama"},
      {json({{"metrics", {{"gamma", {{"mx", 1}}}}}}), "metrics.gamma"},
      {json({{"metrics", {{"gamma", {{"max", "one"}}}}}}), "metrics.gamma.max"},
      {json({{"metrics", {{"gamma", {{"reference", 1}}}}}}), "metrics.gamma"},
      {json({{"metrics", {{"gamma", {{"min", 2}, {"max", 1}}}}}}), "metrics.gamma"},
      {json({{"metrics", json::object()}}), "metrics"},
      {json({{"metric", json::object()}}), "metric"},
  };
  for (const auto& [doc, path] : bad) {
    std::ofstream(hand) << doc.dump();
    r = Exec("check " + result + " --baseline " + hand);
    EXPECT_EQ(r.status, 2) << doc.dump();
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_EQ(Exec("check " + result).status, 2);  // neither --baseline nor --write-baseline
}

TEST(AnalysisCli, SimulateWritesTablesJsonCsvAndPlots) {
  const std::string out = Dir("an_simsynth");
  ASSERT_EQ(Exec("synth " + kExample + " --out " + out).status, 0);
  const std::string sim = Dir("an_sim");
  const CmdResult r = Exec("simulate " + kExample + " --result " + out + "/result.json --out " + sim);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Constant wind"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Periodic wind"), std::string::npos) << r.out;
  const json j = json::parse(Slurp(sim + "/simulation.json"));
  for (const char* sc : {"constant", "periodic"})
    for (const char* c : {"baseline", "conventional", "hinf"})
      for (const char* k : {"mean_abs_error", "max_neg_error", "max_pos_error"})
        EXPECT_TRUE(j.at("scenarios").at(sc).at(c).at(k).is_number()) << sc << " " << c << " " << k;
  const std::string csv = Slurp(sim + "/constant.csv");
  EXPECT_EQ(csv.rfind("t_s,d,n,x_baseline", 0), 0u);
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 1000);
  for (const char* f : {"position_error.svg", "d_hat.svg"}) EXPECT_NE(Slurp(sim + "/" + f).find("<svg"), std::string::npos);
  // deterministic: the same run gives the same numbers
  const std::string sim2 = Dir("an_sim2");
  ASSERT_EQ(Exec("simulate " + kExample + " --result " + out + "/result.json --out " + sim2).status, 0);
  EXPECT_EQ(Slurp(sim + "/simulation.json"), Slurp(sim2 + "/simulation.json"));
  EXPECT_EQ(Slurp(sim + "/periodic.csv"), Slurp(sim2 + "/periodic.csv"));
  // a result synthesized for another plant is refused: exit 2, nothing written
  json spec = json::parse(Slurp(kExample));
  spec["plant"]["factors"]["gain"] = 0.006;
  const std::string other = hinfdob::testing::ScratchRoot() + "/an_other.json";
  std::ofstream(other) << spec.dump();
  const std::string sim3 = Dir("an_sim3");
  const CmdResult r3 = Exec("simulate " + other + " --result " + out + "/result.json --out " + sim3);
  EXPECT_EQ(r3.status, 2);
  EXPECT_NE(r3.err.find("spec.plant"), std::string::npos) << r3.err;
  EXPECT_FALSE(fs::exists(sim3));
}

// A DOB that lost robustness: a tenth of the noise weight buys bandwidth with
// delay margin and gain range on the plant family, which the default baseline
// forbids (robust.hinf.*, the velocity loop on the spec's "uncertainty").
TEST(AnalysisCli, CheckFailsADobThatLostRobustness) {
  const std::string out = Dir("an_rref");
  ASSERT_EQ(Exec("synth " + kExample + " --out " + out).status, 0);
  const json res = json::parse(Slurp(out + "/result.json"));
  const json& rb = res.at("robust").at("hinf");
  EXPECT_TRUE(rb.at("nominal_stable").get<bool>());
  EXPECT_GT(rb.at("multiplicative_margin").get<double>(), 1.0);  // the example's W_m
  const std::string base = hinfdob::testing::ScratchRoot() + "/an_rbase.json";
  ASSERT_EQ(Exec("check " + out + "/result.json --write-baseline " + base).status, 0);
  const json bj = json::parse(Slurp(base));
  for (const char* k : {"gain_range_low", "gain_range_high", "delay_margin_samples", "multiplicative_margin",
                        "flexible_modes_stable_fraction"})
    EXPECT_TRUE(bj.at("metrics").contains(std::string("robust.hinf.") + k)) << k;
  json spec = json::parse(Slurp(kExample));
  for (auto& c : spec["weights"]["noise"]["tf"]["num"]) c = c.get<double>() * 0.1;
  const std::string light = hinfdob::testing::ScratchRoot() + "/an_light.json";
  std::ofstream(light) << spec.dump();
  const std::string out2 = Dir("an_light");
  ASSERT_EQ(Exec("synth " + light + " --out " + out2).status, 0);
  const CmdResult r = Exec("check " + out2 + "/result.json --baseline " + base);
  EXPECT_EQ(r.status, 1) << r.out;
  for (const char* k : {"robust.hinf.delay_margin_samples", "robust.hinf.gain_range_high"}) {
    const size_t pos = r.out.find(k);
    ASSERT_NE(pos, std::string::npos) << r.out;
    EXPECT_NE(r.out.substr(pos, r.out.find('\n', pos) - pos).find("FAIL"), std::string::npos) << r.out;
  }
}

// simulate on a true plant (--plant FILE or simulation.true_plant): the DOBs
// designed for the spec's plant, run and reported on the other one; the two
// ways give the same simulation.json; a bad plant file names its path, exit 2,
// nothing written.
TEST(AnalysisCli, SimulateOnATruePlant) {
  const std::string out = Dir("an_tpsynth");
  ASSERT_EQ(Exec("synth " + kExample + " --out " + out).status, 0);
  json spec = json::parse(Slurp(kExample));
  json plant = spec["plant"];
  plant["factors"]["gain"] = 0.0055547 * 1.6;  // 60 % more gain than designed for
  const std::string pf = hinfdob::testing::ScratchRoot() + "/an_tp.json";
  std::ofstream(pf) << plant.dump();
  const std::string sim = Dir("an_tpsim"), nominal = Dir("an_tpnom");
  const CmdResult r = Exec("simulate " + kExample + " --result " + out + "/result.json --plant " + pf + " --out " + sim);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("TRUE PLANT"), std::string::npos) << r.out;
  ASSERT_EQ(Exec("simulate " + kExample + " --result " + out + "/result.json --out " + nominal).status, 0);
  const json a = json::parse(Slurp(sim + "/simulation.json")), n = json::parse(Slurp(nominal + "/simulation.json"));
  EXPECT_TRUE(a.at("true_plant").get<bool>());
  EXPECT_FALSE(n.at("true_plant").get<bool>());
  EXPECT_EQ(a.at("conventional_dob").at("tau_s"), n.at("conventional_dob").at("tau_s"));  // tuned for the design plant
  EXPECT_NE(a.at("scenarios").at("constant").at("hinf").at("mean_abs_error"),
            n.at("scenarios").at("constant").at("hinf").at("mean_abs_error"));
  spec["simulation"]["true_plant"] = plant;
  const std::string sf = hinfdob::testing::ScratchRoot() + "/an_tpspec.json";
  std::ofstream(sf) << spec.dump();
  const std::string sim2 = Dir("an_tpsim2");
  ASSERT_EQ(Exec("simulate " + sf + " --result " + out + "/result.json --out " + sim2).status, 0);
  EXPECT_EQ(Slurp(sim + "/simulation.json"), Slurp(sim2 + "/simulation.json"));
  std::ofstream(pf) << R"({"tf": {"num": [1, 0.5], "den": [1, -0.5]}})";
  const std::string sim3 = Dir("an_tpsim3");
  const CmdResult bad = Exec("simulate " + kExample + " --result " + out + "/result.json --plant " + pf + " --out " + sim3);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find(pf + ": tf"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(sim3));
}

}  // namespace
