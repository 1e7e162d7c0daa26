// Every command on airframes beyond the example (tests/data/airframes: a 250 mm
// quadrotor at 4 ms with a delay, a hexacopter at 20 ms with a light mode, a z
// channel, the z channel with Wd's pole near z = 1, a biased and a low-margin
// design), as a new user runs them: each exits 0 or gives its reason, synth
// writes a header for every verified DOB, a fresh baseline passes, and no
// output holds nan or inf. Then the one-line reproducers of bad input.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "shell_util.h"

namespace hinfdob {
namespace {

using nlohmann::json;
using testing::CmdResult;
using testing::Exec;
using testing::ExecCommand;
using testing::Slurp;
namespace fs = std::filesystem;

std::string Airframe(const std::string& name) {
  return std::string(HINFDOB_SOURCE_DIR) + "/tests/data/airframes/" + name + ".json";
}

std::string Dir(const std::string& tag) {
  return testing::Scratch("airframe_" + tag);
}

using testing::Upper;

// A spec file derived from an airframe: `edit` changes the JSON.
template <class F>
std::string Derived(const std::string& airframe, const std::string& tag, F edit) {
  json j = json::parse(Slurp(Airframe(airframe)));
  edit(j);
  const std::string p = testing::ScratchRoot() + "/derived_" + tag + ".json";
  std::ofstream(p) << j.dump(2);
  return p;
}

// "nan" or "inf" as a number anywhere in text (a table cell, a CSV field, a C literal).
bool HasNonFinite(const std::string& text) {
  static const std::regex bad(R"((^|[\s,:(=\[])[-+]?(nan|inf|NAN|INF|NaN|Inf|INFINITY)([fF])?([\s,;)\]]|$))");
  return std::regex_search(text, bad);
}

// PLplot's svg device writes text as hex character references (&#x7a;).
std::string SvgText(const std::string& svg) {
  std::string out;
  for (size_t i = 0; i < svg.size(); ++i) {
    if (svg.compare(i, 3, "&#x") == 0) {
      const size_t end = svg.find(';', i);
      if (end != std::string::npos) {
        out += static_cast<char>(std::stoi(svg.substr(i + 3, end - i - 3), nullptr, 16));
        i = end;
        continue;
      }
    }
    out += svg[i];
  }
  return out;
}

// The header without its comments (its prose says "D1(inf)" for the feedthrough).
std::string StripComments(const std::string& h) {
  return std::regex_replace(h, std::regex(R"(/\*[\s\S]*?\*/)"), " ");
}

void ExpectFilesFinite(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext != ".json" && ext != ".csv" && ext != ".h" && ext != ".c") continue;
    std::string text = Slurp(e.path().string());
    if (ext == ".h" || ext == ".c") text = StripComments(text);
    EXPECT_FALSE(HasNonFinite(text)) << e.path();
  }
}

class Airframes : public ::testing::TestWithParam<const char*> {};

