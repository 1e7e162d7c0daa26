// Figures of the reports: one description, two renderers.
//
// A Figure is a column of panels sharing the x range; each panel has its own
// y label, optional log axes, grid, reference lines, labelled points and a legend
// of its series. WriteSvg draws it with PLplot's svg device (a static file for a
// document or a diff); io/report/html.h puts the same Figure into report.html,
// where dygraphs draws it with the same titles, labels, colours, dashes and
// marks. Colours are a fixed palette (index 0 = first series), so the same data
// gives the same file.
#pragma once

#include <string>
#include <vector>

namespace hinfdob::io {

/// A reference line at `value` (a y value in y_marks, an x value in x_marks),
/// drawn dotted and labelled with `label` when it is not empty (a y mark's label
/// sits above its line at a value >= 0, below it otherwise).
struct Mark {
  Mark(double v = 0.0, std::string l = "") : value(v), label(std::move(l)) {}
  double value;
  std::string label;
};

/// A labelled point (a margin, the -3 dB frequency): a symbol at (x, y) and its text.
struct Note {
  double x = 0.0, y = 0.0;
  std::string text;
  bool left = false;   ///< text to the left of the point (else to the right)
  bool above = false;  ///< text above the point (else below)
};

/// The symbol of a series drawn as points.
enum class Symbol { kAsterisk, kCircle, kCross, kPlus, kSquare };

struct Series {
  std::string label;
  std::vector<double> x, y;
  int color = 0;          ///< palette index 0..7
  bool dashed = false;
  bool markers = false;   ///< points instead of a line
  Symbol symbol = Symbol::kAsterisk;
  /// One label per point (empty: none): the SVG writes it beside the point, the
  /// report shows it in the hover read-out.
  std::vector<std::string> point_labels = {};
};

struct Panel {
  std::string y_label;
  std::vector<Series> series;
  bool legend = true;
  /// y range; equal values (the default) mean "fit the data".
  double y_min = 0.0, y_max = 0.0;
  /// Horizontal reference lines (e.g. -3 dB).
  std::vector<Mark> y_marks = {};
  /// Vertical reference lines (e.g. a crossover frequency).
  std::vector<Mark> x_marks = {};
  std::vector<Note> notes = {};
  bool log_y = false;  ///< log y axis (data must be > 0)
};

struct Figure {
  std::string title, x_label;
  bool log_x = false;
  std::vector<Panel> panels;
  int width_px = 900, height_px = 0;  ///< height 0: 320 px per panel + 80
  /// The figure's file stem and its id in report.html ("d_to_dhat").
  std::string id = "";
  /// A z-plane: equal x and y scales and the unit circle drawn.
  bool z_plane = false;
};

/// Thins a line to at most `max_points` points: the min and max of each bucket
/// (the envelope, peaks kept).
void ThinEnvelope(std::vector<double>& x, std::vector<double>& y, size_t max_points);

/// Names of the palette as CSS colours (#rrggbb), index 0 = series colour 0.
const std::vector<std::string>& PaletteCss();

/// Writes `fig` to `path` (SVG, text as plain UTF-8). Throws std::runtime_error if
/// PLplot cannot open the file or a panel has no finite data.
void WriteSvg(const Figure& fig, const std::string& path);

}  // namespace hinfdob::io
