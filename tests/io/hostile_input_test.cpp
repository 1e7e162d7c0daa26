// Hostile input through the command line (issue 20): every case ends with its
// exit class and one line naming the path or file line, without a crash or a
// hang; output folders hold exactly one run's files; a killed run leaves its
// folder as it was or complete.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"

namespace {

namespace fs = std::filesystem;
using hinfdob::testing::CmdResult;
using hinfdob::testing::Slurp;
using nlohmann::json;

const std::string kExample = std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json";
const std::string kCorpus = std::string(HINFDOB_SOURCE_DIR) + "/tests/fuzz/corpus";

// An empty scratch folder of this test.
std::string Scratch(const std::string& name) {
  const std::string d = hinfdob::testing::Scratch("hostile_" + name);
  fs::create_directories(d);
  return d;
}

json Example() {
  std::ifstream in(kExample);
  return json::parse(in);
}

std::string Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

struct Case {
  std::string label, args, fragment;
};

// The binary under `timeout`: a hang is exit 124, not a stuck test.
CmdResult RunCli(const std::string& args) {
  return hinfdob::testing::ExecCommand("timeout 60 " + std::string(HINFDOB_BINARY) + " " + args);
}

void ExpectBadInput(const Case& c) {
  const CmdResult r = RunCli(c.args);
  EXPECT_EQ(r.status, 2) << c.label << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.label << ": " << r.err;
  EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.label << ": " << r.err;
  EXPECT_EQ(r.err.find("error:"), std::string::npos) << c.label << ": reported as solver trouble: " << r.err;
}

TEST(HostileInput, SpecReproducersExitTwoNamingTheirPath) {
  const std::string s = kCorpus + "/spec/";
  for (const Case& c : std::vector<Case>{
           {"150000 nested arrays", "plant " + s + "nested_150000_levels.json", "nested deeper than 64"},
           {"gain times leading coefficient", "plant " + s + "gain_product_overflows.json",
            "plant.factors.num[0]: the gain times the leading coefficients overflows"},
           {"kp 1e308", "synth " + s + "pid_kp_1e308.json --out " + Scratch("kp"), "baseline.pid: its realization"},
           {"Wn 1e308", "synth " + s + "noise_weight_1e308.json --out " + Scratch("wn"), "weights.noise.tf:"},
           {"Ts 1 ns", "synth " + s + "sample_time_1ns.json --out " + Scratch("ts"), "sample_time: must be in"},
           {"degree 3000", "plant " + s + "polynomial_degree_3000.json", "plant.tf.den: degree 3000 is above"},
           {"order 200", "plant " + s + "plant_order_200.json", "plant.zpk.poles: 200 roots, above the limit 64"},
           {"kp 1e8", "plant " + s + "pid_kp_1e8_ill_posed.json", "baseline: baseline loop unstable"},
           // found by fuzzing: a key with a newline is quoted escaped, on one line
           {"key with newline", "plant " + s + "unknown_key_with_newline.json", "unknown key 'pla\\nt'"},
       })
    ExpectBadInput(c);
}

TEST(HostileInput, HugeAndTooLargeInputsAreRefusedBeforeWork) {
  const std::string d = Scratch("huge");
  // A 10 MB polynomial: refused by its size before it is allocated.
  json j = Example();
  j["plant"] = {{"tf", {{"num", {1}}, {"den", std::vector<double>(1500000, 0.5)}}}};
  ExpectBadInput({"10 MB polynomial", "plant " + Write(d + "/poly.json", j.dump()), "plant.tf.den: degree 1499999"});
  // Four models of order 64: each within its limit, the SDP (~15 GiB) is not.
  j = Example();
  json num = json::array(), den = json::array();
  num.push_back({1, -0.9994});
  den.push_back({1, 0.3068});
  for (int k = 0; k < 63; ++k) {
    num.push_back({1, -0.1 - 0.001 * k});
    den.push_back({1, -0.2 - 0.001 * k});
  }
  j["weights"]["noise"] = {{"factors", {{"gain", 34.67}, {"num", num}, {"den", den}}}};
  j["weights"]["disturbance"] = {{"factors", {{"gain", 0.02885}, {"num", num}, {"den", den}}}};
  j["weights"]["disturbance"]["factors"]["den"][0] = {1, -0.9996};
  const std::string big = Write(d + "/big_weights.json", j.dump());
  ExpectBadInput({"SDP too large", "synth " + big + " --out " + d + "/out", "above the limit of 2.0 GiB"});
  EXPECT_FALSE(fs::exists(d + "/out"));
  // A simulation of 3.6e9 samples.
  j = Example();
  j["simulation"] = {{"constant_duration_s", 3600}, {"settle_s", 3600}};
  j["sample_time"] = 1e-6;
  ExpectBadInput({"simulation samples", "plant " + Write(d + "/sim.json", j.dump()), "simulation: a stage of"});
}

TEST(HostileInput, SdpaReproducersExitTwoNamingTheLine) {
  const std::string s = kCorpus + "/sdpa/";
  for (const Case& c : std::vector<Case>{
           {"comma", "sdp " + s + "count_line_comma.dat-s", "count_line_comma.dat-s:1: expected number of constraint"},
           {"brace", "sdp " + s + "count_line_brace.dat-s", "count_line_brace.dat-s:1:"},
           {"paren", "sdp " + s + "fuzzer_blocks_line_paren.dat-s", "fuzzer_blocks_line_paren.dat-s:2:"},
           {"300 blocks of 1e7", "sdp " + s + "300_blocks_of_1e7.dat-s", ":3: block size 10000000 is above the limit"},
           {"m 30000", "sdp " + s + "m_30000.dat-s", "problem too large"},
           {"block size 2e123 (fuzzing)", "sdp " + s + "block_size_2e123.dat-s", ":4: block size 2.111111111e+123 is above"},
       })
    ExpectBadInput(c);
}

TEST(HostileInput, BodeOnBadResultsExitsTwo) {
  const std::string s = kCorpus + "/result/";
  const std::string d = Scratch("bode");
  for (const Case& c : std::vector<Case>{
           {"rows are numbers", "bode " + s + "dob_rows_are_numbers.json --out " + d + "/a", "dob.A[0]: expected an array"},
           {"Ts differs", "bode " + s + "dob_sample_time_differs.json --out " + d + "/b", "dob.sample_time: is 0.01 s"},
           {"one input", "bode " + s + "dob_one_input.json --out " + d + "/c", "dob.B[0]: expected 2 entries"},
           {"entry 1e308", "bode " + s + "dob_entry_1e308.json --out " + d + "/d", "dob.A[0][0]: magnitude 1e+308"},
       })
    ExpectBadInput(c);
  for (const char* sub : {"a", "b", "c", "d"}) EXPECT_FALSE(fs::exists(d + "/" + sub)) << sub;
  // Entries of 1e99 are accepted as input; the analysis then ends, one way or another, without hanging.
  const CmdResult r = RunCli("bode " + s + "dob_entries_1e99.json --out " + d + "/e");
  EXPECT_TRUE(r.status == 0 || r.status == 1) << r.status << " " << r.err;
}

TEST(HostileInput, CheckAndGridEdgeCases) {
  const std::string d = Scratch("check");
  const std::string b = kCorpus + "/baseline/";
  const CmdResult w = RunCli("check " + b + "result_gamma_subnormal.json --write-baseline " + d + "/base.json");
  EXPECT_EQ(w.status, 0) << w.err;  // 1e-320 is a number; its bound is written and reads back
  EXPECT_NE(Slurp(d + "/base.json").find("\"gamma\""), std::string::npos);
  ExpectBadInput({"bound overflows", "check " + b + "result_gamma_overflows_bound.json --write-baseline " + d + "/o.json",
                  "gamma: value 1.79e+308 gives a non-finite max bound"});
  ExpectBadInput({"baseline into a folder", "check " + b + "result_gamma_subnormal.json --write-baseline " + d,
                  "--write-baseline " + d + ": is a folder"});
  EXPECT_FALSE(fs::exists(d + ".tmp"));
  const std::string g = kCorpus + "/grid/";
  const std::string out = d + "/sweep";
  for (const Case& c : std::vector<Case>{
           {"tilde", "sweep " + kExample + " --grid " + g + "path_with_tilde.json --out " + out,
            "parameters[0].path: malformed path"},
           {"20-digit index", "sweep " + kExample + " --grid " + g + "index_20_digits.json --out " + out,
            "is not an index of a spec array"},
           {"16 x 16", "sweep " + kExample + " --grid " + g + "16x16_points_wrap.json --out " + out,
            "more than 1000000 grid points"},
           {"path with newline (fuzzing)", "sweep " + kExample + " --grid " + g + "path_with_newline.json --out " + out,
            "a key has the character '\\n'"},
       })
    ExpectBadInput(c);
  EXPECT_FALSE(fs::exists(out));
}

TEST(HostileInput, OutputProblemsAreFoundBeforeAnyWork) {
  const std::string d = Scratch("out");
  const std::string file = Write(d + "/a_file", "x");
  ASSERT_EQ(RunCli("synth " + kExample + " --out " + d + "/r").status, 0);
  for (const Case& c : std::vector<Case>{
           {"--out is a file", "synth " + kExample + " --out " + file, "exists and is not a folder"},
           {"--out empty", "synth " + kExample + " --out \"\"", "--out \"\": empty path"},
           {"--out is the current folder", "synth " + kExample + " --out .", "is the current folder"},
           {"--out holds other files", "synth " + kExample + " --out " + d, "is not an hinfdob output folder"},
           {"export-sdpa into a folder", "export-sdpa " + kExample + " --out " + d, "is a folder"},
           {"--out holds the input", "bode " + d + "/r/result.json --out " + d + "/r", "holds the input"},
       }) {
    const auto t0 = std::chrono::steady_clock::now();
    ExpectBadInput(c);
    // Found before the synthesis (~0.5 s), not after it.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0) << c.label;
  }
  EXPECT_EQ(Slurp(file), "x");
}

std::set<std::string> Files(const std::string& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

std::string OtherSpec(const std::string& dir) {
  json j = Example();
  j["name"] = "other";
  j["synthesis"] = {{"lower_bound_max_horizon", 0}};
  return Write(dir + "/other.json", j.dump());
}

TEST(HostileInput, OutputFolderHoldsOnlyThisRunsFiles) {
  const std::string d = Scratch("replace");
  const std::string out = d + "/out";
  ASSERT_EQ(RunCli("synth " + kExample + " --out " + out).status, 0);
  const std::set<std::string> first = Files(out);
  EXPECT_TRUE(first.count("tailsitter_xc_dob.h") && first.count("lower_bound.csv"));
  ASSERT_EQ(RunCli("synth " + OtherSpec(d) + " --out " + out).status, 0);
  const std::set<std::string> second = Files(out);
  EXPECT_TRUE(second.count("other_dob.h"));
  EXPECT_FALSE(second.count("tailsitter_xc_dob.h")) << "an earlier run's header stayed";
  EXPECT_FALSE(second.count("lower_bound.csv")) << "an earlier run's certificate stayed";
  const json r = json::parse(Slurp(out + "/result.json"));
  EXPECT_EQ(r["spec"]["name"], "other");
  // Nothing else beside the folder than its lock.
  for (const auto& e : fs::directory_iterator(d)) {
    const std::string f = e.path().filename().string();
    EXPECT_TRUE(f == "out" || f == ".out.lock" || f == "other.json") << f;
  }
}

TEST(HostileInput, ASecondRunIntoALockedFolderFailsAtOnce) {
  const std::string d = Scratch("lock");
  const std::string out = d + "/out";
  // Hold the lock as a concurrent run does (flock(1) on the same file).
  const std::string cmd = "flock -x " + d + "/.out.lock sleep 5 >/dev/null 2>&1 & sleep 0.5; " + std::string(HINFDOB_BINARY) +
                          " synth " + kExample + " --out " + out;
  const auto t0 = std::chrono::steady_clock::now();
  const CmdResult r = hinfdob::testing::ExecCommand(cmd);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 4.5);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("another hinfdob run is writing it"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// SIGKILL at seeded instants through a synthesis into a folder that holds an
// earlier result: the folder is always the earlier one or the new one, whole.
TEST(HostileInput, KilledRunsLeaveTheFolderAsItWasOrComplete) {
  const std::string d = Scratch("kill");
  const std::string out = d + "/out";
  const std::string other = OtherSpec(d);
  ASSERT_EQ(RunCli("synth " + other + " --out " + out).status, 0);
  const std::set<std::string> before = Files(out);
  ASSERT_EQ(RunCli("synth " + kExample + " --out " + d + "/ref").status, 0);
  const std::set<std::string> after = Files(d + "/ref");
  std::mt19937 rng(20);
  int complete = 0, unchanged = 0;
  for (int k = 0; k < 12; ++k) {
    const int delay_ms = std::uniform_int_distribution<int>(0, 900)(rng);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::freopen("/dev/null", "w", stdout);
      ::execl(HINFDOB_BINARY, HINFDOB_BINARY, "synth", (k % 2 ? kExample : other).c_str(), "--out", out.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGKILL);
    int st = 0;
    ::waitpid(pid, &st, 0);
    const std::set<std::string> now = Files(out);
    const bool is_before = now == before, is_after = now == after;
    EXPECT_TRUE(is_before || is_after) << "kill after " << delay_ms << " ms left a mix of " << now.size() << " files";
    const json r = json::parse(Slurp(out + "/result.json"));
    const std::string name = r["spec"]["name"];
    EXPECT_TRUE(fs::exists(out + "/" + name + "_dob.h")) << "result.json and header disagree";
    complete += is_after;
    unchanged += is_before;
  }
  // The next run removes what the killed ones left beside the folder.
  ASSERT_EQ(RunCli("synth " + other + " --out " + out).status, 0);
  for (const auto& e : fs::directory_iterator(d)) {
    const std::string f = e.path().filename().string();
    EXPECT_EQ(f.find(".out.tmp."), std::string::npos) << f << " left behind";
    EXPECT_EQ(f.find(".out.old."), std::string::npos) << f << " left behind";
  }
  std::printf("12 kills: %d left the earlier folder, %d the new one\n", unchanged, complete);
}

}  // namespace