// synth, plant, bode, check against a fresh baseline, simulate and robust.
TEST_P(Airframes, EveryCommandRunsAndNoOutputIsNonFinite) {
  const std::string name = GetParam(), spec = Airframe(name), out = Dir(name);
  const CmdResult plant = Exec("plant " + spec);
  EXPECT_EQ(plant.status, 0) << plant.err;
  EXPECT_NE(plant.out.find(" Hz"), std::string::npos) << "poles in Hz: " << plant.out;
  EXPECT_FALSE(HasNonFinite(plant.out)) << plant.out;

  const CmdResult s = Exec("synth " + spec + " --out " + out + "/synth");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_FALSE(HasNonFinite(s.out)) << s.out;
  const std::string result = out + "/synth/result.json";
  const json r = json::parse(Slurp(result));
  const std::string header = Slurp(out + "/synth/" + name + "_dob.h");
  ASSERT_FALSE(header.empty()) << "a verified DOB always gets its header";
  // result.json's warnings are the ones printed, and an omitted table is absent from the header
  for (const auto& w : r["warnings"]) {
    EXPECT_NE(s.out.find("[" + w["code"].get<std::string>() + "]"), std::string::npos) << w.dump();
    EXPECT_FALSE(w["message"].get<std::string>().empty());
  }
  for (const auto& [tag, c] : r["header"]["table_checks"].items()) {
    const bool written = c["exported_as_sections"].get<bool>();
    EXPECT_NE(header.find("#define " + Upper(name) + "_DOB_HAS_" + tag + "_SOS " + (written ? "1" : "0")),
              std::string::npos)
        << tag;
    EXPECT_EQ(header.find(name + "_dob_" + tag + "_sos[") != std::string::npos, written) << tag;
  }
  EXPECT_TRUE(r["robust"]["hinf"]["gain_range_low"].get<double>() >= 0.0) << "a gain range is of k > 0";

  const CmdResult b = Exec("bode " + result + " --out " + out + "/bode");
  EXPECT_EQ(b.status, 0) << b.err;
  EXPECT_FALSE(HasNonFinite(b.out)) << b.out;

  // a fresh baseline passes its own result; into a folder that does not exist yet
  const std::string base = out + "/baselines/new/" + name + ".json";
  const CmdResult w = Exec("check " + result + " --write-baseline " + base);
  ASSERT_EQ(w.status, 0) << w.err;
  const CmdResult c = Exec("check " + result + " --baseline " + base);
  EXPECT_EQ(c.status, 0) << c.out << c.err;
  EXPECT_NE(c.out.find("checks passed"), std::string::npos) << c.out;

  const CmdResult sim = Exec("simulate " + spec + " --result " + result + " --out " + out + "/sim");
  EXPECT_EQ(sim.status, 0) << sim.err;
  EXPECT_FALSE(HasNonFinite(sim.out)) << sim.out;
  EXPECT_EQ(sim.out.find("paper (Table II)"), std::string::npos) << "the paper's row only where asked for";
  EXPECT_NE(sim.out.find("derived: moves the baseline 0.5 m"), std::string::npos) << sim.out;
  const std::string svg = Slurp(out + "/sim/position_error.svg");
  EXPECT_FALSE(svg.empty());

  const CmdResult rb = Exec("robust " + result + " --out " + out + "/robust");
  EXPECT_TRUE(rb.status == 0 || rb.status == 1) << rb.err;
  EXPECT_FALSE(HasNonFinite(rb.out)) << rb.out;
  const json rj = json::parse(Slurp(out + "/robust/robust.json"));
  // exit 1 means exactly: the H-inf DOB destabilizes a member the baseline flies on
  EXPECT_EQ(rb.status == 1, !rj["hinf_new_instabilities"].empty()) << rb.out;
  // the baseline's gain range starts at 0 or above, never negative
  EXPECT_GE(rj["baseline"]["velocity"]["gain_range_low"].get<double>(), 0.0);
  // the default mode grid starts a decade above the baseline's crossover, not at a fixed 2 Hz
  const double wc = r["margins"]["baseline"]["gain_crossovers"].back()["w_rad_s"].get<double>();
  const double f0 = rj["baseline"]["velocity"]["flexible_modes"].front()["freq_hz"].get<double>();
  const double nyq = 0.5 / r["spec"]["sample_time"].get<double>();
  EXPECT_NEAR(f0, std::min(10.0 * wc / (2 * M_PI), 0.5 * 0.95 * nyq), 1e-9 * f0);
  ExpectFilesFinite(out);
}

INSTANTIATE_TEST_SUITE_P(Vehicles, Airframes,
                         ::testing::Values("quad250_vx", "hexa_vx", "quad_vz", "quad_vz_wd002"));

