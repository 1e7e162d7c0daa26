// hinfdob robust (issue 18): the table's figures against the margins synth
// reports (an independent crossing search), the exit status over the family,
// and bad uncertainty files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_util.h"

namespace {

using hinfdob::testing::CmdResult;
using hinfdob::testing::Exec;
using hinfdob::testing::Slurp;
using nlohmann::json;

const std::string kExample = std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json";

std::string ExampleResult() {
  static const std::string dir = [] {
    const std::string d = hinfdob::testing::Scratch("robust_synth");
    EXPECT_EQ(Exec("synth " + kExample + " --out " + d).status, 0);
    return d;
  }();
  return dir + "/result.json";
}

std::string OutDir(const std::string& name) {
  return hinfdob::testing::Scratch("robust_" + name);
}

TEST(RobustCli, DefaultFamilyAgreesWithTheMarginsAndListsWhatFails) {
  const std::string out = OutDir("default");
  const CmdResult r = Exec("robust " + ExampleResult() + " --out " + out);
  // Lightly damped modes near crossover destabilize every controller, the
  // baseline too: reported, but the H-inf DOB loses nothing the baseline flies on.
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("unstable in the family: baseline (velocity loop)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict: the H-inf DOB is stable on every member"), std::string::npos) << r.out;
  const json j = json::parse(Slurp(out + "/robust.json"));
  const json res = json::parse(Slurp(ExampleResult()));
  const double ts = res["spec"]["sample_time"];
  // The velocity loop's binding gain limit is the gain margin (an upper limit
  // for GM > 0, a lower one for GM < 0); its delay margin in samples is the
  // continuous delay margin's whole samples.
  for (const auto& [name, key] : {std::pair{"baseline", "baseline"}, {"hinf", "dob"}}) {
    const json& v = j[name]["velocity"];
    const json& m = res["margins"][key];
    const double gm = m["gain_margin_db"], limit = std::pow(10.0, gm / 20.0);
    const double got = gm > 0 ? v["gain_range_high"].get<double>() : v["gain_range_low"].get<double>();
    EXPECT_NEAR(got, limit, 1e-4 * limit) << name;
    EXPECT_EQ(v["delay_margin_samples"].get<int>(), static_cast<int>(std::floor(m["delay_margin_s"].get<double>() / ts)))
        << name;
    EXPECT_EQ(v["flexible_modes"].size(), 72u);
    const double frac = v["flexible_modes_stable_fraction"];
    EXPECT_GT(frac, 0.0);
    EXPECT_LT(frac, 1.0);
  }
  // The paper's finding in the map: the conventional DOB tuned to the H-inf
  // DOB's disk margin tolerates fewer modes than the H-inf DOB; tuned as the
  // paper tuned it (tau raised), it tolerates what the baseline does.
  EXPECT_LT(j["conventional_disk_margin"]["velocity"]["flexible_modes_stable_fraction"].get<double>(),
            j["hinf"]["velocity"]["flexible_modes_stable_fraction"].get<double>());
  EXPECT_GE(j["conventional_paper"]["hover"]["flexible_modes_stable_fraction"].get<double>(),
            j["baseline"]["hover"]["flexible_modes_stable_fraction"].get<double>());
  EXPECT_GT(j["conventional_tuning"]["paper"]["tau_s"].get<double>(),
            j["conventional_tuning"]["disk_margin"]["tau_s"].get<double>());
  // Hover in wind over the family: every controller has a worst plant, and the
  // H-inf DOB's worst error is below the paper-tuned conventional DOB's.
  const json& hf = j["hover_family"];
  EXPECT_EQ(hf["monte_carlo_samples"].get<int>(), 100);
  for (const char* c : {"baseline", "conventional_paper", "conventional_disk_margin", "hinf"}) {
    EXPECT_EQ(hf[c]["members"].get<int>(), hf["corners"].get<int>() + 100) << c;
    EXPECT_TRUE(hf[c]["worst_plant"]["constant"]["mean_abs_error"].is_number()) << c;
  }
  EXPECT_LT(hf["hinf"]["worst_plant"]["constant"]["mean_abs_error"].get<double>(),
            hf["conventional_paper"]["worst_plant"]["constant"]["mean_abs_error"].get<double>());
  for (const char* c : {"baseline", "conventional_paper", "conventional_disk_margin", "hinf"})
    for (const char* l : {"velocity", "hover"})
      EXPECT_TRUE(std::filesystem::exists(out + "/modes_" + c + "_" + l + ".svg")) << c << " " << l;
}

