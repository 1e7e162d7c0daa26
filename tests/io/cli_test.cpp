// End-to-end tests of the command line: exit codes, one-line errors, JSON reports.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct CmdResult {
  int status = -1;
  std::string out, err;
};

CmdResult Exec(const std::string& args) {
  const std::string err_file = ::testing::TempDir() + "/hinfdob_cli_err.txt";
  const std::string cmd = std::string(HINFDOB_BINARY) + " " + args + " 2>" + err_file;
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

const std::string kExample = std::string(HINFDOB_SOURCE_DIR) + "/examples/tailsitter_xc.json";

TEST(Cli, PlantOnExample) {
  const CmdResult r = Exec("plant " + kExample);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("order   9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("spectral radius 0.9996"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stable"), std::string::npos);
}

TEST(Cli, PlantJsonReport) {
  const CmdResult r = Exec("plant --json " + kExample);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("order").get<int>(), 9);
  EXPECT_EQ(j.at("poles").size(), 9u);
  EXPECT_EQ(j.at("baseline_poles").size(), 7u);
  EXPECT_TRUE(j.at("checks").at("baseline_stable").get<bool>());
  EXPECT_EQ(j.at("checks").at("rank_D21").get<int>(), 1);
  EXPECT_NEAR(j.at("spectral_radius").get<double>(), 0.9996, 1e-12);
}

TEST(Cli, BadSpecExitsTwoWithOneLine) {
  const std::string bad = ::testing::TempDir() + "/bad_spec.json";
  std::ofstream(bad) << R"({"name": "x", "sample_time": -1, "plant": {}, "baseline": {}, "weights": {}})";
  const CmdResult r = Exec("plant " + bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("sample_time: must be > 0"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, MissingFileAndUsageErrors) {
  EXPECT_EQ(Exec("plant /nonexistent/spec.json").status, 2);
  EXPECT_EQ(Exec("").status, 2);
  EXPECT_EQ(Exec("frobnicate").status, 2);
  EXPECT_EQ(Exec("plant --help").status, 0);
}

}  // namespace