// The z channel's baseline loop is stable for every k in (0, k_max), not for
// k = -1: robust reports (0, k_max), and the label of its plots is the channel's.
TEST(AirframeZChannel, GainRangeIsPositiveAndLabelsNameTheChannel) {
  const std::string out = Dir("vz_labels");
  ASSERT_EQ(Exec("synth " + Airframe("quad_vz") + " --out " + out + "/s").status, 0);
  const CmdResult rb = Exec("robust " + out + "/s/result.json --out " + out + "/r --json");
  const json rj = json::parse(rb.out);
  EXPECT_EQ(rj["baseline"]["velocity"]["gain_range_low"].get<double>(), 0.0);
  EXPECT_GT(rj["baseline"]["velocity"]["gain_range_high"].get<double>(), 1.0);
  ASSERT_EQ(Exec("simulate " + Airframe("quad_vz") + " --result " + out + "/s/result.json --out " + out + "/m").status,
            0);
  const std::string svg = SvgText(Slurp(out + "/m/position_error.svg"));
  EXPECT_NE(svg.find("z position error"), std::string::npos);
  EXPECT_NE(svg.find("quad_vz"), std::string::npos) << "the title names the spec";
  EXPECT_EQ(svg.find("x error"), std::string::npos);
}

// Wd's pole at 0.99992: the parts' pole pair 0.013 from z = 1 loses more than
// 1e-4 of its response to float32 direct-form coefficients. The DOB is
// written; the tables that miss are left out and named; export.tables picks.
TEST(AirframeTables, ATableThatMissesFloat32IsLeftOutNotTheDob) {
  const std::string out = Dir("wd002");
  const CmdResult s = Exec("synth " + Airframe("quad_vz_wd002") + " --out " + out + " --json");
  ASSERT_EQ(s.status, 0) << s.err;
  const json r = json::parse(s.out);
  int omitted = 0;
  for (const auto& [tag, c] : r["header"]["table_checks"].items())
    if (!c["passed"].get<bool>() && tag != "GN_INV") {
      ++omitted;
      EXPECT_FALSE(c["exported_as_sections"].get<bool>());
      EXPECT_GT(c["sos_float32_error"].get<double>(), 1e-4) << tag;
    }
  EXPECT_GE(omitted, 1);
  bool warned = false;
  for (const auto& w : r["warnings"]) warned = warned || w["code"] == "table_omitted";
  EXPECT_TRUE(warned);
  const std::string header = Slurp(out + "/quad_vz_wd002_dob.h");
  EXPECT_NE(header.find("NOT WRITTEN"), std::string::npos);
  // the header still compiles and its step is the flight path
  const std::string c = out + "/use.c";
  std::ofstream(c) << "#define QUAD_VZ_WD002_DOB_IMPLEMENTATION\n#include \"quad_vz_wd002_dob.h\"\n"
                      "#if QUAD_VZ_WD002_DOB_HAS_D1_SOS\n#error D1 was left out\n#endif\n"
                      "int main(void) { quad_vz_wd002_dob_state s; quad_vz_wd002_dob_reset(&s);\n"
                      "  return quad_vz_wd002_dob_step(&s, 0.1f, 0.2f) == quad_vz_wd002_dob_step(&s, 0.1f, 0.2f) ? 2 : 0; }\n";
  EXPECT_EQ(ExecCommand("cc -std=c99 -Wall -Werror -I" + out + " " + c + " -o " + out + "/use && " + out + "/use").status,
            0);
  // export.tables: only D2, on the example's spec (whose tables all pass)
  const std::string only = Derived("quad250_vx", "tables", [](json& j) { j["export"] = {{"tables", {"D2"}}}; });
  const std::string out2 = Dir("tables");
  ASSERT_EQ(Exec("synth " + only + " --out " + out2).status, 0);
  const std::string h2 = Slurp(out2 + "/quad250_vx_dob.h");
  EXPECT_NE(h2.find("QUAD250_VX_DOB_HAS_D2_SOS 1"), std::string::npos);
  EXPECT_NE(h2.find("QUAD250_VX_DOB_HAS_D1_SOS 0"), std::string::npos);
  EXPECT_NE(h2.find("QUAD250_VX_DOB_HAS_Q_SOS 0"), std::string::npos);
  EXPECT_EQ(h2.find("quad250_vx_dob_D1_sos["), std::string::npos);
}