TEST(RobustCli, ASmallFamilyIsStableForAllAndExitsZero) {
  const std::string u = hinfdob::testing::ScratchRoot() + "/robust_small.json";
  std::ofstream(u) << R"({"gain_scale": [0.9, 1.1], "extra_delay_samples": 1, "flexible_modes": [],
                          "multiplicative": {"tf": {"num": [0.1], "den": [1]}}})";
  const std::string out = OutDir("small");
  const CmdResult r = Exec("robust " + ExampleResult() + " --uncertainty " + u + " --out " + out + " --json");
  EXPECT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["family_stable"].get<bool>());
  for (const char* c : {"baseline", "conventional_paper", "conventional_disk_margin", "hinf"}) {
    const double mm = j[c]["velocity"]["multiplicative_margin"];
    EXPECT_GT(mm, 1.0) << c;  // |W_m T| <= 0.1 |T|: margin 10 / ||T||
  }
}

// The Monte-Carlo is seeded: the same seed writes the same robust.json, another
// seed other members (and so other figures).
TEST(RobustCli, MonteCarloIsReproducibleAndSeeded) {
  const std::string u1 = hinfdob::testing::ScratchRoot() + "/robust_mc1.json";
  const std::string u2 = hinfdob::testing::ScratchRoot() + "/robust_mc2.json";
  std::ofstream(u1) << R"({"flexible_modes": [], "monte_carlo": {"samples": 30, "seed": 7}})";
  std::ofstream(u2) << R"({"flexible_modes": [], "monte_carlo": {"samples": 30, "seed": 8}})";
  const std::string a = OutDir("mca"), b = OutDir("mcb"), c = OutDir("mcc");
  Exec("robust " + ExampleResult() + " --uncertainty " + u1 + " --out " + a);
  Exec("robust " + ExampleResult() + " --uncertainty " + u1 + " --out " + b);
  Exec("robust " + ExampleResult() + " --uncertainty " + u2 + " --out " + c);
  const std::string ja = Slurp(a + "/robust.json"), jb = Slurp(b + "/robust.json"), jc = Slurp(c + "/robust.json");
  ASSERT_FALSE(ja.empty());
  EXPECT_EQ(ja, jb);
  const json x = json::parse(ja), y = json::parse(jc);
  EXPECT_EQ(x["hover_family"]["monte_carlo_samples"].get<int>(), 30);
  EXPECT_NE(x["hover_family"]["hinf"]["monte_carlo"]["median_mean_abs_error"],
            y["hover_family"]["hinf"]["monte_carlo"]["median_mean_abs_error"]);
}

TEST(RobustCli, BadUncertaintyNamesItsPath) {
  const std::string u = hinfdob::testing::ScratchRoot() + "/robust_bad.json";
  for (const auto& [text, fragment] :
       {std::pair{R"({"gain_scale": [2, 3]})", "gain_scale: needs 0 < low <= 1 <= high"},
        {R"({"flexible_modes": [{"freq_hz": 100, "damping": 0.1}]})", "flexible_modes[0]: freq_hz must be in (0, Nyquist"},
        {R"({"flexible_modes": {"freq_hz": [1, 10, 5], "damping": [0.01, 0.1, 0]}})", "damping[2]: count must be in"},
        {R"({"multiplicative": {"tf": {"num": [1], "den": [1, -1.5]}}})", "multiplicative.tf: weights must be stable"},
        {R"({"monte_carlo": {"samples": -1}})", "monte_carlo.samples: must be in [0, 10000]"},
        {R"({"monte_carlo": {"seed": 1.5}})", "monte_carlo.seed: must be a non-negative integer"},
        {R"({"extra_delay": 3})", "unknown key 'extra_delay'"}}) {
    std::ofstream(u) << text;
    const CmdResult r = Exec("robust " + ExampleResult() + " --uncertainty " + u + " --out " + OutDir("bad"));
    EXPECT_EQ(r.status, 2) << text << ": " << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  }
}

// The hover runs' cost is refused before any work: 10000 members of stages of
// ten minutes' settling are above the budget (exit 2, the key named, nothing written).
TEST(RobustCli, TooManySimulatedSamplesAreRefused) {
  json spec = json::parse(Slurp(kExample));
  spec["simulation"] = {{"settle_s", 600}};
  spec["uncertainty"]["monte_carlo"] = {{"samples", 10000}};
  const std::string sf = hinfdob::testing::ScratchRoot() + "/robust_long.json";
  std::ofstream(sf) << spec.dump();
  const std::string res = OutDir("long_synth");
  ASSERT_EQ(Exec("synth " + sf + " --out " + res).status, 0);
  const std::string out = OutDir("long");
  const CmdResult r = Exec("robust " + res + "/result.json --out " + out);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find("uncertainty.monte_carlo.samples"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
