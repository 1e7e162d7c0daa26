// report.html without a browser: the page's record, its escaping, that it is
// self-contained and deterministic, its numbers against the files, `report`
// merging pages, and the SVGs' text and size.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "io/report/html.h"
#include "io/report/plot.h"
#include "report_util.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using hinfdob::testing::Exec;
using hinfdob::testing::ExecCommand;
using hinfdob::testing::Slurp;
namespace io = hinfdob::io;

using hinfdob::testing::Scratch;
std::string Dir(const std::string& name) { return Scratch(name); }
std::string Example() { return hinfdob::testing::ExampleSpec(); }

io::Report SampleReport() {
  io::Report r;
  r.title = "a </script><b>title</b> & more";
  io::ReportSection s;
  s.id = "synth", s.kind = "synth", s.title = "Design: x", s.source = "result.json";
  s.facts = {{"spec", "a \"quoted\" <file>.json"}};
  s.values = {{"group", {{"gamma", json(0.123456789012), "", "/gamma", 10}, {"none", json(nullptr), "Hz", "/x", 4}}}};
  s.warnings = {"[code] <script>alert(1)</script>"};
  s.tables = {{"caption", {"a", "b"}, {{"1", "2"}}}};
  io::Figure f{"title </script>", "x", true, {io::Panel{"y", {{"s", {1, 2, 3}, {1, NAN, 3}, 0, false, false}}}}, 900, 0};
  f.id = "f";
  f.panels[0].y_marks = {io::Mark(-3.0, "-3 dB")};
  f.panels[0].notes = {{2.0, 2.0, "a note"}};
  s.figures = {f};
  r.sections = {s};
  return r;
}

TEST(ReportPage, RecordRoundTripsThroughThePage) {
  const io::Report r = SampleReport();
  const json j = io::ReportJson(r);
  EXPECT_EQ(io::ReportJson(io::ReportFromJson(j)), j);
  const std::string dir = Dir("report_roundtrip");
  fs::create_directories(dir);
  const std::string page = dir + "/report.html";
  std::ofstream(page) << io::RenderHtml(r, "/* library */", "");
  EXPECT_EQ(io::ReportJson(io::ReadReportHtml(page)), j);
  // a NaN in the data is null in the record, not a number
  EXPECT_TRUE(j["sections"][0]["figures"][0]["panels"][0]["series"][0]["y"][1].is_null());
}

TEST(ReportPage, TextIsEscapedAndNothingClosesTheScripts) {
  const std::string html = io::RenderHtml(SampleReport(), "/* library */", "");
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("a &lt;/script&gt;&lt;b&gt;title"), std::string::npos);
  // the embedded record holds "</script>" only as "<\/script>"
  const size_t a = html.find("id=\"hinfdob-report\">");
  ASSERT_NE(a, std::string::npos);
  const size_t b = html.find("</script>", a);
  const std::string record = html.substr(a, b - a);
  EXPECT_EQ(record.find('<', 1), std::string::npos);
  EXPECT_NE(record.find("\\u003c/script>"), std::string::npos);
  // scripts: the error capture, the record, the library, the page's own
  size_t scripts = 0;
  for (size_t i = 0; (i = html.find("<script", i)) != std::string::npos; ++i) ++scripts;
  EXPECT_EQ(scripts, 4u);
}

TEST(ReportPage, WithoutTheLibraryThePageSaysSoAndKeepsTheValues) {
  const std::string html = io::RenderHtml(SampleReport(), "", "");
  EXPECT_NE(html.find("apt install libjs-dygraphs"), std::string::npos);
  EXPECT_NE(html.find(">0.123456789<"), std::string::npos);
}