// Weak designs are written with their warnings; --strict turns them into exit 1
// and writes nothing.
TEST(AirframeWarnings, WeakDesignsWarnAndStrictRefuses) {
  {
    const std::string out = Dir("biased");
    const CmdResult s = Exec("synth " + Airframe("quad_vz_biased") + " --out " + out);
    ASSERT_EQ(s.status, 0) << s.err;
    EXPECT_NE(s.out.find("[dc_bias]"), std::string::npos) << s.out;
    // no -1 dB band: said in words, with the DC gain; null with a reason in JSON
    EXPECT_NE(s.out.find("never comes within +-1 dB"), std::string::npos) << s.out;
    const json r = json::parse(Slurp(out + "/result.json"));
    EXPECT_TRUE(r["bandwidth"]["d_to_dhat_band_low_hz"].is_null());
    EXPECT_TRUE(r["bandwidth"]["d_to_dhat_band_why"].is_string());
    EXPECT_LT(r["bandwidth"]["d_to_dhat_dc_gain_db"].get<double>(), -1.0);
    const double dc = r["bandwidth"]["d_to_dhat_dc_gain_db"];
    bool found = false;
    for (const auto& w : r["warnings"])
      if (w["code"] == "dc_bias") {
        found = true;
        EXPECT_DOUBLE_EQ(w["value"].get<double>(), dc);
      }
    EXPECT_TRUE(found);
  }
  {
    const std::string out = Dir("lowgm");
    const CmdResult s = Exec("synth " + Airframe("hexa_vx_lowgm") + " --out " + out);
    ASSERT_EQ(s.status, 0) << s.err;
    EXPECT_NE(s.out.find("[low_phase_margin]"), std::string::npos) << s.out;
  }
  {
    const std::string out = Dir("strict");
    const CmdResult s = Exec("synth " + Airframe("quad_vz_biased") + " --out " + out + " --strict");
    EXPECT_EQ(s.status, 1);
    EXPECT_NE(s.err.find("--strict"), std::string::npos) << s.err;
    EXPECT_FALSE(fs::exists(out));
  }
  {
    // a design with no warning passes --strict: the quadrotor with its input limit set
    const std::string spec = Derived("quad250_vx", "strict_ok",
                                     [](json& j) { j["export"] = {{"input_limit", {{"u", 1.0}, {"y_m", 20.0}}}}; });
    const CmdResult s = Exec("synth " + spec + " --out " + Dir("strict_ok") + " --strict");
    EXPECT_EQ(s.status, 0) << s.out << s.err;
    EXPECT_EQ(s.out.find("warning"), std::string::npos) << s.out;
  }
}

// The conventional DOB that no tau makes acceptable is "not found"; the H-inf
// DOB's simulation is run and written, exit 0.
TEST(AirframeSimulate, AMissingConventionalDobDoesNotFailTheRun) {
  const std::string spec = Derived("quad_vz", "noconv", [](json& j) {
    j["simulation"] = {{"conventional_tuning", "disk_margin"}, {"conventional_min_disk_alpha", 1.99}};
  });
  const std::string out = Dir("noconv");
  const CmdResult s = Exec("simulate " + spec + " --out " + out);
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("not found"), std::string::npos) << s.out;
  EXPECT_FALSE(HasNonFinite(s.out)) << s.out;
  const json j = json::parse(Slurp(out + "/simulation.json"));
  EXPECT_FALSE(j["conventional_dob"]["found"].get<bool>());
  EXPECT_FALSE(j["scenarios"]["constant"]["conventional"]["simulated"].get<bool>());
  EXPECT_TRUE(j["scenarios"]["constant"]["hinf"]["simulated"].get<bool>());
  EXPECT_TRUE(j["scenarios"]["constant"]["hinf"]["mean_abs_error"].is_number());
  ExpectFilesFinite(out);
}

