// The example's report pages, and identify's on a simulated chirp log, in a real
// browser (headless Chromium): no console
// error, every chart drawn with a nonzero size, the headline numbers in the
// rendered page equal to the files', no network request; a screenshot of each
// page is kept in the build folder (tests/report_screenshots/) for review.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "chirp_log.h"
#include "cli_util.h"
#include "report_util.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using hinfdob::testing::Exec;
using hinfdob::testing::ExecCommand;
using hinfdob::testing::Slurp;

using hinfdob::testing::Scratch;
std::string Dir(const std::string& name) { return Scratch(name); }
std::string Example() { return hinfdob::testing::ExampleSpec(); }

/// $HINFDOB_CHROMIUM, else the first of Debian's headless shell and chromium on PATH ("" if none).
std::string Chromium() {
  if (const char* e = std::getenv("HINFDOB_CHROMIUM"); e && *e) return e;
  for (const char* c : {"chromium-headless-shell", "chromium", "chromium-browser", "google-chrome"}) {
    const auto r = ExecCommand(std::string("command -v ") + c);
    if (r.status == 0 && !r.out.empty()) return r.out.substr(0, r.out.find('\n'));
  }
  return "";
}

struct Rendered {
  int status = -1;
  std::string dom, console, net_log;
};

// One page load: the DOM after the scripts ran, the console (Chromium logs every
// console message and uncaught error as a CONSOLE line), and the network log.
Rendered Render(const std::string& chromium, const std::string& page, const std::string& work) {
  fs::create_directories(work);
  const std::string flags = " --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
                            " --disable-component-update --disable-sync --disable-extensions"
                            " --user-data-dir=" + work + "/profile --enable-logging=stderr --v=0"
                            " --virtual-time-budget=20000 --window-size=1200,1600";
  const auto r = ExecCommand(chromium + flags + " --log-net-log=" + work + "/net.json --dump-dom file://" +
                             fs::absolute(page).string());
  Rendered out;
  out.status = r.status;
  out.dom = r.out;
  std::smatch m;
  for (auto it = r.err.cbegin(); std::regex_search(it, r.err.cend(), m, std::regex("[^\n]*CONSOLE[^\n]*"));
       it = m.suffix().first)
    out.console += m.str() + "\n";
  out.net_log = Slurp(work + "/net.json");
  return out;
}

// Requests the page made: the net log's URLs of any scheme but file.
std::vector<std::string> Requests(const std::string& net_log) {
  std::vector<std::string> urls;
  static const std::regex url("\"url\":\"([a-zA-Z][a-zA-Z0-9+.-]*):[^\"]*\"");
  for (auto it = std::sregex_iterator(net_log.begin(), net_log.end(), url); it != std::sregex_iterator(); ++it)
    if ((*it)[1] != "file") urls.push_back((*it)[0]);
  return urls;
}

void Screenshot(const std::string& chromium, const std::string& page, const std::string& png, int height) {
  fs::create_directories(fs::path(png).parent_path());
  const std::string work = Dir("shot");
  fs::create_directories(work);
  ExecCommand(chromium + " --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
                         " --hide-scrollbars --user-data-dir=" + work + "/profile --virtual-time-budget=20000"
                         " --window-size=1200," + std::to_string(height) + " --screenshot=" + png + " file://" +
              fs::absolute(page).string());
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t i = 0; (i = s.find(what, i)) != std::string::npos; i += what.size()) ++n;
  return n;
}

