// End-to-end tests of the command line: exit codes, one-line errors, JSON reports.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_util.h"

namespace {

using hinfdob::testing::CmdResult;
using hinfdob::testing::Exec;
using hinfdob::testing::Slurp;

const std::string kExample = std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json";

TEST(Cli, PlantOnExample) {
  const CmdResult r = Exec("plant " + kExample);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("order   9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("spectral radius 0.9996"), std::string::npos) << r.out;
  // the baseline loop's line: "stable, spectral radius ..." at the start of a line ("unstable" would not match)
  EXPECT_NE(r.out.find("\n  stable, spectral radius 0.99"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("unstable"), std::string::npos) << r.out;
}

TEST(Cli, PlantJsonReport) {
  const CmdResult r = Exec("plant --json " + kExample);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("order").get<int>(), 9);
  EXPECT_EQ(j.at("poles").size(), 9u);
  EXPECT_EQ(j.at("baseline_poles").size(), 7u);
  EXPECT_EQ(j.at("estimation_order").get<int>(), 7);  // G 5 + Wn 1 + Wd 1
  EXPECT_TRUE(j.at("checks").at("baseline_stable").get<bool>());
  EXPECT_EQ(j.at("checks").at("rank_D21").get<int>(), 1);
  EXPECT_NEAR(j.at("spectral_radius").get<double>(), 0.9996, 1e-12);
}

TEST(Cli, BadSpecExitsTwoWithOneLine) {
  const std::string bad = hinfdob::testing::ScratchRoot() + "/bad_spec.json";
  std::ofstream(bad) << R"({"name": "x", "sample_time": -1, "plant": {}, "baseline": {}, "weights": {}})";
  const CmdResult r = Exec("plant " + bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("sample_time: must be in [1e-06, 60] seconds"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, SynthWritesVerifiedResult) {
  const std::string out = hinfdob::testing::Scratch("synth_out");
  const CmdResult r = Exec("synth " + kExample + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("gamma (verified)"), std::string::npos) << r.out;
  std::ifstream in(out + "/result.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_LE(j.at("gamma").get<double>(), 0.9535);
  EXPECT_TRUE(j.at("closed_loop").at("stable").get<bool>());
  EXPECT_EQ(j.at("dob").at("inputs"), nlohmann::json({"u_e", "y_m"}));
  EXPECT_EQ(j.at("provenance").at("spec_sha256").get<std::string>().size(), 64u);
  EXPECT_LT(j.at("gamma").get<double>(), j.at("gamma_baseline").get<double>());
  // the DOB's own speed and size are reported with the conditioning
  const auto& c = j.at("conditioning");
  EXPECT_LT(c.at("dob_spectral_radius").get<double>(), 1.0);  // this DOB is stable
  EXPECT_GT(c.at("dob_fastest_pole_rad_s").get<double>(), 0.0);
  EXPECT_GT(c.at("dob_peak_gain").get<double>(), 0.0);
  // The lower bound's certificate, re-checked from the CSV alone as a user would:
  // u_e and y_m stay at zero, and ||z|| / ||w|| is the reported bound.
  ASSERT_EQ(j.at("lower_bound").at("certificate"), "lower_bound.csv");
  std::ifstream csv(out + "/lower_bound.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "k,n_prime,d_prime,z,u_e,y_m");
  double ew = 0, ez = 0, ymax = 0, wmax = 0;
  int rows = 0;
  for (; std::getline(csv, line); ++rows) {
    double k, n, d, z, ue, ym;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &k, &n, &d, &z, &ue, &ym), 6) << line;
    ew += n * n + d * d;
    ez += z * z;
    ymax = std::max({ymax, std::abs(ue), std::abs(ym)});
    wmax = std::max({wmax, std::abs(n), std::abs(d)});
  }
  EXPECT_EQ(rows, j.at("lower_bound").at("horizon").get<int>());
  EXPECT_LE(ymax, 1e-12 * wmax);
  const double lb = j.at("gamma_lower_bound").get<double>();
  EXPECT_NEAR(std::sqrt(ez / ew), lb, 1e-12 * lb);
  EXPECT_LE(lb, j.at("gamma").get<double>());
  EXPECT_EQ(j.at("gamma_lower_bound_method"), "finite_horizon_zero_output");
  EXPECT_NE(r.out.find("lower bound          0.95215"), std::string::npos) << r.out;
}

TEST(Cli, SynthFailureWritesNothing) {
  const std::string out = hinfdob::testing::Scratch("synth_fail");
  auto doc = nlohmann::json::parse(std::ifstream(kExample));
  doc["synthesis"] = {{"max_iterations", 1}};
  const std::string spec = hinfdob::testing::ScratchRoot() + "/starved.json";
  std::ofstream(spec) << doc.dump();
  const CmdResult r = Exec("synth " + spec + " --out " + out);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("synthesis failed"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // bad spec: exit 2, nothing written
  doc["sample_time"] = 0;
  std::ofstream(spec) << doc.dump();
  EXPECT_EQ(Exec("synth " + spec + " --out " + out).status, 2);
  EXPECT_FALSE(std::filesystem::exists(out));
}

// The exported LMI, solved by `sdp`, has synth's gamma_min: the same problem.
TEST(Cli, ExportSdpaSolvesToTheSameGamma) {
  const std::string file = hinfdob::testing::ScratchRoot() + "/ex.dat-s";
  const std::string dir = hinfdob::testing::ScratchRoot() + "/ex_sdp";
  ASSERT_EQ(Exec("export-sdpa " + kExample + " --out " + file).status, 0);
  const CmdResult r = Exec("sdp --json " + file);
  // 0 = optimal, 1 = not optimal: then the status must still be "inaccurate" with a point
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::string status = j.at("status").get<std::string>();
  EXPECT_TRUE(status == "optimal" || status == "inaccurate") << status;
  EXPECT_EQ(r.status == 0, status == "optimal");
  const double g = j.at("x").back().get<double>();  // gamma is the last variable
  const CmdResult s = Exec("synth --json " + kExample + " --out " + dir);
  ASSERT_EQ(s.status, 0) << s.err;
  const auto res = nlohmann::json::parse(s.out);
  const double gmin = res.at("gamma_min_lmi").get<double>(), lb = res.at("gamma_lower_bound").get<double>();
  EXPECT_NEAR(g, gmin, 1e-6 * gmin) << "sdp on the exported LMI vs synth's gamma_min";
  EXPECT_GE(g, lb * (1 - 1e-9)) << "below the certified lower bound";
  std::filesystem::remove_all(dir);
  std::remove(file.c_str());
}

// hinf3 has no dual interior (an unbounded optimal face, cut by the box
// |x_i| <= 1e6 at a relative gap of ~1e-7): `sdp` answers "inaccurate" with its
// objective, gap and reason (exit 1), in text and JSON.
TEST(Cli, SdpReportsAnInaccurateAnswerWithItsObjective) {
  const std::string file = std::string(HINFDOB_SOURCE_DIR) + "/tests/data/sdplib/hinf3.dat-s";
  const CmdResult j = Exec("sdp --json " + file);
  EXPECT_EQ(j.status, 1) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc.at("status"), "inaccurate");
  EXPECT_NEAR(doc.at("objective").get<double>(), 56.9, 8.8e-4 * 56.9);
  EXPECT_LE(doc.at("gap").get<double>(), 1e-4);
  EXPECT_NE(doc.at("reason").get<std::string>().find("optimal face looks unbounded"), std::string::npos)
      << doc.at("reason");
  const CmdResult t = Exec("sdp " + file);
  EXPECT_EQ(t.status, 1);
  EXPECT_NE(t.out.find("status     inaccurate"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("objective  56.9"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("reason     variable bound active"), std::string::npos) << t.out;
}

// A problem the primal-dual phase solves: its iterations are reported in text
// and JSON, with no phase I and no barrier stage; one it hands to the barrier
// path (hinf3, above) says why in its message.
TEST(Cli, SdpReportsThePrimalDualIterations) {
  const std::string file = std::string(HINFDOB_SOURCE_DIR) + "/tests/data/sdplib/truss1.dat-s";
  const CmdResult j = Exec("sdp --json " + file);
  ASSERT_EQ(j.status, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc.at("status"), "optimal");
  EXPECT_GT(doc.at("primal_dual_iterations").get<int>(), 0);
  EXPECT_EQ(doc.at("primal_dual_iterations").get<int>(), doc.at("iterations").get<int>());
  EXPECT_EQ(doc.at("phase1_iterations").get<int>(), 0);
  EXPECT_EQ(doc.at("stages").get<int>(), 0);
  const CmdResult t = Exec("sdp " + file);
  EXPECT_EQ(t.status, 0);
  EXPECT_NE(t.out.find("(primal-dual " + std::to_string(doc.at("iterations").get<int>()) + ", phase I 0)"),
            std::string::npos)
      << t.out;
  const CmdResult h = Exec("sdp --json " + std::string(HINFDOB_SOURCE_DIR) + "/tests/data/sdplib/hinf3.dat-s");
  const auto hd = nlohmann::json::parse(h.out);
  EXPECT_GT(hd.at("primal_dual_iterations").get<int>(), 0);
  EXPECT_GT(hd.at("stages").get<int>(), 0);
  EXPECT_NE(hd.at("message").get<std::string>().find("the primal-dual phase stopped after"), std::string::npos)
      << hd.at("message");
}

// Tracing is the command line's choice (a flag), not something the library reads.
TEST(Cli, TraceSdpPrintsTheBarrierStagesOnlyWhenAsked) {
  const std::string dir = hinfdob::testing::ScratchRoot() + "/trace";
  const CmdResult quiet = Exec("synth " + kExample + " --out " + dir + "_q");
  ASSERT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("stage 0"), std::string::npos) << quiet.err;
  const CmdResult traced = Exec("synth --trace-sdp " + kExample + " --out " + dir + "_t");
  ASSERT_EQ(traced.status, 0) << traced.err;
  EXPECT_NE(traced.err.find("stage 0 its"), std::string::npos) << traced.err;  // the conditioning solve
  EXPECT_NE(traced.err.find("  pd 0 obj"), std::string::npos) << traced.err;   // the gamma path
  // the same DOB either way
  EXPECT_EQ(Slurp(dir + "_q/tailsitter_xc_dob.h"), Slurp(dir + "_t/tailsitter_xc_dob.h"));
  std::filesystem::remove_all(dir + "_q");
  std::filesystem::remove_all(dir + "_t");
}

// sdp --trace-sdp: the same report on stdout, one line per iteration on stderr.
TEST(Cli, SdpTraceGoesToStderr) {
  const std::string file = std::string(HINFDOB_SOURCE_DIR) + "/tests/data/sdplib/truss1.dat-s";
  const CmdResult quiet = Exec("sdp " + file), traced = Exec("sdp --trace-sdp " + file);
  ASSERT_EQ(quiet.status, 0) << quiet.err;
  ASSERT_EQ(traced.status, 0) << traced.err;
  EXPECT_EQ(quiet.err.find("pd 0"), std::string::npos) << quiet.err;
  EXPECT_NE(traced.err.find("  pd 0 obj"), std::string::npos) << traced.err;
  EXPECT_EQ(quiet.out.substr(0, quiet.out.find("iterations")), traced.out.substr(0, traced.out.find("iterations")));
}

TEST(Cli, MissingFileAndUsageErrors) {
  EXPECT_EQ(Exec("plant /nonexistent/spec.json").status, 2);
  EXPECT_EQ(Exec("").status, 2);
  EXPECT_EQ(Exec("frobnicate").status, 2);
  EXPECT_EQ(Exec("plant --help").status, 0);
}

}  // namespace