// Unstable loops are not simulated: their rows say so, JSON has null.
TEST(AirframeSimulate, UnstableLoopsSayUnstableAndHoldNoNumbers) {
  const std::string plant = testing::ScratchRoot() + "/unstable_plant.json";
  std::ofstream(plant) << R"({"tf": {"num": [1e6], "den": [1, -1.2]}})";
  const std::string out = Dir("unstable");
  ASSERT_EQ(Exec("synth " + Airframe("quad_vz") + " --out " + out + "/s").status, 0);
  const CmdResult s =
      Exec("simulate " + Airframe("quad_vz") + " --result " + out + "/s/result.json --plant " + plant + " --out " + out + "/m");
  EXPECT_EQ(s.status, 1) << "the H-inf DOB's hover loop is unstable on that plant: " << s.err;
  EXPECT_NE(s.out.find("unstable"), std::string::npos) << s.out;
  EXPECT_EQ(s.out.find("0.0000"), std::string::npos) << s.out;
  EXPECT_FALSE(HasNonFinite(s.out)) << s.out;
  const json j = json::parse(Slurp(out + "/m/simulation.json"));
  EXPECT_TRUE(j["scenarios"]["constant"]["hinf"]["mean_abs_error"].is_null());
  EXPECT_EQ(j["scenarios"]["constant"]["hinf"]["not_run"], "unstable");
  ExpectFilesFinite(out + "/m");
  // a position gain that makes every hover loop unstable: a clear result, not a library error
  const std::string kp = Derived("quad_vz", "kp100", [](json& j) { j["simulation"] = {{"position_gain", 100}}; });
  const CmdResult k = Exec("simulate " + kp + " --result " + out + "/s/result.json --out " + out + "/k");
  EXPECT_EQ(k.status, 1) << k.err;
  EXPECT_NE(k.out.find("UNSTABLE"), std::string::npos) << k.out;
  EXPECT_EQ(k.err.find("H2Norm"), std::string::npos) << k.err;
}

// robust's exit status is the reviewer's question: does the H-inf DOB
// destabilize a plant the baseline flies on? With 20 samples of extra delay on
// the example (its DOB tolerates 14, the baseline 59) it does.
TEST(AirframeRobust, ExitOneOnlyWhenTheDobLosesWhatTheBaselineFlies) {
  const std::string out = Dir("robust_delay");
  ASSERT_EQ(Exec("synth " + std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json --out " + out + "/s").status,
            0);
  const std::string u = out + "_u.json";
  std::ofstream(u) << R"({"extra_delay_samples": 20, "flexible_modes": [], "monte_carlo": {"samples": 0}})";
  const CmdResult r = Exec("robust " + out + "/s/result.json --uncertainty " + u + " --out " + out + "/r");
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("VERDICT"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("delay margin"), std::string::npos) << r.out;
  std::ofstream(u) << R"({"extra_delay_samples": 3, "flexible_modes": [], "monte_carlo": {"samples": 0}})";
  const CmdResult ok = Exec("robust " + out + "/s/result.json --uncertainty " + u + " --out " + out + "/r2");
  EXPECT_EQ(ok.status, 0) << ok.out << ok.err;
  // the cost of a family counts its delays: 1000 samples on 1000 members is refused before any work
  std::ofstream(u) << R"({"extra_delay_samples": 1000, "monte_carlo": {"samples": 1000}})";
  const CmdResult big = Exec("robust " + out + "/s/result.json --uncertainty " + u + " --out " + out + "/r3");
  EXPECT_EQ(big.status, 2);
  EXPECT_NE(big.err.find("state-samples"), std::string::npos) << big.err;
  EXPECT_FALSE(fs::exists(out + "/r3"));
}

// The sweep scales a whole weight through its "scale", and its summary counts right.
TEST(AirframeSweep, AWholeWeightIsScaledAndTheSummaryCounts) {
  const std::string grid = testing::ScratchRoot() + "/scale_grid.json";
  std::ofstream(grid) << R"({"parameters": [{"path": "weights.noise.scale", "values": [0.5, 1, 2]}]})";
  const std::string out = Dir("sweep_scale");
  const CmdResult s = Exec("sweep " + Airframe("quad_vz") + " --grid " + grid + " --out " + out);
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("3 ok, 0 failed"), std::string::npos) << s.out;
  // scaling Wn trades bandwidth for noise: the points differ, monotonically
  std::ifstream in(out + "/sweep.jsonl");
  std::string line;
  double last = 1e9;
  int n = 0;
  while (std::getline(in, line)) {
    const json l = json::parse(line);
    ASSERT_EQ(l["status"], "ok") << line;
    const double bw = l["d_to_dhat_3db_hz"];
    EXPECT_LT(bw, last) << "a larger noise weight, a slower DOB";
    last = bw;
    ++n;
  }
  EXPECT_EQ(n, 3);
  // scale 1 is the spec itself
  const std::string one = Derived("quad_vz", "scale1", [](json& j) { j["weights"]["noise"]["scale"] = 1.0; });
  const json a = json::parse(Exec("synth " + Airframe("quad_vz") + " --out " + Dir("s0") + " --json").out);
  const json b = json::parse(Exec("synth " + one + " --out " + Dir("s1") + " --json").out);
  EXPECT_EQ(a["gamma"], b["gamma"]);
}

