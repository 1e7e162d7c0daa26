#include "io/sweep/sweep.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli_util.h"
#include "io/format/json_path.h"

namespace hinfdob::io {
namespace {

using nlohmann::json;

json Example() {
  std::ifstream in(std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json");
  return json::parse(in);
}

TEST(Sweep, GridPointsAndApply) {
  const json g = json::parse(R"({"parameters": [
      {"path": "weights.noise.tf.num", "mode": "scale", "log_range": [0.5, 2, 3]},
      {"path": "weights.disturbance.tf.den[1]", "values": [-0.99, -0.98]}]})");
  const SweepGrid grid = ParseGrid(g, Example());
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_NEAR(grid.parameters[0].values[1], 1.0, 1e-15);
  // first parameter slowest
  EXPECT_EQ(grid.Point(0), (std::vector<double>{0.5, -0.99}));
  EXPECT_EQ(grid.Point(1), (std::vector<double>{0.5, -0.98}));
  EXPECT_NEAR(grid.Point(5)[0], 2.0, 1e-15);
  const json s = ApplyPoint(Example(), grid, 5);
  EXPECT_NEAR(s["weights"]["noise"]["tf"]["num"][0].get<double>(), 2 * 34.67, 1e-12);
  EXPECT_NEAR(s["weights"]["noise"]["tf"]["num"][1].get<double>(), 2 * -34.65, 1e-12);
  EXPECT_EQ(s["weights"]["disturbance"]["tf"]["den"][1].get<double>(), -0.98);
}

TEST(Sweep, BadGridsNameTheJsonPath) {
  const std::pair<const char*, const char*> bad[] = {
      {R"({"parameter": []})", "(root)"},
      {R"({"parameters": []})", "parameters"},
      {R"({"parameters": [{"path": "weights.noise.tf.nun", "values": [1]}]})", "parameters[0].path"},
      {R"({"parameters": [{"path": "weights.noise.tf", "values": [1]}]})", "parameters[0].path"},
      {R"({"parameters": [{"path": "weights.noise.tf.num", "values": [1]}]})", "parameters[0].path"},
      {R"({"parameters": [{"path": "sample_time", "values": [1], "log_range": [1, 2, 2]}]})", "parameters[0]"},
      {R"({"parameters": [{"path": "sample_time", "log_range": [0, 2, 2]}]})", "parameters[0].log_range"},
      {R"({"parameters": [{"path": "sample_time", "linear_range": [1, 2, 0]}]})", "parameters[0].linear_range[2]"},
      {R"({"parameters": [{"path": "sample_time", "values": ["a"]}]})", "parameters[0].values[0]"},
      {R"({"parameters": [{"path": "sample_time", "mode": "add", "values": [1]}]})", "parameters[0].mode"},
      {R"({"parameters": [{"path": "plant..factors", "values": [1]}]})", "parameters[0].path"},
  };
  for (const auto& [text, path] : bad) {
    try {
      ParseGrid(json::parse(text), Example());
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    }
  }
}

TEST(Sweep, ParetoFrontByHand) {
  // (bandwidth, noise peak): higher bandwidth and lower peak are better
  std::vector<json> lines;
  const double pts[][2] = {{1.0, -10}, {1.5, -5}, {1.2, -8}, {0.9, -9}, {1.5, -6}, {0.5, -12}};
  for (const auto& p : pts) lines.push_back({{"status", "ok"}, {"d_to_dhat_3db_hz", p[0]}, {"n_to_dhat_peak_db", p[1]}});
  lines.push_back({{"status", "failed"}});
  const std::vector<size_t> f = ParetoFront(lines);
  // (0.9,-9) is dominated by (1.0,-10); (1.5,-5) by (1.5,-6)
  EXPECT_EQ(f, (std::vector<size_t>{0, 2, 4, 5}));
}

using hinfdob::testing::CmdResult;
using hinfdob::testing::Exec;
using hinfdob::testing::Slurp;
std::vector<json> Lines(const std::string& file, bool drop_time = true) {
  std::vector<json> v;
  std::ifstream in(file);
  for (std::string l; std::getline(in, l);) {
    json j = json::parse(l);
    if (drop_time) j.erase("time_s");
    v.push_back(j);
  }
  return v;
}

// Parallel = serial, shards concatenate to the whole, a bad point is a line, not a stop.
TEST(Sweep, EndToEndParallelShardsAndFailures) {
  const std::string dir = testing::Scratch("sweep_e2e");
  std::filesystem::create_directories(dir);
  const std::string grid = dir + "/grid.json";
  // scale 0 makes the noise weight identically zero: a bad spec at that point
  std::ofstream(grid) << R"({"parameters": [
      {"path": "weights.noise.tf.num", "mode": "scale", "values": [0, 1, 3]},
      {"path": "weights.disturbance.tf.den[1]", "values": [-0.9996]}]})";
  const std::string spec = std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json";
  const CmdResult a = Exec("sweep " + spec + " --grid " + grid + " --out " + dir + "/par --threads 2");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(Exec("sweep " + spec + " --grid " + grid + " --out " + dir + "/ser --threads 1").status, 0);
  const auto par = Lines(dir + "/par/sweep.jsonl"), ser = Lines(dir + "/ser/sweep.jsonl");
  ASSERT_EQ(par.size(), 3u);
  EXPECT_EQ(par, ser);
  EXPECT_EQ(par[0]["status"], "bad_spec");
  EXPECT_NE(par[0]["reason"].get<std::string>().find("weights.noise"), std::string::npos) << par[0];
  EXPECT_EQ(par[1]["status"], "ok");
  EXPECT_EQ(par[2]["status"], "ok");
  // more noise weight: less noise in the estimate and less bandwidth
  EXPECT_LT(par[2]["n_to_dhat_peak_db"].get<double>(), par[1]["n_to_dhat_peak_db"].get<double>());
  EXPECT_LT(par[2]["d_to_dhat_3db_hz"].get<double>(), par[1]["d_to_dhat_3db_hz"].get<double>());
  EXPECT_NEAR(par[1]["gamma"].get<double>(), 0.9528, 2e-4);  // the example itself
  EXPECT_TRUE(std::filesystem::exists(dir + "/par/pareto.svg"));
  ASSERT_EQ(Exec("sweep " + spec + " --grid " + grid + " --out " + dir + "/s1 --shard 1/2").status, 0);
  ASSERT_EQ(Exec("sweep " + spec + " --grid " + grid + " --out " + dir + "/s2 --shard 2/2").status, 0);
  std::vector<json> u = Lines(dir + "/s1/sweep.jsonl");
  for (const auto& l : Lines(dir + "/s2/sweep.jsonl")) u.push_back(l);
  std::sort(u.begin(), u.end(), [](const json& x, const json& y) { return x["index"] < y["index"]; });
  EXPECT_EQ(u, ser);
  EXPECT_EQ(Exec("sweep " + spec + " --grid " + grid + " --out " + dir + "/bad --shard 3/2").status, 2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad"));
}

}  // namespace
}  // namespace hinfdob::io