// The checks of one page: `source` is the file its numbers come from.
void ExpectRendersClean(const std::string& chromium, const std::string& page, const json* source, const std::string& shot) {
  ASSERT_TRUE(fs::exists(page)) << page;
  const Rendered r = Render(chromium, page, Dir("chromium"));
  ASSERT_EQ(r.status, 0) << "chromium failed on " << page;
  EXPECT_EQ(r.console, "") << page << ": console output";
  EXPECT_NE(r.dom.find("<pre id=\"hinfdob-errors\" hidden=\"\"></pre>"), std::string::npos)
      << page << ": errors: " << r.dom.substr(r.dom.find("hinfdob-errors"), 400);
  EXPECT_TRUE(Requests(r.net_log).empty()) << page << ": " << Requests(r.net_log).front();
  // every chart placeholder drawn by dygraphs with a nonzero size
  const int charts = Count(r.dom, "class=\"chart\"");
  EXPECT_GT(charts, 0);
  std::smatch st;
  ASSERT_TRUE(std::regex_search(r.dom, st, std::regex("id=\"hinfdob-status\"[^>]*data-drawn=\"([0-9]+)\"[^>]*"
                                                      "data-charts=\"([0-9]+)\"[^>]*data-errors=\"([0-9]+)\"")))
      << "the page's script did not finish";
  EXPECT_EQ(std::stoi(st[1]), charts);
  EXPECT_EQ(std::stoi(st[2]), charts);
  EXPECT_EQ(std::stoi(st[3]), 0);
  const std::regex sized("class=\"chart\" data-width=\"([0-9]+)\" data-height=\"([0-9]+)\" data-rendered=\"1\"");
  int drawn = 0;
  for (auto it = std::sregex_iterator(r.dom.begin(), r.dom.end(), sized); it != std::sregex_iterator(); ++it) {
    EXPECT_GT(std::stoi((*it)[1]), 100);
    EXPECT_GT(std::stoi((*it)[2]), 100);
    ++drawn;
  }
  EXPECT_EQ(drawn, charts);
  EXPECT_GT(Count(r.dom, "<canvas"), charts) << "dygraphs draws each chart on canvases";
  // the numbers in the rendered page are the file's
  if (source) {
    const auto values = hinfdob::testing::PageValues(r.dom);
    EXPECT_GE(values.size(), 9u);
    for (const auto& v : values)
      EXPECT_EQ(hinfdob::testing::NumberPart(v.text), hinfdob::testing::ExpectedText(*source, v.pointer, v.digits))
          << page << " " << v.pointer;
  }
  const std::string png = std::string(HINFDOB_TEST_OUTPUT_DIR) + "/report_screenshots/" + shot + ".png";
  Screenshot(chromium, page, png, 2400);
  const std::string bytes = Slurp(png);
  ASSERT_GT(bytes.size(), 10000u) << png;
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

class Browser : public ::testing::Test {
 protected:
  void SetUp() override {
    chromium_ = Chromium();
    if (chromium_.empty())
      GTEST_SKIP() << "Chromium not found (Debian: chromium-headless-shell; `make test` installs it): the report "
                      "pages were not tested in a browser";
  }
  std::string chromium_;
};

TEST_F(Browser, DetectsConsoleErrorsAndRequests) {
  // the checks themselves: a page with an error and an outside image is caught
  const std::string d = Dir("browser_control");
  fs::create_directories(d);
  std::ofstream(d + "/bad.html") << "<html><body><script>console.error('boom')</script>"
                                    "<img src=\"http://192.0.2.1/x.png\"></body></html>";
  const Rendered r = Render(chromium_, d + "/bad.html", d + "/work");
  EXPECT_NE(r.console.find("boom"), std::string::npos);
  EXPECT_FALSE(Requests(r.net_log).empty());
}

TEST_F(Browser, SynthPageRendersClean) {
  const std::string d = Dir("browser_synth");
  ASSERT_EQ(Exec("synth " + Example() + " --out " + d).status, 0);
  const json r = json::parse(Slurp(d + "/result.json"));
  ExpectRendersClean(chromium_, d + "/report.html", &r, "synth");
}

TEST_F(Browser, SimulateRobustAndMergedPagesRenderClean) {
  const std::string s = Dir("browser_s"), sim = Dir("browser_sim"), rob = Dir("browser_rob");
  ASSERT_EQ(Exec("synth " + Example() + " --out " + s).status, 0);
  ASSERT_EQ(Exec("simulate " + Example() + " --result " + s + "/result.json --out " + sim).status, 0);
  ASSERT_EQ(Exec("robust " + s + "/result.json --out " + rob).status, 0);
  const json sj = json::parse(Slurp(sim + "/simulation.json")), rj = json::parse(Slurp(rob + "/robust.json"));
  ExpectRendersClean(chromium_, sim + "/report.html", &sj, "simulate");
  ExpectRendersClean(chromium_, rob + "/report.html", nullptr, "robust");
  const std::string merged = Dir("browser_merged") + ".html";
  ASSERT_EQ(Exec("report " + s + " " + sim + " " + rob + " --out " + merged).status, 0);
  ExpectRendersClean(chromium_, merged, nullptr, "merged");
}

TEST_F(Browser, IdentifyPageRendersClean) {
  const std::string d = Dir("browser_identify");
  fs::create_directories(d);
  const std::vector<uint8_t> b = hinfdob::testing::ChirpUlog(hinfdob::testing::SimulateChirp(15.0, 0.05, 0.005, 60.0));
  std::ofstream(d + "/chirp.ulg", std::ios::binary).write(reinterpret_cast<const char*>(b.data()),
                                                          static_cast<long>(b.size()));
  ASSERT_EQ(Exec("identify " + d + "/chirp.ulg --input vehicle_thrust_setpoint.xyz[0] --output "
                 "vehicle_local_position.vx --excitation vehicle_thrust_setpoint.chirp --sample-time 0.004 --out " +
                 d + "/id")
                .status,
            0);
  const json id = json::parse(Slurp(d + "/id/identified.json"));
  ExpectRendersClean(chromium_, d + "/id/report.html", &id, "identify");
}

TEST_F(Browser, SweepPageRendersCleanWithItsPointLabels) {
  const std::string d = Dir("browser_sweep"), grid = Dir("browser_grid") + ".json";
  std::ofstream(grid) << R"({"parameters": [{"path": "weights.noise.tf.num", "mode": "scale", "log_range": [0.5, 2, 3]}]})";
  ASSERT_EQ(Exec("sweep " + Example() + " --grid " + grid + " --out " + d + " --threads 2").status, 0);
  ExpectRendersClean(chromium_, d + "/report.html", nullptr, "sweep");
  const std::string page = Slurp(d + "/report.html");
  EXPECT_NE(page.find("\"#0: 0.5\""), std::string::npos) << "each point labelled with its weight scale";
}

}  // namespace
