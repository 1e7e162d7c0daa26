#include "io/report/html.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hinfdob::io {

namespace {
using nlohmann::json;

const char* const kPageScript =
#include "io/report/report_page.js.inc"
    ;

// The first script of the page: every error and console error or warning is kept
// in #hinfdob-errors, where a reader (and the browser test) sees it.
const char* const kErrorCapture = R"JS(
window.hinfdobErrors = [];
(function () {
  function keep(kind, args) {
    var msg = kind + ': ' + Array.prototype.map.call(args, String).join(' ');
    window.hinfdobErrors.push(msg);
    var el = document.getElementById('hinfdob-errors');
    if (el) { el.textContent = window.hinfdobErrors.join('\n'); el.hidden = false; }
  }
  var error = console.error, warn = console.warn;
  console.error = function () { keep('console.error', arguments); error.apply(console, arguments); };
  console.warn = function () { keep('console.warn', arguments); warn.apply(console, arguments); };
  window.addEventListener('error', function (e) { keep('error', [e.message + ' (line ' + e.lineno + ')']); });
})();
)JS";

const char* const kStyle = R"CSS(
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: #1d2328;
       margin: 0 auto; max-width: 1120px; padding: 12px 20px 40px; background: #fafbfc; }
h1 { font-size: 22px; margin: 10px 0 4px; }
h2 { font-size: 18px; margin: 28px 0 8px; padding-top: 10px; border-top: 2px solid #d0d7de; }
h3 { font-size: 15px; margin: 14px 0 6px; }
.facts { color: #57606a; font-size: 12.5px; margin: 0 0 10px; }
.facts span { margin-right: 16px; white-space: nowrap; }
.facts code { font-size: 11.5px; }
.groups { display: flex; flex-wrap: wrap; gap: 14px; align-items: flex-start; }
table { border-collapse: collapse; background: #fff; font-size: 13px; }
td, th { border: 1px solid #d0d7de; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f0f3f6; font-weight: 600; }
td.v { font-variant-numeric: tabular-nums; text-align: right; white-space: nowrap; }
caption { text-align: left; font-weight: 600; padding: 4px 0; }
.warnings { background: #fff8c5; border: 1px solid #d4a72c; padding: 6px 12px 6px 28px; margin: 10px 0; }
.warnings.none { background: #eefbea; border-color: #4ac26b; list-style: none; padding-left: 12px; }
.figure { background: #fff; border: 1px solid #d0d7de; border-radius: 6px; margin: 14px 0; padding: 8px 12px; }
.figure h3 { margin: 2px 0 4px; }
.chart { width: 100%; height: 250px; }
.figure.zplane .chart { width: 460px; height: 460px; }
.toggles label { margin-right: 14px; font-size: 12.5px; cursor: pointer; white-space: nowrap; }
.dygraph-legend { font-size: 12px; background: rgba(255, 255, 255, 0.92); border: 1px solid #d0d7de;
                  padding: 2px 6px; width: auto; white-space: nowrap; z-index: 10; }
.point { font-size: 12px; color: #0b5394; min-height: 16px; }
.hint { color: #6e7781; font-size: 12px; }
#hinfdob-errors { background: #ffebe9; border: 1px solid #cf222e; padding: 8px; white-space: pre-wrap; }
.nolib { background: #ffebe9; border: 1px solid #cf222e; padding: 8px; }
.dygraph-axis-label { font-size: 12px; }
.dygraph-label.dygraph-ylabel, .dygraph-label.dygraph-xlabel { font-size: 13px; }
)CSS";

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

// JSON inside <script> must not end the element or change how HTML parses it:
// every '<' is written "\u003c" (the same string in JSON).
std::string JsonScriptSafe(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    if (c == '<') o += "\\u003c";
    else o += c;
  }
  return o;
}

// Whether code can be inlined in <script> or <style> as it is: escaping it would
// change its regular expressions, so code that holds "</script" or "</style" is not inlined.
bool InlineSafe(const std::string& code) {
  std::string low = code;
  for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return low.find("</script") == std::string::npos && low.find("</style") == std::string::npos &&
         low.find("<!--") == std::string::npos;
}

double Round(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", kReportDataDigits, v);
  return std::strtod(b, nullptr);
}

json Numbers(const std::vector<double>& v, bool positive) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) && (!positive || x > 0) ? json(Round(x)) : json(nullptr));
  return a;
}

const char* SymbolName(Symbol s) {
  switch (s) {
    case Symbol::kCircle: return "circle";
    case Symbol::kCross: return "cross";
    case Symbol::kPlus: return "plus";
    case Symbol::kSquare: return "square";
    case Symbol::kAsterisk: break;
  }
  return "asterisk";
}
Symbol SymbolFrom(const std::string& s) {
  if (s == "circle") return Symbol::kCircle;
  if (s == "cross") return Symbol::kCross;
  if (s == "plus") return Symbol::kPlus;
  if (s == "square") return Symbol::kSquare;
  return Symbol::kAsterisk;
}

json MarksJson(const std::vector<Mark>& m) {
  json a = json::array();
  for (const auto& k : m)
    if (std::isfinite(k.value)) a.push_back({{"value", k.value}, {"label", k.label}});
  return a;
}

json FigureJson(const Figure& f) {
  json panels = json::array();
  const auto& palette = PaletteCss();
  for (const Panel& p : f.panels) {
    json series = json::array();
    for (const Series& s : p.series) {
      std::vector<double> x = s.x, y = s.y;
      std::vector<std::string> labels = s.point_labels;
      if (!s.markers && labels.empty()) ThinEnvelope(x, y, kMaxReportPoints);
      json js = {{"label", s.label},
                 {"color", palette[((s.color % palette.size()) + palette.size()) % palette.size()]},
                 {"palette_index", s.color},
                 {"dashed", s.dashed},
                 {"markers", s.markers},
                 {"symbol", SymbolName(s.symbol)},
                 {"x", Numbers(x, f.log_x)},
                 {"y", Numbers(y, p.log_y)}};
      if (!labels.empty()) js["point_labels"] = labels;
      series.push_back(js);
    }
    json notes = json::array();
    for (const Note& n : p.notes)
      if (std::isfinite(n.x) && std::isfinite(n.y))
        notes.push_back({{"x", n.x}, {"y", n.y}, {"text", n.text}, {"left", n.left}, {"above", n.above}});
    panels.push_back({{"y_label", p.y_label},
                      {"log_y", p.log_y},
                      {"legend", p.legend},
                      {"y_min", p.y_min},
                      {"y_max", p.y_max},
                      {"y_marks", MarksJson(p.y_marks)},
                      {"x_marks", MarksJson(p.x_marks)},
                      {"notes", notes},
                      {"series", series}});
  }
  return {{"id", f.id}, {"title", f.title}, {"x_label", f.x_label}, {"log_x", f.log_x}, {"z_plane", f.z_plane},
          {"width_px", f.width_px}, {"height_px", f.height_px}, {"panels", panels}};
}

std::vector<double> Doubles(const json& a) {
  std::vector<double> v;
  for (const auto& x : a) v.push_back(x.is_number() ? x.get<double>() : NAN);
  return v;
}

std::vector<Mark> MarksFrom(const json& a) {
  std::vector<Mark> m;
  for (const auto& k : a) m.push_back(Mark(k.at("value").get<double>(), k.value("label", "")));
  return m;
}

Figure FigureFrom(const json& j) {
  Figure f;
  f.id = j.at("id");
  f.title = j.at("title");
  f.x_label = j.at("x_label");
  f.log_x = j.at("log_x");
  f.z_plane = j.value("z_plane", false);
  f.width_px = j.value("width_px", 900);
  f.height_px = j.value("height_px", 0);
  for (const auto& jp : j.at("panels")) {
    Panel p{jp.at("y_label").get<std::string>(), {}};
    p.log_y = jp.value("log_y", false);
    p.legend = jp.value("legend", true);
    p.y_min = jp.value("y_min", 0.0), p.y_max = jp.value("y_max", 0.0);
    p.y_marks = MarksFrom(jp.at("y_marks"));
    p.x_marks = MarksFrom(jp.at("x_marks"));
    for (const auto& n : jp.at("notes"))
      p.notes.push_back({n.at("x"), n.at("y"), n.at("text"), n.value("left", false), n.value("above", false)});
    for (const auto& js : jp.at("series")) {
      Series s{js.at("label").get<std::string>(), Doubles(js.at("x")), Doubles(js.at("y")),
               js.value("palette_index", 0), js.value("dashed", false), js.value("markers", false)};
      s.symbol = SymbolFrom(js.value("symbol", "asterisk"));
      if (js.contains("point_labels")) s.point_labels = js["point_labels"].get<std::vector<std::string>>();
      p.series.push_back(std::move(s));
    }
    f.panels.push_back(std::move(p));
  }
  return f;
}

std::string ValueText(const ReportValue& v) {
  if (v.value.is_string()) return v.value.get<std::string>();
  if (v.value.is_boolean()) return v.value.get<bool>() ? "yes" : "no";
  if (!v.value.is_number()) return v.missing;
  return FormatValue(v.value.get<double>(), v.digits);
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// dygraphs' source ends with a source-map comment naming a file that is not
// inlined: dropped, so that no tool goes looking for it.
std::string WithoutSourceMap(std::string js) {
  const size_t at = js.rfind("//# sourceMappingURL=");
  if (at != std::string::npos) js.erase(at);
  const size_t css = js.rfind("/*# sourceMappingURL=");
  if (css != std::string::npos) js.erase(css);
  return js;
}
}  // namespace

std::string FormatValue(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-inf";
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

json ReportJson(const Report& r) {
  json sections = json::array();
  for (const auto& s : r.sections) {
    json facts = json::array(), groups = json::array(), tables = json::array(), figures = json::array();
    for (const auto& [k, v] : s.facts) facts.push_back({k, v});
    for (const auto& [name, values] : s.values) {
      json vs = json::array();
      for (const auto& v : values)
        vs.push_back({{"label", v.label}, {"value", v.value}, {"unit", v.unit}, {"pointer", v.pointer},
                      {"digits", v.digits}, {"missing", v.missing}, {"note", v.note}, {"text", ValueText(v)}});
      groups.push_back({{"name", name}, {"values", vs}});
    }
    for (const auto& t : s.tables) tables.push_back({{"caption", t.caption}, {"columns", t.columns}, {"rows", t.rows}});
    for (const auto& f : s.figures) figures.push_back(FigureJson(f));
    sections.push_back({{"id", s.id}, {"kind", s.kind}, {"title", s.title}, {"source", s.source},
                        {"facts", facts}, {"values", groups}, {"warnings", s.warnings}, {"tables", tables},
                        {"figures", figures}});
  }
  return {{"hinfdob_report", 1}, {"title", r.title}, {"sections", sections}};
}

Report ReportFromJson(const json& j) {
  if (!j.is_object() || !j.contains("hinfdob_report")) throw std::runtime_error("not a hinfdob report");
  Report r;
  try {
    r.title = j.at("title");
    for (const auto& js : j.at("sections")) {
      ReportSection s;
      s.id = js.at("id"), s.kind = js.at("kind"), s.title = js.at("title"), s.source = js.value("source", "");
      for (const auto& f : js.at("facts")) s.facts.push_back({f.at(0), f.at(1)});
      for (const auto& g : js.at("values")) {
        std::vector<ReportValue> vs;
        for (const auto& v : g.at("values"))
          vs.push_back({v.at("label"), v.at("value"), v.value("unit", ""), v.value("pointer", ""),
                        v.value("digits", 6), v.value("missing", "none"), v.value("note", "")});
        s.values.push_back({g.at("name"), vs});
      }
      s.warnings = js.at("warnings").get<std::vector<std::string>>();
      for (const auto& t : js.at("tables"))
        s.tables.push_back({t.at("caption"), t.at("columns").get<std::vector<std::string>>(),
                            t.at("rows").get<std::vector<std::vector<std::string>>>()});
      for (const auto& f : js.at("figures")) s.figures.push_back(FigureFrom(f));
      r.sections.push_back(std::move(s));
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("malformed report: ") + e.what());
  }
  return r;
}

std::string RenderHtml(const Report& r, const std::string& dygraphs_js, const std::string& dygraphs_css) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"generator\" content=\"hinfdob\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << Esc(r.title) << "</title>\n"
    << "<script>" << kErrorCapture << "</script>\n"
    << "<style>" << dygraphs_css << kStyle << "</style>\n</head>\n<body>\n"
    << "<h1>" << Esc(r.title) << "</h1>\n"
    << "<pre id=\"hinfdob-errors\" hidden></pre>\n";
  if (dygraphs_js.empty())
    o << "<p class=\"nolib\">The figures need dygraphs, which was not found when this page was written "
         "(Debian: <code>apt install libjs-dygraphs</code>, then run the command again). The values are below; "
         "the data of every figure is in the CSV files beside this page.</p>\n";
  else
    o << "<p class=\"hint\">Figures: drag to zoom (horizontally or vertically), shift-drag to pan, double-click to "
         "reset; the read-out follows the pointer; the boxes show or hide a trace in every panel of its figure.</p>\n";
  for (size_t si = 0; si < r.sections.size(); ++si) {
    const ReportSection& s = r.sections[si];
    o << "<section id=\"" << Esc(s.id) << "\" class=\"" << Esc(s.kind) << "\" data-source=\"" << Esc(s.source)
      << "\">\n<h2>" << Esc(s.title) << "</h2>\n";
    if (!s.facts.empty()) {
      o << "<p class=\"facts\">";
      for (const auto& [k, v] : s.facts) o << "<span>" << Esc(k) << ": <code>" << Esc(v) << "</code></span> ";
      o << "</p>\n";
    }
    if (!s.values.empty()) {
      o << "<div class=\"groups\">\n";
      for (const auto& [name, values] : s.values) {
        o << "<table class=\"values\"><caption>" << Esc(name) << "</caption>\n";
        for (const auto& v : values) {
          o << "<tr><th>" << Esc(v.label) << "</th><td class=\"v\"";
          if (!v.pointer.empty() && !v.value.is_null())
            o << " data-pointer=\"" << Esc(v.pointer) << "\" data-digits=\"" << v.digits << "\"";
          o << ">" << Esc(ValueText(v)) << (v.unit.empty() || !v.value.is_number() ? "" : "&nbsp;" + Esc(v.unit))
            << "</td><td>" << Esc(v.note) << "</td></tr>\n";
        }
        o << "</table>\n";
      }
      o << "</div>\n";
    }
    if (s.kind == "synth" || !s.warnings.empty()) {
      if (s.warnings.empty()) o << "<ul class=\"warnings none\"><li>no warnings</li></ul>\n";
      else {
        o << "<ul class=\"warnings\">";
        for (const auto& w : s.warnings) o << "<li>" << Esc(w) << "</li>";
        o << "</ul>\n";
      }
    }
    for (size_t fi = 0; fi < s.figures.size(); ++fi) {
      const Figure& f = s.figures[fi];
      const std::string id = "fig-" + s.id + "-" + (f.id.empty() ? std::to_string(fi) : f.id);
      o << "<div class=\"figure" << (f.z_plane ? " zplane" : "") << "\" id=\"" << Esc(id) << "\" data-section=\""
        << si << "\" data-figure=\"" << fi << "\">\n<h3>" << Esc(f.title) << "</h3>\n<div class=\"toggles\"></div>\n";
      for (size_t p = 0; p < f.panels.size(); ++p) o << "<div class=\"chart\"></div>\n";
      o << "<div class=\"point\"></div>\n</div>\n";
    }
    for (const auto& t : s.tables) {
      o << "<table class=\"data\"><caption>" << Esc(t.caption) << "</caption>\n<tr>";
      for (const auto& c : t.columns) o << "<th>" << Esc(c) << "</th>";
      o << "</tr>\n";
      for (const auto& row : t.rows) {
        o << "<tr>";
        for (size_t c = 0; c < row.size(); ++c) o << (c == 0 ? "<th>" : "<td class=\"v\">") << Esc(row[c]) << (c == 0 ? "</th>" : "</td>");
        o << "</tr>\n";
      }
      o << "</table>\n";
    }
    o << "</section>\n";
  }
  o << "<div id=\"hinfdob-status\" data-drawn=\"0\" hidden></div>\n";
  o << "<script type=\"application/json\" id=\"hinfdob-report\">" << JsonScriptSafe(ReportJson(r).dump()) << "</script>\n";
  if (!dygraphs_js.empty()) o << "<script>" << dygraphs_js << "</script>\n";
  o << "<script>" << kPageScript << "</script>\n</body>\n</html>\n";
  return o.str();
}

DygraphsFiles LoadDygraphs() {
  DygraphsFiles d;
  const char* env = std::getenv("HINFDOB_DYGRAPHS_DIR");
  d.dir = env && *env ? env : "/usr/share/javascript/dygraphs";
  d.js = ReadFile(d.dir + "/dygraph.min.js");
  d.css = ReadFile(d.dir + "/dygraph.min.css");
  d.found = !d.js.empty() && InlineSafe(d.js) && InlineSafe(d.css);
  d.js = WithoutSourceMap(d.js);
  d.css = WithoutSourceMap(d.css);
  return d;
}

std::string ReportHtml(const Report& r, bool* missing_library) {
  const DygraphsFiles d = LoadDygraphs();
  if (missing_library) *missing_library = !d.found;
  return RenderHtml(r, d.found ? d.js : "", d.found ? d.css : "");
}

Report ReadReportHtml(const std::string& path) {
  const std::string text = ReadFile(path);
  if (text.empty()) throw std::runtime_error(path + ": cannot read it (or it is empty)");
  const std::string open = "<script type=\"application/json\" id=\"hinfdob-report\">";
  const size_t a = text.find(open);
  const size_t b = a == std::string::npos ? a : text.find("</script>", a);
  if (a == std::string::npos || b == std::string::npos)
    throw std::runtime_error(path + ": not a hinfdob report.html (no embedded report)");
  try {
    return ReportFromJson(json::parse(text.substr(a + open.size(), b - a - open.size())));
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace hinfdob::io
