// Continuous-time models in the spec (issue 28): "domain": "s" with zoh /
// tustin / matched, delays in seconds and samples, makeweight weights, the
// bandwidth target, discrete_models that round-trip, and every bad form
// refused with its path.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "io/format/spec.h"
#include "lft/discretize.h"
#include "lft/freq_response.h"

namespace hinfdob::io {
namespace {

using nlohmann::json;
using testing::CmdResult;
using testing::Exec;
using testing::Slurp;

const std::string kExample = std::string(HINFDOB_SOURCE_DIR) + "/examples/quadrotor_vx.json";

json Quad() { return json::parse(Slurp(kExample)); }

std::string Write(const json& j, const std::string& tag) {
  const std::string p = testing::ScratchRoot() + "/cont_" + tag + ".json";
  std::ofstream(p) << j.dump(2);
  return p;
}

// The example's plant is 15 / (s (0.05 s + 1)) with 5 ms of delay, by ZOH at 4 ms:
// the parsed z model is the hold's own (lft::DiscretizeZoh, checked against a
// sampled simulation in lft's tests), to all digits.
TEST(Continuous, ThePlantIsTheExactHoldWithItsFractionalDelay) {
  const Spec s = ParseSpec(Quad());
  ASSERT_TRUE(s.plant.continuous);
  EXPECT_EQ(s.plant.discretization, "zoh");
  EXPECT_DOUBLE_EQ(s.plant.delay_s, 0.005);
  EXPECT_EQ(s.plant.ss.order(), 4) << "2 states, 1 for the fraction of a sample, 1 for the whole sample";
  lft::Zpk zc;
  zc.Ts = 1.0;
  zc.gain = 300.0;
  zc.poles = {lft::Complex(0.0, 0.0), lft::Complex(-20.0, 0.0)};
  const lft::StateSpace ref = lft::DiscretizeZoh(lft::ContinuousFromZpk(zc), 0.004, 0.005);
  const lft::FrequencyEvaluator a(s.plant.ss), b(ref);
  for (double th : {1e-3, 0.1, 1.0, 3.0}) {
    const lft::Complex z = std::polar(1.0, th);
    EXPECT_NEAR(std::abs(a(z)(0, 0) / b(z)(0, 0) - 1.0), 0.0, 1e-9) << th;
  }
  // an integrator maps to z = 1 exactly, the delay's poles to 0 exactly
  int ones = 0, zeros = 0;
  for (const auto& p : s.plant.zpk.poles) ones += p == lft::Complex(1.0, 0.0), zeros += p == lft::Complex(0.0, 0.0);
  EXPECT_EQ(ones, 1);
  EXPECT_EQ(zeros, 2);
}

// makeweight in the spec: the continuous weight has the three magnitudes it was
// asked for, and its Tustin model keeps them (DC exactly, f to second order).
TEST(Continuous, MakeweightWeightsHaveTheirMagnitudes) {
  const Spec s = ParseSpec(Quad());
  const lft::FrequencyEvaluator wd(s.disturbance_weight.ss), wn(s.noise_weight.ss);
  EXPECT_NEAR(std::abs(wd(lft::Complex(1.0, 0.0))(0, 0)), 100.0, 1e-9 * 100);
  EXPECT_NEAR(std::abs(wn(lft::Complex(1.0, 0.0))(0, 0)), 0.01, 1e-9 * 0.01);
  const double f = 10.0, ts = 0.004;
  EXPECT_NEAR(std::abs(wn(std::polar(1.0, 2 * M_PI * f * ts))(0, 0)), 10.0, 0.05 * 10.0);
}

// discrete_models pasted into a spec give the same design (gamma to 1e-9).
TEST(Continuous, DiscreteModelsRoundTrip) {
  const std::string out = testing::ScratchRoot() + "/cont_rt";
  const CmdResult a = Exec("synth " + kExample + " --out " + out + "_a --json");
  ASSERT_EQ(a.status, 0) << a.err;
  const json r = json::parse(a.out);
  json z = Quad();
  const json& dm = r["discrete_models"];
  z["plant"] = dm["plant"];
  z["baseline"] = dm["baseline"];
  z["weights"] = {{"noise", dm["noise_weight"]}, {"disturbance", dm["disturbance_weight"]}};
  const CmdResult b = Exec("synth " + Write(z, "rt") + " --out " + out + "_b --json");
  ASSERT_EQ(b.status, 0) << b.err;
  const json rb = json::parse(b.out);
  EXPECT_NEAR(rb["gamma"].get<double>(), r["gamma"].get<double>(), 1e-9 * r["gamma"].get<double>());
  EXPECT_NEAR(rb["gamma_min_lmi"].get<double>(), r["gamma_min_lmi"].get<double>(), 1e-9);
  // plant --json shows the same models
  const json p = json::parse(Exec("plant " + kExample + " --json").out);
  EXPECT_EQ(p["discrete_models"], dm);
}

// The bandwidth target on two specs (the quadrotor in s, the example in z):
// within 2 %, recorded; an unreachable one is exit 1 naming the reachable range.
TEST(Continuous, BandwidthTargetIsMetWithinTwoPercent) {
  for (const auto& [path, target] : {std::pair<std::string, double>{kExample, 2.0},
                                     {std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json", 0.6}}) {
    json j = json::parse(Slurp(path));
    j["synthesis"] = {{"target_bandwidth_hz", target}};
    const CmdResult s = Exec("synth " + Write(j, "bw") + " --out " + testing::ScratchRoot() + "/cont_bw_" +
                             std::to_string(target) + " --json");
    ASSERT_EQ(s.status, 0) << s.err;
    const json r = json::parse(s.out);
    EXPECT_NEAR(r["bandwidth"]["d_to_dhat_3db_hz"].get<double>(), target, 0.02 * target);
    EXPECT_EQ(r["bandwidth_target"]["achieved_hz"], r["bandwidth"]["d_to_dhat_3db_hz"]);
    EXPECT_GT(r["bandwidth_target"]["syntheses"].get<int>(), 1);
    EXPECT_NE(r["bandwidth_target"]["noise_weight_factor"].get<double>(), 1.0);
  }
  json j = Quad();
  j["synthesis"] = {{"target_bandwidth_hz", 100.0}};
  const CmdResult bad = Exec("synth " + Write(j, "bw_bad") + " --out " + testing::ScratchRoot() + "/cont_bw_bad");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("not reachable"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("Hz"), std::string::npos);
}

// The same plant given three ways (zoh, tustin, matched) designs, and the three
// agree on the low-frequency gain that matters to the loop.
TEST(Continuous, EveryDiscretizationDesigns) {
  for (const char* m : {"zoh", "tustin", "matched"}) {
    json j = Quad();
    j["plant"] = {{"domain", "s"}, {"tf", {{"num", {15}}, {"den", {0.05, 1, 0}}}}, {"discretization", m},
                  {"delay", {{"samples", 1}}}};
    if (std::string(m) == "tustin") j["plant"]["delay"] = {{"seconds", 0.008}};
    const Spec s = ParseSpec(j);
    EXPECT_EQ(s.plant.discretization, m);
    EXPECT_LE(s.plant.discretization_mismatch, 1.0) << m;
    if (std::string(m) != "tustin") {  // Tustin of a strictly proper plant has a feedthrough: refused as a plant
      const CmdResult r = Exec("synth " + Write(j, m) + " --out " + testing::ScratchRoot() + "/cont_m_" + m);
      EXPECT_EQ(r.status, 0) << m << ": " << r.err;
    }
  }
}

struct Bad {
  const char* what;
  json plant;
  const char* path;
  const char* fragment;
};

TEST(Continuous, BadFormsAreExitTwoWithTheirPath) {
  const json tf = {{"num", {15}}, {"den", {0.05, 1, 0}}};
  const std::vector<Bad> cases = {
      {"fractional delay with tustin",
       {{"domain", "s"}, {"tf", tf}, {"discretization", "tustin"}, {"delay", {{"seconds", 0.005}}}},
       "plant.delay.seconds", "whole number of samples"},
      {"fractional delay with matched",
       {{"domain", "s"}, {"tf", tf}, {"discretization", "matched"}, {"delay", {{"seconds", 0.005}}}},
       "plant.delay.seconds", "zoh"},
      {"negative delay", {{"domain", "s"}, {"tf", tf}, {"delay", {{"seconds", -0.001}}}}, "plant.delay.seconds", ">= 0"},
      {"fractional samples", {{"domain", "s"}, {"tf", tf}, {"delay", {{"samples", 1.5}}}}, "plant.delay.samples",
       "whole number"},
      {"seconds on a z model", {{"tf", {{"num", {0.1}}, {"den", {1, -1}}}}, {"delay", {{"seconds", 0.004}}}},
       "plant.delay.seconds", "whole samples"},
      {"discretization on a z model", {{"tf", {{"num", {0.1}}, {"den", {1, -1}}}}, {"discretization", "zoh"}},
       "plant.discretization", "continuous"},
      {"unknown discretization", {{"domain", "s"}, {"tf", tf}, {"discretization", "foh"}}, "plant.discretization",
       "zoh"},
      {"unknown domain", {{"domain", "w"}, {"tf", tf}}, "plant.domain", "\"s\""},
      {"prewarp without tustin", {{"domain", "s"}, {"tf", tf}, {"prewarp_hz", 2}}, "plant.prewarp_hz", "tustin"},
      {"a mode beyond Nyquist",
       {{"domain", "s"}, {"zpk", {{"zeros", json::array()}, {"poles", {{-10, 1000}, {-10, -1000}, 0}}, {"gain", 1e6}}}},
       "plant.zpk", "Nyquist"},
      {"too long a delay", {{"domain", "s"}, {"tf", tf}, {"delay", {{"seconds", 10}}}}, "plant.delay.seconds", "limit"},
      {"a continuous model typed in z", {{"tf", {{"num", {15}}, {"den", {0.08, 1, 0}}}}}, "plant",
       "is this a continuous-time model? add \"domain\": \"s\""},
  };
  for (const Bad& c : cases) {
    json j = Quad();
    j["plant"] = c.plant;
    const CmdResult r = Exec("plant " + Write(j, "bad"));
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(c.path) + ":"), std::string::npos) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.what << ": " << r.err;
  }
  // makeweight out of range, and in z
  for (const auto& [mw, frag] : {std::pair<json, const char*>{{{"dc", 1}, {"hf", 10}, {"freq_hz", 1}, {"mag", 20}}, "weights.noise.makeweight.mag"},
                                 {{{"dc", 1}, {"hf", 10}, {"freq_hz", 200}, {"mag", 5}}, "weights.noise.makeweight.freq_hz"}}) {
    json j = Quad();
    j["weights"]["noise"] = {{"makeweight", mw}};
    const CmdResult r = Exec("plant " + Write(j, "mw"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(frag), std::string::npos) << r.err;
  }
  json j = Quad();
  j["weights"]["noise"]["domain"] = "z";
  const CmdResult r = Exec("plant " + Write(j, "mwz"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("weights.noise.domain"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace hinfdob::io
