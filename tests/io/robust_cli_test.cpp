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
    const std::string d = ::testing::TempDir() + "/robust_synth_" + std::to_string(::getpid());
    std::filesystem::remove_all(d);
    EXPECT_EQ(Exec("synth " + kExample + " --out " + d).status, 0);
    return d;
  }();
  return dir + "/result.json";
}

std::string OutDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/robust_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(d);
  return d;
}

TEST(RobustCli, DefaultFamilyAgreesWithTheMarginsAndListsWhatFails) {
  const std::string out = OutDir("default");
  const CmdResult r = Exec("robust " + ExampleResult() + " --out " + out);
  EXPECT_EQ(r.status, 1) << r.err;  // lightly damped modes near crossover destabilize every controller
  EXPECT_NE(r.out.find("unstable in the family: hinf (velocity loop)"), std::string::npos) << r.out;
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
  // The paper's finding in the map: the conventional DOB tolerates fewer modes than the H-inf DOB.
  EXPECT_LT(j["conventional"]["velocity"]["flexible_modes_stable_fraction"].get<double>(),
            j["hinf"]["velocity"]["flexible_modes_stable_fraction"].get<double>());
  for (const char* c : {"baseline", "conventional", "hinf"})
    for (const char* l : {"velocity", "hover"})
      EXPECT_TRUE(std::filesystem::exists(out + "/modes_" + c + "_" + l + ".svg")) << c << " " << l;
}

TEST(RobustCli, ASmallFamilyIsStableForAllAndExitsZero) {
  const std::string u = ::testing::TempDir() + "/robust_small_" + std::to_string(::getpid()) + ".json";
  std::ofstream(u) << R"({"gain_scale": [0.9, 1.1], "extra_delay_samples": 1, "flexible_modes": [],
                          "multiplicative": {"tf": {"num": [0.1], "den": [1]}}})";
  const std::string out = OutDir("small");
  const CmdResult r = Exec("robust " + ExampleResult() + " --uncertainty " + u + " --out " + out + " --json");
  EXPECT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["family_stable"].get<bool>());
  for (const char* c : {"baseline", "conventional", "hinf"}) {
    const double mm = j[c]["velocity"]["multiplicative_margin"];
    EXPECT_GT(mm, 1.0) << c;  // |W_m T| <= 0.1 |T|: margin 10 / ||T||
  }
}

TEST(RobustCli, BadUncertaintyNamesItsPath) {
  const std::string u = ::testing::TempDir() + "/robust_bad_" + std::to_string(::getpid()) + ".json";
  for (const auto& [text, fragment] :
       {std::pair{R"({"gain_scale": [2, 3]})", "gain_scale: needs 0 < low <= 1 <= high"},
        {R"({"flexible_modes": [{"freq_hz": 100, "damping": 0.1}]})", "flexible_modes[0]: freq_hz must be in (0, Nyquist"},
        {R"({"flexible_modes": {"freq_hz": [1, 10, 5], "damping": [0.01, 0.1, 0]}})", "damping[2]: count must be in"},
        {R"({"multiplicative": {"tf": {"num": [1], "den": [1, -1.5]}}})", "multiplicative.tf: weights must be stable"},
        {R"({"extra_delay": 3})", "unknown key 'extra_delay'"}}) {
    std::ofstream(u) << text;
    const CmdResult r = Exec("robust " + ExampleResult() + " --uncertainty " + u + " --out " + OutDir("bad"));
    EXPECT_EQ(r.status, 2) << text << ": " << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  }
}

}  // namespace
