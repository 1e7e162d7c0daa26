// hinfdob report: one page from the report.html of several output folders.
#include "io/cli/commands.h"

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "io/format/json_path.h"
#include "io/format/staged_dir.h"
#include "io/report/html.h"

namespace hinfdob::cli {

int RunReport(const std::vector<std::string>& dirs, const std::string& out_file, const std::string& title) {
  namespace fs = std::filesystem;
  if (dirs.empty()) throw io::InputError("report: give one or more output folders (of synth, simulate, robust, sweep)");
  std::vector<fs::path> inputs;
  std::vector<io::Report> pages;
  for (const std::string& d : dirs) {
    const fs::path page = fs::is_directory(d) ? fs::path(d) / "report.html" : fs::path(d);
    if (!fs::is_regular_file(page))
      throw io::InputError(d + ": no report.html (write it with synth, simulate, robust or sweep --out)");
    try {
      pages.push_back(io::ReadReportHtml(page.string()));
    } catch (const std::runtime_error& e) {
      throw io::InputError(e.what());
    }
    inputs.push_back(page);
  }
  io::CheckOutputFile(out_file, "--out", inputs);
  io::Report merged;
  std::set<std::string> ids, names;
  std::string joined;
  for (size_t k = 0; k < pages.size(); ++k)
    for (io::ReportSection s : pages[k].sections) {
      // section ids stay unique on the merged page (two designs: synth, synth-2)
      const std::string base = s.id;
      for (int n = 2; ids.count(s.id); ++n) s.id = base + "-" + std::to_string(n);
      ids.insert(s.id);
      const size_t colon = s.title.find(": ");
      const std::string name = colon == std::string::npos ? s.title : s.title.substr(colon + 2);
      if (names.insert(name).second) joined += (joined.empty() ? "" : ", ") + name;
      merged.sections.push_back(std::move(s));
    }
  merged.title = title.empty() ? "hinfdob report: " + joined : title;
  bool no_library = false;
  io::WriteFileAtomically(out_file, io::ReportHtml(merged, &no_library));
  int figures = 0;
  for (const auto& s : merged.sections) figures += static_cast<int>(s.figures.size());
  std::printf("wrote %s: %zu sections from %zu pages, %d figures%s\n", out_file.c_str(), merged.sections.size(),
              pages.size(), figures, no_library ? " (no figures drawn: dygraphs not found, apt install libjs-dygraphs)" : "");
  return kExitOk;
}

}  // namespace hinfdob::cli
