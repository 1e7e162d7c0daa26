// report.html: one self-contained page per design (and per merge of folders).
//
// A Report is a list of sections (synth, simulate, robust, sweep), each with its
// facts (provenance), headline values, warnings, tables and figures. The page
// carries the whole Report as JSON in <script id="hinfdob-report"> (so it is a
// machine-readable record, and `hinfdob report` merges pages by reading it back),
// renders the text in HTML, and draws the figures with dygraphs, inlined from
// the system's libjs-dygraphs when the page is written: no network, no file
// beside it, and the repository carries no third-party code.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/report/plot.h"

namespace hinfdob::io {

/// A headline number: its text is `value` printed with `digits` significant
/// digits (%.*g), and `pointer` names where it came from (a JSON pointer into the
/// section's source file, e.g. "/margins/dob/phase_margin_deg" in result.json),
/// so that a test can compare the rendered text with the file.
struct ReportValue {
  std::string label;
  nlohmann::json value;  ///< a number, or null (shown as `missing`)
  std::string unit, pointer;
  int digits = 6;
  std::string missing = "none";
  std::string note = "";  ///< a word after the value ("stable", "certified")
};

/// Rows of values side by side (e.g. baseline and with DOB): `columns` names them.
struct ReportTable {
  std::string caption;
  std::vector<std::string> columns;  ///< the first names the row labels
  std::vector<std::vector<std::string>> rows;
};

struct ReportSection {
  std::string id, kind, title;  ///< kind: synth, simulate, robust, sweep
  std::string source;           ///< the file the values come from ("result.json")
  std::vector<std::pair<std::string, std::string>> facts;  ///< provenance: label, text
  std::vector<std::pair<std::string, std::vector<ReportValue>>> values;  ///< groups of headline values
  std::vector<std::string> warnings;
  std::vector<ReportTable> tables;
  std::vector<Figure> figures;
};

struct Report {
  std::string title;
  std::vector<ReportSection> sections;
};

/// The most points of one series in the page: longer series are thinned to a
/// min/max envelope (the CSV files beside the page keep every sample).
inline constexpr size_t kMaxReportPoints = 2400;
/// Significant digits of the figures' data in the page (the read-out shows them).
inline constexpr int kReportDataDigits = 7;

nlohmann::json ReportJson(const Report& r);
/// The inverse of ReportJson; std::runtime_error naming the key on a malformed document.
Report ReportFromJson(const nlohmann::json& j);

/// The page; `dygraphs_js`/`dygraphs_css` are inlined (empty: the page says that
/// the figures need libjs-dygraphs and shows the text only).
std::string RenderHtml(const Report& r, const std::string& dygraphs_js, const std::string& dygraphs_css);

/// dygraphs' files: $HINFDOB_DYGRAPHS_DIR, else Debian's /usr/share/javascript/dygraphs.
struct DygraphsFiles {
  std::string js, css, dir;
  bool found = false;
};
DygraphsFiles LoadDygraphs();

/// RenderHtml with LoadDygraphs(); `*missing_library` is set when the library was not found.
std::string ReportHtml(const Report& r, bool* missing_library = nullptr);

/// The Report embedded in a page written by ReportHtml; std::runtime_error
/// naming the file when it has none or it does not parse.
Report ReadReportHtml(const std::string& path);

/// The number as the page prints it (%.*g), "inf"/"-inf"/"nan" spelled out.
std::string FormatValue(double v, int digits);

}  // namespace hinfdob::io
