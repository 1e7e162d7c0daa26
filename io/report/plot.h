// Line and scatter plots as SVG files, drawn by PLplot's svg device.
//
// A Figure is a column of panels sharing the x range; each panel has its own
// y label, optional log-x axis, grid, and a legend of its series. Colours are a
// fixed palette (index 0 = first series), so the same data gives the same file.
#pragma once

#include <string>
#include <vector>

namespace hinfdob::io {

struct Series {
  std::string label;
  std::vector<double> x, y;
  int color = 0;          ///< palette index 0..7
  bool dashed = false;
  bool markers = false;   ///< points instead of a line
};

struct Panel {
  std::string y_label;
  std::vector<Series> series;
  bool legend = true;
  /// y range; equal values (the default) mean "fit the data".
  double y_min = 0.0, y_max = 0.0;
  /// Horizontal reference lines (e.g. -3 dB), drawn dotted.
  std::vector<double> y_marks;
  bool legend_bottom = false;  ///< legend in the lower right corner instead of the upper right
};

struct Figure {
  std::string title, x_label;
  bool log_x = false;
  std::vector<Panel> panels;
  int width_px = 900, height_px = 0;  ///< height 0: 320 px per panel + 80
};

/// Writes `fig` to `path` (SVG). Throws std::runtime_error if PLplot cannot open
/// the file or a panel has no finite data.
void WriteSvg(const Figure& fig, const std::string& path);

}  // namespace hinfdob::io