// A sweep killed with SIGKILL leaves no worker behind holding the lock.
TEST(AirframeSweep, WorkersDieWithTheirParent) {
  const std::string grid = testing::ScratchRoot() + "/kill_grid.json";
  // more points than the workers finish in the wait below (a point takes ~0.05-0.1 s)
  std::ofstream(grid) << R"({"parameters": [{"path": "weights.noise.scale", "log_range": [0.5, 2, 400]}]})";
  const std::string out = Dir("sweep_kill");
  const std::string pidfile = out + ".pid";
  ExecCommand("( " + std::string(HINFDOB_BINARY) + " sweep " + Airframe("quad_vz") + " --grid " + grid + " --out " + out +
              " --threads 2 > /dev/null 2>&1 & echo $! > " + pidfile + " )");
  const pid_t parent = std::atoi(Slurp(pidfile).c_str());
  ASSERT_GT(parent, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the workers are forked and busy
  // the parent's children, from /proc (field 4 of /proc/<pid>/stat is the parent's pid)
  std::string children;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string id = e.path().filename().string();
    if (id.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = Slurp(e.path().string() + "/stat");
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    std::string state;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) children += id + " ";
  }
  ASSERT_FALSE(children.empty()) << "no workers to watch";
  ::kill(parent, SIGKILL);
  bool gone = false;
  for (int i = 0; i < 50 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    gone = true;
    std::istringstream ids(children);
    for (std::string id; ids >> id;) {
      const std::string stat = Slurp("/proc/" + id + "/stat");
      // gone, or a zombie waiting for init to reap it
      if (!stat.empty() && stat.find(") Z ") == std::string::npos) gone = false;
    }
  }
  EXPECT_TRUE(gone) << "a worker outlived its parent: " << children;
  // and the next run into the same folder is not blocked by an orphan's lock
  const CmdResult again = Exec("sweep " + Airframe("quad_vz") + " --grid " + grid + " --out " + out + " --threads 2");
  EXPECT_EQ(again.status, 0) << again.err;
}

// ---------------------------------------------------------------- bad input (each one line, exit 2, a path)

struct BadCase {
  const char* what;
  std::string command;  // hinfdob arguments
  const char* expect;   // in the one-line message
};