TEST(ReportPage, LongSeriesAreThinnedToTheirEnvelope) {
  io::Figure f{"t", "time (s)", false, {io::Panel{"y", {}}}, 900, 0};
  io::Series s{"s", {}, {}, 0, false, false};
  for (int i = 0; i < 100000; ++i) s.x.push_back(i * 1e-3), s.y.push_back(std::sin(i * 1e-3) + (i == 54321 ? 5.0 : 0.0));
  f.panels[0].series = {s};
  io::Report r;
  r.title = "t";
  io::ReportSection sec;
  sec.id = "sim", sec.kind = "simulate", sec.title = "t";
  sec.figures = {f};
  r.sections = {sec};
  const json y = io::ReportJson(r)["sections"][0]["figures"][0]["panels"][0]["series"][0]["y"];
  EXPECT_LE(y.size(), io::kMaxReportPoints);
  double peak = -1e9;
  for (const auto& v : y) peak = std::max(peak, v.get<double>());
  EXPECT_NEAR(peak, std::sin(54.321) + 5.0, 1e-5);  // the spike survives the thinning
}

// The example's synth page: self-contained, deterministic, its numbers result.json's.
TEST(ReportPage, SynthPageIsSelfContainedDeterministicAndTellsResultJsonsNumbers) {
  const std::string a = Dir("report_synth_a"), b = Dir("report_synth_b");
  ASSERT_EQ(Exec("synth " + Example() + " --out " + a).status, 0);
  ASSERT_EQ(Exec("synth " + Example() + " --out " + b).status, 0);
  const std::string page = Slurp(a + "/report.html");
  ASSERT_FALSE(page.empty());
  EXPECT_EQ(page, Slurp(b + "/report.html")) << "the same spec gives the same page";
  // no file or address outside the page: no src/href attribute at all, no <link>, no @import
  EXPECT_FALSE(std::regex_search(page, std::regex("<[^>]+\\s(src|href)\\s*=", std::regex::icase)));
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("@import"), std::string::npos);
  EXPECT_EQ(page.find("sourceMappingURL"), std::string::npos);
  EXPECT_NE(page.find("Dygraph"), std::string::npos) << "dygraphs is inlined";
  // headline numbers equal result.json's
  const json r = json::parse(Slurp(a + "/result.json"));
  const auto values = hinfdob::testing::PageValues(page);
  ASSERT_GE(values.size(), 30u);
  bool gamma = false, bound = false, pm = false;
  for (const auto& v : values) {
    EXPECT_EQ(hinfdob::testing::NumberPart(v.text), hinfdob::testing::ExpectedText(r, v.pointer, v.digits))
        << v.pointer;
    gamma |= v.pointer == "/gamma", bound |= v.pointer == "/gamma_lower_bound",
        pm |= v.pointer == "/margins/dob/phase_margin_deg";
  }
  EXPECT_TRUE(gamma && bound && pm);
  // gamma to 10 significant digits, as the certificate carries them
  EXPECT_NE(page.find(">" + io::FormatValue(r["gamma"].get<double>(), 10) + "<"), std::string::npos);
  // provenance without a date: the spec's hash and the generator's version
  EXPECT_NE(page.find(r["provenance"]["spec_sha256"].get<std::string>()), std::string::npos);
  EXPECT_FALSE(std::regex_search(page, std::regex("20[0-9][0-9]-[01][0-9]-[0-3][0-9]")));
  // every figure of the design is in the page's record, with the SVG's title
  const io::Report rep = io::ReadReportHtml(a + "/report.html");
  ASSERT_EQ(rep.sections.size(), 1u);
  std::vector<std::string> ids;
  for (const auto& f : rep.sections[0].figures) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"d_to_dhat", "n_to_dhat", "loop_gain", "sensitivity", "dob", "gn_inv",
                                           "poles"}));
  for (const auto& f : rep.sections[0].figures) {
    const std::string svg = Slurp(a + "/plots/" + f.id + ".svg");
    EXPECT_NE(svg.find(f.title), std::string::npos) << f.id << ": the SVG and the page draw one figure";
  }
}

TEST(ReportPage, MissingLibraryIsSaidAndTheDesignStillWritten) {
  const std::string d = Dir("report_nolib");
  const auto r = ExecCommand("HINFDOB_DYGRAPHS_DIR=/nonexistent " + std::string(HINFDOB_BINARY) + " synth " + Example() +
                             " --out " + d);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("dygraphs not found"), std::string::npos);
  const std::string page = Slurp(d + "/report.html");
  EXPECT_NE(page.find("apt install libjs-dygraphs"), std::string::npos);
  EXPECT_EQ(page.find("Dygraph.prototype"), std::string::npos);
  EXPECT_TRUE(fs::exists(d + "/result.json"));
}

