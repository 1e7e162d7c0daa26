#include "io/format/spec.h"

#include <gtest/gtest.h>

#include <functional>

#include "lft/analysis.h"
#include "lft/freq_response.h"

namespace hinfdob::io {
namespace {

using nlohmann::json;

json Example() {
  return json::parse(R"({
    "name": "tailsitter_xc",
    "sample_time": 0.012,
    "plant": {"factors": {"gain": 0.0055547,
      "num": [[1, 3.184], [1, -0.5806], [1, 0.2115]],
      "den": [[1, -0.412], [1, -0.929], [1, -1], [1, 0.0307, 0.0495]]}},
    "baseline": {"pid": {"kp": 0.09, "ki": 0.02, "kd": 0.01}},
    "weights": {"noise": {"tf": {"num": [34.67, -34.65], "den": [1, 0.3068]}},
                "disturbance": {"tf": {"num": [0.02885, 0.00885], "den": [1, -0.9996]}}}
  })");
}

struct BadCase {
  std::string label;
  std::function<void(json&)> mutate;
  std::string path;      // the message must start with "<path>: "
  std::string fragment;  // and contain this
};

std::string ErrorOf(const json& doc) {
  try {
    ParseSpec(doc);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const json kZpkPlant = json::parse(R"({"zpk": {"zeros": [-3.184, 0.5806, -0.2115],
  "poles": [0.412, 0.929, 1, [-0.01535, 0.2219558], [-0.01535, -0.2219558]], "gain": 0.0055547}})");

std::vector<BadCase> Cases() {
  return {
      {"missing name", [](json& j) { j.erase("name"); }, "(root)", "missing required key 'name'"},
      {"unknown top key", [](json& j) { j["smaple_time"] = 1; }, "(root)", "did you mean 'sample_time'"},
      {"name wrong type", [](json& j) { j["name"] = 3; }, "name", "expected a string"},
      {"name with quote", [](json& j) { j["name"] = "a\"b"; }, "name", "C identifier"},
      {"name with comment end", [](json& j) { j["name"] = "x*/y"; }, "name", "C identifier"},
      {"name with newline", [](json& j) { j["name"] = "x\ny"; }, "name", "C identifier"},
      {"name starts with digit", [](json& j) { j["name"] = "9lives"; }, "name", "C identifier"},
      {"name too long", [](json& j) { j["name"] = std::string(65, 'a'); }, "name", "C identifier"},
      {"name keyword", [](json& j) { j["name"] = "static"; }, "name", "keyword"},
      {"name reserved", [](json& j) { j["name"] = "__x"; }, "name", "reserved"},
      {"sample time zero", [](json& j) { j["sample_time"] = 0; }, "sample_time", "[1e-06, 60] seconds"},
      {"sample time negative", [](json& j) { j["sample_time"] = -0.01; }, "sample_time", "[1e-06, 60] seconds"},
      {"sample time 1 ns", [](json& j) { j["sample_time"] = 1e-9; }, "sample_time", "[1e-06, 60] seconds"},
      {"sample time string", [](json& j) { j["sample_time"] = "0.012"; }, "sample_time", "expected a number"},
      {"sample time infinite", [](json& j) { j["sample_time"] = 1e308 * 10; }, "sample_time", "not finite"},
      {"plant no form", [](json& j) { j["plant"] = json::object(); }, "plant", "exactly one of"},
      {"plant two forms",
       [](json& j) { j["plant"]["tf"] = {{"num", {1}}, {"den", {1, -0.5}}}; }, "plant", "more than one"},
      {"plant unknown form", [](json& j) { j["plant"] = {{"zkp", 1}}; }, "plant", "did you mean 'zpk'"},
      {"factors leading zero", [](json& j) { j["plant"]["factors"]["num"][0] = {0, 1, 3.184}; },
       "plant.factors.num[0][0]", "leading coefficient is zero"},
      {"factors empty poly", [](json& j) { j["plant"]["factors"]["den"][1] = json::array(); },
       "plant.factors.den[1]", "empty polynomial"},
      {"factors all zero", [](json& j) { j["plant"]["factors"]["den"][1] = {0, 0}; }, "plant.factors.den[1]",
       "all-zero polynomial"},
      {"factors coefficient string", [](json& j) { j["plant"]["factors"]["den"][2][1] = "-1"; },
       "plant.factors.den[2][1]", "expected a number"},
      {"factors missing gain", [](json& j) { j["plant"]["factors"].erase("gain"); }, "plant.factors",
       "missing required key 'gain'"},
      {"factors zero gain", [](json& j) { j["plant"]["factors"]["gain"] = 0; }, "plant.factors.gain", "zero"},
      {"plant not strictly proper",
       [](json& j) { j["plant"] = {{"tf", {{"num", {1, 0.5}}, {"den", {1, -0.5}}}}}; }, "plant.tf",
       "strictly proper"},
      {"tf improper",
       [](json& j) { j["baseline"] = {{"tf", {{"num", {1, 0.5, 1}}, {"den", {1, -0.5}}}}}; }, "baseline.tf",
       "improper"},
      {"tf missing den", [](json& j) { j["weights"]["noise"]["tf"].erase("den"); }, "weights.noise.tf",
       "missing required key 'den'"},
      {"tf unknown key", [](json& j) { j["weights"]["noise"]["tf"]["dem"] = {1}; }, "weights.noise.tf",
       "did you mean 'den'"},
      {"zpk complex without conjugate",
       [](json& j) {
         j["plant"] = kZpkPlant;
         j["plant"]["zpk"]["poles"][4] = {-0.01535, 0.3};
       },
       "plant.zpk.poles[3]", "has no conjugate"},
      {"zpk bad root shape",
       [](json& j) {
         j["plant"] = kZpkPlant;
         j["plant"]["zpk"]["zeros"][1] = {1, 2, 3};
       },
       "plant.zpk.zeros[1]", "[re, im]"},
      {"zpk root is string",
       [](json& j) {
         j["plant"] = kZpkPlant;
         j["plant"]["zpk"]["zeros"][0] = "z";
       },
       "plant.zpk.zeros[0]", "expected a number or [re, im]"},
      {"zpk improper",
       [](json& j) {
         j["baseline"] = {{"zpk", {{"zeros", {0.1, 0.2}}, {"poles", {0.5}}, {"gain", 1}}}};
       },
       "baseline.zpk", "improper"},
      {"unstable noise weight",
       [](json& j) { j["weights"]["noise"]["tf"]["den"] = {1, -1.2}; }, "weights.noise.tf",
       "weights must be stable"},
      {"marginal disturbance weight",
       [](json& j) { j["weights"]["disturbance"]["tf"]["den"] = {1, -1}; }, "weights.disturbance.tf",
       "weights must be stable"},
      {"weights missing disturbance", [](json& j) { j["weights"].erase("disturbance"); }, "weights",
       "missing required key 'disturbance'"},
      {"weights not object", [](json& j) { j["weights"] = json::array(); }, "weights", "expected an object"},
      {"ss A not square",
       [](json& j) {
         j["plant"] = json::parse(R"({"ss": {"A": [[0.5, 0], [0.1]], "B": [[1], [0]], "C": [[1, 0]], "D": [[0]]}})");
       },
       "plant.ss.A[1]", "expected 2 entries"},
      {"ss B wrong rows",
       [](json& j) {
         j["plant"] = json::parse(R"({"ss": {"A": [[0.5, 0], [0.1, 0.2]], "B": [[1]], "C": [[1, 0]], "D": [[0]]}})");
       },
       "plant.ss.B", "expected 2 rows"},
      {"ss C wrong cols",
       [](json& j) {
         j["plant"] = json::parse(R"({"ss": {"A": [[0.5, 0], [0.1, 0.2]], "B": [[1], [1]], "C": [[1, 0, 1]], "D": [[0]]}})");
       },
       "plant.ss.C[0]", "expected 2 entries"},
      {"ss plant with feedthrough",
       [](json& j) {
         j["plant"] = json::parse(R"({"ss": {"A": [[0.5]], "B": [[1]], "C": [[1]], "D": [[0.1]]}})");
       },
       "plant.ss", "strictly proper"},
      {"pid unknown gain", [](json& j) { j["baseline"]["pid"]["kq"] = 1; }, "baseline.pid", "did you mean"},
      {"pid filter above nyquist", [](json& j) { j["baseline"]["pid"]["derivative_filter_hz"] = 50; },
       "baseline.pid.derivative_filter_hz", "Nyquist"},
      {"pid zero gains", [](json& j) { j["baseline"]["pid"] = json::object(); }, "baseline.pid", "all gains are zero"},
      {"pid on plant", [](json& j) { j["plant"] = {{"pid", {{"kp", 1}}}}; }, "plant", "unknown key 'pid'"},
      {"baseline loop unstable", [](json& j) { j["baseline"]["pid"]["kp"] = 50.0; }, "baseline",
       "baseline loop unstable: closed-loop pole"},
      {"ss D wrong shape",
       [](json& j) {
         j["plant"] = json::parse(R"({"ss": {"A": [[0.5]], "B": [[1]], "C": [[1]], "D": [[0, 0]]}})");
       },
       "plant.ss.D[0]", "expected 1 entries"},
      {"synthesis unknown option", [](json& j) { j["synthesis"] = {{"backof", 0.1}}; }, "synthesis",
       "did you mean 'backoff'"},
      {"synthesis backoff negative", [](json& j) { j["synthesis"] = {{"backoff", -0.1}}; }, "synthesis.backoff",
       "[0, 1]"},
      {"synthesis formulation unknown", [](json& j) { j["synthesis"] = {{"formulation", "riccati"}}; },
       "synthesis.formulation", "\"observer\""},
      {"synthesis lower-bound horizon too short", [](json& j) { j["synthesis"] = {{"lower_bound_max_horizon", 5}}; },
       "synthesis.lower_bound_max_horizon", "between 16 and 4096"},
      {"synthesis lower-bound horizon not an integer",
       [](json& j) { j["synthesis"] = {{"lower_bound_max_horizon", 1.5}}; }, "synthesis.lower_bound_max_horizon",
       "integer"},
      {"synthesis formulation not a string", [](json& j) { j["synthesis"] = {{"formulation", 1}}; },
       "synthesis.formulation", "string"},
      {"synthesis iterations float", [](json& j) { j["synthesis"] = {{"max_iterations", 1.5}}; },
       "synthesis.max_iterations", "integer"},
      {"export bad type", [](json& j) { j["export"] = {{"double_precision", "yes"}}; }, "export.double_precision",
       "true or false"},
      {"export samples range", [](json& j) { j["export"] = {{"self_test_samples", 0}}; },
       "export.self_test_samples", "[1, 4096]"},
      {"simulation unknown key", [](json& j) { j["simulation"] = {{"wind_amplitud", 0.1}}; }, "simulation",
       "did you mean 'wind_amplitude'"},
      {"simulation negative noise", [](json& j) { j["simulation"] = {{"noise_std", -0.1}}; }, "simulation.noise_std",
       "[0, 100]"},
      {"simulation seed float", [](json& j) { j["simulation"] = {{"seed", 1.5}}; }, "simulation.seed",
       "non-negative integer"},
      {"simulation cycles", [](json& j) { j["simulation"] = {{"periodic_cycles", 0}}; }, "simulation.periodic_cycles",
       "[1, 100]"},
      {"simulation huge wind", [](json& j) { j["simulation"] = {{"wind_amplitude", 1e300}}; },
       "simulation.wind_amplitude", "1e6"},
      {"simulation negative actuator limit", [](json& j) { j["simulation"] = {{"actuator_limit", -1}}; },
       "simulation.actuator_limit", "[1e-6, 1e6]"},
      {"simulation tuning unknown", [](json& j) { j["simulation"] = {{"conventional_tuning", "fast"}}; },
       "simulation.conventional_tuning", "\"paper\" or \"disk_margin\""},
      {"simulation true plant not strictly proper",
       [](json& j) { j["simulation"] = {{"true_plant", {{"tf", {{"num", {1, 0.5}}, {"den", {1, -0.5}}}}}}}; },
       "simulation.true_plant.tf", "strictly proper"},
      {"uncertainty monte carlo too many", [](json& j) { j["uncertainty"] = {{"monte_carlo", {{"samples", 1000000}}}}; },
       "uncertainty.monte_carlo.samples", "must be in [0, 10000]"},
      {"export input limit zero", [](json& j) { j["export"] = {{"input_limit", 0}}; }, "export.input_limit",
       "[1.2e-38, 1e30]"},
      {"export input limit object missing y_m", [](json& j) { j["export"] = {{"input_limit", {{"u", 2}}}}; },
       "export.input_limit", "y_m"},
      {"export input limit unknown key", [](json& j) { j["export"] = {{"input_limit", {{"u", 2}, {"y", 3}}}}; },
       "export.input_limit", "unknown key 'y'"},
      // Issue 20: the stated limits (checked before allocating) and finite products.
      {"polynomial degree above the limit",
       [](json& j) {
         std::vector<double> den(3001, 0.0);
         den[0] = 1;
         den[3000] = 0.5;
         j["plant"] = {{"tf", {{"num", {1e-3}}, {"den", den}}}};
       },
       "plant.tf.den", "degree 3000 is above the limit 64"},
      {"zpk roots above the limit",
       [](json& j) {
         j["plant"] = {{"zpk", {{"zeros", json::array()}, {"poles", std::vector<double>(65, 0.5)}, {"gain", 1}}}};
       },
       "plant.zpk.poles", "65 roots, above the limit 64"},
      {"factors total degree above the limit",
       [](json& j) {
         for (int k = 0; k < 70; ++k) j["plant"]["factors"]["den"].push_back({1, -0.1});
       },
       "plant.factors.den[63]", "total degree 65 is above the limit 64"},
      {"ss order above the limit",
       [](json& j) {
         j["plant"] = {{"ss", {{"A", json::array()}, {"B", json::array()}, {"C", {json::array()}}, {"D", {{0}}}}}};
         for (int k = 0; k < 65; ++k) j["plant"]["ss"]["A"].push_back(std::vector<double>(65, 0.0));
       },
       "plant.ss.A", "order 65 is above the limit 64"},
      {"factors gain product overflows",
       [](json& j) {
         j["plant"] = {{"factors", {{"gain", 1e308}, {"num", {{10}}}, {"den", {{1, 0.5}, {1, -0.5}}}}}};
       },
       "plant.factors.num[0]", "overflows"},
      {"pid gain beyond the coefficient limit", [](json& j) { j["baseline"]["pid"]["kp"] = 1e308; }, "baseline.pid",
       "above the limit 1e+09"},
      {"noise weight beyond the coefficient limit",
       [](json& j) { j["weights"]["noise"] = {{"tf", {{"num", {1e308}}, {"den", {1}}}}}; }, "weights.noise.tf",
       "above the limit 1e+09"},
      {"baseline loop of a gain of 1e8", [](json& j) { j["baseline"]["pid"]["kp"] = 1e8; }, "baseline",
       "baseline loop unstable"},
      {"synthesis memory limit too small", [](json& j) { j["synthesis"] = {{"memory_limit_mib", 1}}; },
       "synthesis.memory_limit_mib", "[16, 1048576]"},
      {"export source_file not a bool", [](json& j) { j["export"] = {{"source_file", 1}}; }, "export.source_file",
       "true or false"},
  };
}

TEST(Spec, ExampleParses) {
  const Spec s = ParseSpec(Example());
  EXPECT_EQ(s.name, "tailsitter_xc");
  EXPECT_EQ(s.plant.ss.order(), 5);
  EXPECT_EQ(s.baseline.ss.order(), 2);
  EXPECT_EQ(s.plant.form, "factors");
  EXPECT_EQ(s.sha256.size(), 64u);
  // whitespace does not change the hash; content does
  EXPECT_EQ(ParseSpec(json::parse(Example().dump(4))).sha256, s.sha256);
  json other = Example();
  other["sample_time"] = 0.0121;
  EXPECT_NE(ParseSpec(other).sha256, s.sha256);
}

// The header's and the simulation's options of issue 16 reach their structs.
TEST(Spec, ExportAndSimulationOptionsParse) {
  json j = Example();
  j["export"] = {{"input_limit", {{"u", 1.5}, {"y_m", 30}}}, {"source_file", true}};
  j["simulation"] = {{"actuator_limit", 1.0}};
  const Spec s = ParseSpec(j);
  EXPECT_EQ(s.export_options.input_limit_u, 1.5);
  EXPECT_EQ(s.export_options.input_limit_y, 30.0);
  EXPECT_TRUE(s.export_options.source_file);
  EXPECT_EQ(s.simulation.actuator_limit, 1.0);
  j["export"] = {{"input_limit", 7}};
  const Spec t = ParseSpec(j);
  EXPECT_EQ(t.export_options.input_limit_u, 7.0);
  EXPECT_EQ(t.export_options.input_limit_y, 7.0);
  EXPECT_EQ(ParseSpec(Example()).export_options.input_limit_u, ExportOptions::kDefaultInputLimit);
}

TEST(Spec, BadSpecsNameTheirPath) {
  const auto cases = Cases();
  EXPECT_GE(cases.size(), 30u);
  for (const auto& c : cases) {
    json doc = Example();
    c.mutate(doc);
    const std::string err = ErrorOf(doc);
    ASSERT_FALSE(err.empty()) << c.label << ": accepted";
    EXPECT_EQ(err.rfind(c.path + ": ", 0), 0u) << c.label << ": " << err;
    EXPECT_NE(err.find(c.fragment), std::string::npos) << c.label << ": " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << c.label << ": not one line";
  }
}

TEST(Spec, AllModelFormsGiveTheSamePlant) {
  // factors, zpk, tf and ss descriptions of eq. 9 have one frequency response.
  const Spec a = ParseSpec(Example());
  json z = Example();
  z["plant"] = kZpkPlant;
  const Spec b = ParseSpec(z);
  json t = Example();
  t["plant"] = {{"tf", {{"num", {0.0055547, 0.0055547 * (3.184 - 0.5806 + 0.2115),
                                  0.0055547 * (3.184 * -0.5806 + 3.184 * 0.2115 - 0.5806 * 0.2115),
                                  0.0055547 * (3.184 * -0.5806 * 0.2115)}},
                         {"den", {1, 0.0307 - 0.412 - 0.929 - 1, 0, 0, 0, 0}}}}};
  // den = (z-0.412)(z-0.929)(z-1)(z^2+0.0307z+0.0495), expanded here by lft to compare
  Eigen::VectorXd den = lft::PolyFromRoots(a.plant.zpk.poles);
  for (int i = 0; i < 6; ++i) t["plant"]["tf"]["den"][i] = den[i];
  const Spec c = ParseSpec(t);
  const lft::FrequencyEvaluator ea(a.plant.ss), eb(b.plant.ss), ec(c.plant.ss);
  for (double w : lft::LogGrid(0.1, 250.0, 40)) {
    const auto ga = ea.AtFrequency(w)(0, 0);
    EXPECT_LE(std::abs(ga - eb.AtFrequency(w)(0, 0)), 1e-6 * std::abs(ga)) << w;  // zpk gives the pair to 7 digits
    EXPECT_LE(std::abs(ga - ec.AtFrequency(w)(0, 0)), 1e-9 * std::abs(ga)) << w;
  }
}

TEST(Spec, JsonSyntaxErrorNamesLine) {
  try {
    ParseJsonText("{\n  \"name\": \"x\",\n  \"sample_time\": ,\n}", "spec.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("spec.json:3:", 0), 0u) << e.what();
  }
}

TEST(Spec, OverflowingNumberRejected) {
  try {
    ParseJsonText(R"({"sample_time": 1e400})", "spec.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("number overflow"), std::string::npos) << e.what();
  }
}

TEST(Spec, DuplicateKeyRejected) {
  EXPECT_THROW(ParseJsonText(R"({"name": "a", "name": "b"})", "spec.json"), InputError);
}

TEST(Spec, PidDiscretization) {
  // C(z) = kp + ki Ts/(z-1) + kd (1-a)(z-1)/(Ts (z-a))
  json j = Example();
  j["baseline"]["pid"]["derivative_filter_hz"] = 10.0;
  const Spec s = ParseSpec(j);
  const double ts = 0.012, a = std::exp(-2 * M_PI * 10.0 * ts);
  const lft::FrequencyEvaluator ev(s.baseline.ss);
  for (double th : {0.01, 0.5, 2.0}) {
    const lft::Complex z = std::polar(1.0, th);
    const lft::Complex ref = 0.09 + 0.02 * ts / (z - 1.0) + 0.01 * (1 - a) * (z - 1.0) / (ts * (z - a));
    EXPECT_LE(std::abs(ev(z)(0, 0) - ref), 1e-12 * std::abs(ref));
  }
}

}  // namespace
}  // namespace hinfdob::io