TEST(AirframeBadInput, EachReproducerIsExitTwoNamingTheKey) {
  const std::string out = Dir("bad");
  ASSERT_EQ(Exec("synth " + Airframe("quad_vz") + " --out " + out + "/s").status, 0);
  const std::string result = out + "/s/result.json";
  ::mkfifo((out + "/fifo").c_str(), 0644);
  const std::string bl = out + "/huge_tol.json";
  std::ofstream(bl) << R"({"hinfdob_baseline": 1, "metrics": {"gamma": {"reference": 1e308, "rel_tol": 10}}})";
  const std::string nonfinite = out + "/nonfinite.json";
  std::ofstream(nonfinite) << R"({"metrics": {"gamma": {"max": 1e999}}})";
  fs::create_symlink(out + "/nowhere", out + "/dangling");
  auto spec = [](const char* tag, auto edit) { return Derived("quad_vz", tag, edit); };
  const std::vector<BadCase> cases = {
      {"write-baseline onto a FIFO", "check " + result + " --write-baseline " + out + "/fifo", "not a regular file"},
      {"write-baseline onto its own input", "check " + result + " --write-baseline " + result, "inputs"},
      {"a tolerance that overflows", "check " + result + " --baseline " + bl, "overflows"},
      {"a non-finite bound", "check " + result + " --baseline " + nonfinite, "1e999"},
      {"an input limit below float32", "synth " + spec("lim", [](json& j) { j["export"] = {{"input_limit", 5e-324}}; }) +
                                           " --out " + out + "/x1",
       "export.input_limit"},
      {"a name that makes reserved identifiers", "synth " + spec("name", [](json& j) { j["name"] = "_"; }) + " --out " +
                                                     out + "/x2",
       "name"},
      {"a tau below a hundredth of a sample",
       "simulate " + spec("tau", [](json& j) { j["simulation"] = {{"conventional_tau_s", 1e-300}}; }) + " --out " + out +
           "/x3",
       "simulation.conventional_tau_s"},
      {"a numerically zero multiplicative weight",
       "robust " + result + " --uncertainty " +
           spec("mult", [](json& j) { j = {{"multiplicative", {{"tf", {{"num", {1e-300}}, {"den", {1}}}}}}}; }) +
           " --out " + out + "/x4",
       "multiplicative"},
      {"a noise weight whose DC gain is rounding",
       "synth " + spec("wn", [](json& j) {
         j["weights"]["noise"] = {{"tf", {{"num", {1e8, -0.99999999e8}}, {"den", {1, -0.3}}}}};
       }) + " --out " + out + "/x5",
       "weights.noise.tf.num"},
      {"noise that overflows the figures",
       "simulate " + spec("noise", [](json& j) { j["simulation"] = {{"noise_std", 1e300}}; }) + " --out " + out + "/x6",
       "simulation.noise_std"},
      {"an actuator limit of 1e-300",
       "simulate " + spec("act", [](json& j) { j["simulation"] = {{"actuator_limit", 1e-300}}; }) + " --out " + out +
           "/x7",
       "simulation.actuator_limit"},
      {"--out a dangling symlink", "synth " + Airframe("quad_vz") + " --out " + out + "/dangling", "symbolic link"},
      {"a model scale of 0", "synth " + spec("scale0", [](json& j) { j["weights"]["noise"]["scale"] = 0; }) + " --out " +
                                 out + "/x8",
       "weights.noise.scale"},
      {"an unknown table", "synth " + spec("tab", [](json& j) { j["export"] = {{"tables", {"D3"}}}; }) + " --out " + out +
                               "/x9",
       "export.tables[0]"},
  };
  for (const BadCase& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const CmdResult r = Exec(c.command);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.what << ": one line: " << r.err;
    EXPECT_LT(s, 30.0) << c.what << ": refused before the work";
  }
  EXPECT_FALSE(fs::exists(out + "/x1"));
  EXPECT_TRUE(fs::is_fifo(out + "/fifo"));
  EXPECT_TRUE(fs::is_symlink(out + "/dangling"));
  EXPECT_NO_THROW(json::parse(Slurp(result))) << "the result was not overwritten";
}

}  // namespace
}  // namespace hinfdob