TEST(ReportPage, SvgTextIsPlainAndTheFilesSmall) {
  const std::string d = Dir("report_svg");
  ASSERT_EQ(Exec("synth " + Example() + " --out " + d).status, 0);
  for (const char* f : {"d_to_dhat", "loop_gain", "dob", "gn_inv", "n_to_dhat", "sensitivity", "poles"}) {
    const std::string svg = Slurp(d + "/plots/" + f + ".svg");
    ASSERT_FALSE(svg.empty()) << f;
    EXPECT_EQ(svg.find("&#x"), std::string::npos) << f << ": text as entities";
    EXPECT_LT(svg.size(), 250000u) << f;
  }
  const std::string dh = Slurp(d + "/plots/d_to_dhat.svg");
  EXPECT_NE(dh.find("-3 dB at 1.01 Hz"), std::string::npos);
  EXPECT_NE(dh.find("+-1 dB band"), std::string::npos);
  EXPECT_EQ(dh.find("-140"), std::string::npos) << "the magnitude axis stops 50 dB below the peak";
  // the hover simulation's traces (10^4 samples each, noisy) stay small too
  const std::string sim = Dir("report_svg_sim");
  ASSERT_EQ(Exec("simulate " + Example() + " --result " + d + "/result.json --out " + sim).status, 0);
  for (const char* f : {"position_error", "d_hat", "u_e"}) {
    const std::string svg = Slurp(sim + "/" + f + ".svg");
    ASSERT_FALSE(svg.empty()) << f;
    EXPECT_EQ(svg.find("&#x"), std::string::npos) << f;
    EXPECT_LT(svg.size(), 300000u) << f;
  }
  EXPECT_NE(Slurp(sim + "/d_hat.svg").find("force (units of u)"), std::string::npos) << "the d_hat axis has its unit";
  const std::string lg = Slurp(d + "/plots/loop_gain.svg");
  EXPECT_NE(lg.find("DOB PM 44.8 deg at 0.71 Hz, DM 175 ms"), std::string::npos);
  EXPECT_NE(lg.find("baseline GM 30.8 dB at 9.93 Hz"), std::string::npos);
  EXPECT_EQ(lg.find("Fig."), std::string::npos);
}

TEST(ReportMerge, MergesPagesWithUniqueIdsAndRefusesFoldersWithoutOne) {
  const std::string a = Dir("report_merge_a"), b = Dir("report_merge_b"), out = Dir("report_merge") + ".html";
  ASSERT_EQ(Exec("synth " + Example() + " --out " + a).status, 0);
  ASSERT_EQ(Exec("synth " + std::string(HINFDOB_SOURCE_DIR) + "/examples/quadrotor_vx.json --out " + b).status, 0);
  const auto r = Exec("report " + a + " " + b + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  const io::Report m = io::ReadReportHtml(out);
  ASSERT_EQ(m.sections.size(), 2u);
  EXPECT_EQ(m.sections[0].id, "synth");
  EXPECT_EQ(m.sections[1].id, "synth-2");
  EXPECT_EQ(m.title, "hinfdob report: tailsitter_xc, quadrotor_vx");
  EXPECT_EQ(io::ReportJson(m)["sections"][0], io::ReportJson(io::ReadReportHtml(a + "/report.html"))["sections"][0]);
  // a folder without a page: exit 2 naming it, nothing written
  const std::string empty = Dir("report_merge_empty"), out2 = Dir("report_merge2") + ".html";
  fs::create_directories(empty);
  const auto bad = Exec("report " + a + " " + empty + " --out " + out2);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find(empty + ": no report.html"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(out2));
  // a file that is not a report
  std::ofstream(empty + "/report.html") << "<html>hello</html>";
  const auto notpage = Exec("report " + empty + " --out " + out2);
  EXPECT_EQ(notpage.status, 2);
  EXPECT_NE(notpage.err.find("not a hinfdob report.html"), std::string::npos) << notpage.err;
  EXPECT_FALSE(fs::exists(out2));
}

}  // namespace
