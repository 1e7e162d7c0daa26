#include "io/report/plot.h"

#include <plplot/plplot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace hinfdob::io {

namespace {
// PLplot keeps global state per stream: one figure at a time in this process.
std::mutex g_plplot_mutex;

// palette: 0 background (white), 1 axes/text (black), 2 grid (light grey), 3.. series
const PLINT kR[] = {255, 0, 200, 31, 214, 44, 148, 255, 23, 140, 0};
const PLINT kG[] = {255, 0, 200, 119, 39, 160, 103, 127, 190, 86, 0};
const PLINT kB[] = {255, 0, 200, 180, 40, 44, 189, 14, 207, 75, 0};
constexpr int kSeriesColor0 = 3, kNumSeriesColors = 8;

/// Longer series are thinned to a min/max pair per bucket (the envelope, peaks
/// kept): at 1200 points a trace is finer than the 900 px it is drawn on.
constexpr size_t kMaxPlotPoints = 1200;
/// A log axis spanning fewer decades than this is widened to whole decades, so
/// that it carries at least two labelled ticks.
constexpr double kMinLogSpanDecades = 1.5;
/// Room around markers at the edges, as a fraction of the axis span.
constexpr double kMarkerPad = 0.04;
/// Width added to the page for the legend, right of the plots.
constexpr int kLegendPx = 340;

}  // namespace

void ThinEnvelope(std::vector<double>& x, std::vector<double>& y, size_t max_points) {
  if (x.size() <= max_points || max_points < 2) return;
  const size_t buckets = max_points / 2, n = x.size();
  std::vector<PLFLT> xo, yo;
  for (size_t b = 0; b < buckets; ++b) {
    const size_t i0 = b * n / buckets, i1 = (b + 1) * n / buckets;
    size_t lo = i0, hi = i0;
    for (size_t i = i0; i < i1; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    for (size_t i : {std::min(lo, hi), std::max(lo, hi)}) {
      xo.push_back(x[i]);
      yo.push_back(y[i]);
    }
  }
  x.swap(xo);
  y.swap(yo);
}

namespace {

// plpoin's codes of the symbols
PLINT SymbolCode(Symbol s) {
  switch (s) {
    case Symbol::kCircle: return 4;
    case Symbol::kCross: return 5;
    case Symbol::kPlus: return 2;
    case Symbol::kSquare: return 6;
    case Symbol::kAsterisk: break;
  }
  return 3;
}

PLINT SeriesColor(int c) { return kSeriesColor0 + ((c % kNumSeriesColors) + kNumSeriesColors) % kNumSeriesColors; }

bool Usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }
double T(double v, bool log) { return log ? std::log10(v) : v; }

/// An axis range in plotted coordinates (log10 for a log axis).
struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void Add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  bool ok() const { return lo <= hi; }
};

// Widens a one-point range, a short log range to whole decades, and pads for markers.
void Finish(Range& r, bool log, bool markers, bool fixed) {
  if (r.lo == r.hi) {
    const double pad = log ? 0.5 : std::max(1.0, std::abs(r.lo) * 0.1);
    r.lo -= pad, r.hi += pad;
  }
  if (fixed) return;
  if (log && r.hi - r.lo < kMinLogSpanDecades) {
    const double lo = std::floor(r.lo + 1e-9), hi = std::ceil(r.hi - 1e-9);
    r.lo = std::min(lo, r.lo), r.hi = std::max(hi, r.hi);
    if (r.hi - r.lo < 1.0) r.hi = r.lo + 1.0;
  }
  const double pad = (markers ? kMarkerPad : (log ? 0.0 : 0.06)) * (r.hi - r.lo);
  r.lo -= pad, r.hi += pad;
}

// PLplot's svg device writes every character as a numeric entity and every
// attribute on its own line; the file is rewritten with plain UTF-8 text and one
// line per element, so that it can be read, grepped and diffed.
std::string Utf8(unsigned cp) {
  std::string s;
  if (cp < 0x80) s += static_cast<char>(cp);
  else if (cp < 0x800) s += static_cast<char>(0xC0 | (cp >> 6)), s += static_cast<char>(0x80 | (cp & 0x3F));
  else if (cp < 0x10000)
    s += static_cast<char>(0xE0 | (cp >> 12)), s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)),
        s += static_cast<char>(0x80 | (cp & 0x3F));
  else
    s += static_cast<char>(0xF0 | (cp >> 18)), s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F)),
        s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)), s += static_cast<char>(0x80 | (cp & 0x3F));
  return s;
}

std::string Compact(const std::string& in) {
  std::string out;
  out.reserve(in.size() / 2);
  bool in_tag = false, space = false;
  for (size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (!in_tag && c == '&' && i + 3 < in.size() && in[i + 1] == '#') {
      const size_t end = in.find(';', i);
      if (end != std::string::npos && end - i < 12) {
        const bool hex = in[i + 2] == 'x' || in[i + 2] == 'X';
        const unsigned cp =
            static_cast<unsigned>(std::strtoul(in.substr(i + (hex ? 3 : 2), end - i - (hex ? 3 : 2)).c_str(), nullptr,
                                               hex ? 16 : 10));
        // '<' and '&' must stay escaped in XML text; '>' need not be
        if (cp == '<' || cp == '&') {
          out += cp == '<' ? "&lt;" : "&amp;";
          i = end;
          continue;
        }
        if (cp >= 0x20 && cp < 0x110000) {
          out += Utf8(cp);
          i = end;
          continue;
        }
      }
    }
    if (c == '<') in_tag = true;
    if (in_tag) {
      if (c == '\n' || c == ' ' || c == '\t' || c == '\r') {
        space = true;
        continue;
      }
      if (space && c != '>' && !(c == '/' && i + 1 < in.size() && in[i + 1] == '>')) out += ' ';
      space = false;
      out += c;
      if (c == '>') in_tag = false;
      continue;
    }
    if (c == '\n' || c == ' ' || c == '\t' || c == '\r') {
      // whitespace between elements: one newline; inside text (xml:space) kept
      if (!out.empty() && out.back() == '>') {
        size_t j = i;
        while (j < in.size() && (in[j] == '\n' || in[j] == ' ' || in[j] == '\t' || in[j] == '\r')) ++j;
        if (j < in.size() && in[j] == '<') {
          out += '\n';
          i = j - 1;
          continue;
        }
      }
    }
    out += c;
  }
  return out;
}

void CompactFile(const std::string& path) {
  std::string text;
  {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    text = ss.str();
  }
  std::ofstream o(path, std::ios::binary | std::ios::trunc);
  o << Compact(text);
  if (!o) throw std::runtime_error("cannot write " + path);
}
}  // namespace

const std::vector<std::string>& PaletteCss() {
  static const std::vector<std::string> css = [] {
    std::vector<std::string> v;
    for (int i = 0; i < kNumSeriesColors; ++i) {
      char b[8];
      std::snprintf(b, sizeof b, "#%02x%02x%02x", static_cast<unsigned>(kR[kSeriesColor0 + i]),
                    static_cast<unsigned>(kG[kSeriesColor0 + i]), static_cast<unsigned>(kB[kSeriesColor0 + i]));
      v.push_back(b);
    }
    return v;
  }();
  return css;
}

void WriteSvg(const Figure& fig, const std::string& path) {
  if (fig.panels.empty()) throw std::runtime_error("plot " + path + ": no panels");
  {  // PLplot reports an unwritable file by exiting; check first
    std::ofstream probe(path);
    if (!probe) throw std::runtime_error("cannot write " + path);
  }
  Range xr;
  bool markers = false, legend = false;
  for (const auto& p : fig.panels) {
    legend = legend || (p.legend && !p.series.empty());
    for (const auto& s : p.series) {
      markers |= s.markers;
      for (double x : s.x)
        if (Usable(x, fig.log_x)) xr.Add(T(x, fig.log_x));
    }
  }
  if (!xr.ok()) throw std::runtime_error("plot " + path + ": no finite x data");
  const Range data = xr;
  Finish(xr, fig.log_x, markers, false);
  if (!markers && !fig.log_x && data.lo < data.hi) xr = data;  // a time axis: no padding beyond the data

  std::lock_guard<std::mutex> lock(g_plplot_mutex);
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("svg");
  plsfnam(path.c_str());
  const int np = static_cast<int>(fig.panels.size());
  const int h = fig.height_px > 0 ? fig.height_px : 320 * np + 80;
  const int w = fig.width_px + (legend ? kLegendPx : 0);  // the legend sits to the right of the plots
  plspage(0, 0, w, h, 0, 0);
  plscmap0(kR, kG, kB, 11);
  plinit();
  plfontld(1);
  pladv(0);
  plschr(0, 0.8);
  const double top = np == 1 ? 0.9 : 0.93, bottom = np == 1 ? 0.15 : 0.08, gap = 0.06;
  const double ph = (top - bottom - gap * (np - 1)) / np;
  // room for the y label and tick labels on the left (in px), a little on the right
  const double left = 95.0 / w, right = (fig.width_px - 25.0) / w;
  for (int k = 0; k < np; ++k) {
    const Panel& p = fig.panels[k];
    const bool fixed = p.y_min < p.y_max;
    Range yr;
    bool pmarkers = false;
    for (const auto& s : p.series) {
      pmarkers |= s.markers;
      for (size_t i = 0; i < s.y.size() && i < s.x.size(); ++i)
        if (Usable(s.y[i], p.log_y) && Usable(s.x[i], fig.log_x)) yr.Add(T(s.y[i], p.log_y));
    }
    if (fixed) yr.lo = T(p.y_min, p.log_y), yr.hi = T(p.y_max, p.log_y);
    if (!yr.ok()) throw std::runtime_error("plot " + path + ": panel '" + p.y_label + "' has no finite data");
    Finish(yr, p.log_y, pmarkers, fixed);
    const double vy1 = top - k * (ph + gap), vy0 = vy1 - ph;
    if (fig.z_plane) {
      // equal scales: one range for both axes (the unit circle whole), a square viewport
      const double lo = std::min({xr.lo, yr.lo, -1.1}), hi = std::max({xr.hi, yr.hi, 1.1});
      xr.lo = yr.lo = lo, xr.hi = yr.hi = hi;
      plvpas(left, right, vy0, vy1, 1.0);
    } else {
      plvpor(left, right, vy0, vy1);
    }
    plwind(xr.lo, xr.hi, yr.lo, yr.hi);
    const double sx = xr.hi - xr.lo, sy = yr.hi - yr.lo;
    // grid first (light grey), then the box and labels (black)
    plcol0(2);
    plwidth(0.5);
    plbox(fig.log_x ? "gl" : "g", 0, 0, p.log_y ? "gl" : "g", 0, 0);
    plcol0(1);
    plwidth(1.0);
    const bool last = k == np - 1;
    const std::string xb = std::string("bcst") + (fig.log_x ? "l" : "") + (last ? "n" : "");
    const std::string yb = std::string("bcnstv") + (p.log_y ? "l" : "");
    plbox(xb.c_str(), 0, 0, yb.c_str(), 0, 0);
    pllab(last ? fig.x_label.c_str() : "", p.y_label.c_str(), k == 0 ? fig.title.c_str() : "");
    plschr(0, 0.65);
    if (fig.z_plane) {  // the unit circle
      std::vector<PLFLT> cx, cy;
      for (int i = 0; i <= 360; ++i) cx.push_back(std::cos(i * M_PI / 180)), cy.push_back(std::sin(i * M_PI / 180));
      plcol0(1);
      pllsty(3);
      plline(static_cast<PLINT>(cx.size()), cx.data(), cy.data());
      pllsty(1);
    }
    for (const Mark& m : p.y_marks) {
      if (!Usable(m.value, p.log_y)) continue;
      const double ym = T(m.value, p.log_y);
      if (ym < yr.lo || ym > yr.hi) continue;
      const PLFLT xs[2] = {xr.lo, xr.hi}, ys[2] = {ym, ym};
      plcol0(1);
      pllsty(3);
      plline(2, xs, ys);
      pllsty(1);
      if (!m.label.empty())
        plptex(xr.lo + 0.01 * sx, ym + (m.value >= 0 ? 0.015 : -0.05) * sy, 1.0, 0.0, 0.0, m.label.c_str());
    }
    for (const Mark& m : p.x_marks) {
      if (!Usable(m.value, fig.log_x)) continue;
      const double xm = T(m.value, fig.log_x);
      if (xm < xr.lo || xm > xr.hi) continue;
      const PLFLT xs[2] = {xm, xm}, ys[2] = {yr.lo, yr.hi};
      plcol0(1);
      pllsty(3);
      plline(2, xs, ys);
      pllsty(1);
      if (!m.label.empty() && k == 0) plptex(xm - 0.008 * sx, yr.hi - 0.03 * sy, 0.0, -1.0, 0.0, m.label.c_str());
    }
    std::vector<PLINT> opts, lcol, lsty, scol, snum;
    std::vector<PLFLT> lw, sscale;
    std::vector<const char*> text, sym;
    for (const auto& s : p.series) {
      std::vector<PLFLT> xs, ys;
      std::vector<const std::string*> labels;
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!Usable(s.x[i], fig.log_x) || !Usable(s.y[i], p.log_y)) continue;
        xs.push_back(T(s.x[i], fig.log_x));
        ys.push_back(std::clamp(T(s.y[i], p.log_y), yr.lo, yr.hi));
        labels.push_back(i < s.point_labels.size() ? &s.point_labels[i] : nullptr);
      }
      plcol0(SeriesColor(s.color));
      plwidth(1.6);
      if (s.markers) {
        plssym(0, 1.1);
        plpoin(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), SymbolCode(s.symbol));
        for (size_t i = 0; i < xs.size(); ++i)
          if (labels[i] && !labels[i]->empty())
            plptex(xs[i] + 0.012 * sx, ys[i] + 0.012 * sy, 1.0, 0.0, 0.0, labels[i]->c_str());
      } else {
        ThinEnvelope(xs, ys, kMaxPlotPoints);
        pllsty(s.dashed ? 2 : 1);
        plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
        pllsty(1);
      }
      opts.push_back(s.markers ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE);
      lcol.push_back(SeriesColor(s.color));
      lsty.push_back(s.dashed ? 2 : 1);
      lw.push_back(1.6);
      scol.push_back(SeriesColor(s.color));
      sscale.push_back(1.0);
      snum.push_back(1);
      text.push_back(s.label.c_str());
      sym.push_back(s.symbol == Symbol::kCircle ? "#(840)" : s.symbol == Symbol::kCross ? "#(846)"
                    : s.symbol == Symbol::kPlus ? "#(845)" : s.symbol == Symbol::kSquare ? "#(841)" : "#(728)");
    }
    for (const Note& n : p.notes) {
      if (!Usable(n.x, fig.log_x) || !Usable(n.y, p.log_y)) continue;
      const PLFLT x = T(n.x, fig.log_x), y = T(n.y, p.log_y);
      if (x < xr.lo || x > xr.hi || y < yr.lo || y > yr.hi) continue;
      plcol0(1);
      plssym(0, 1.0);
      plstring(1, &x, &y, "#(840)");
      // the text to the left of points in the right fifth, so that it stays inside
      const bool flip = n.left || x > xr.lo + 0.8 * sx;
      plptex(x + (flip ? -0.012 : 0.012) * sx, y + (n.above ? 0.02 : -0.055) * sy, 1.0, 0.0, flip ? 1.0 : 0.0,
             n.text.c_str());
    }
    plschr(0, 0.8);
    if (p.legend && !p.series.empty()) {
      PLFLT lwid, lhei;
      std::vector<PLINT> tcol(text.size(), 1);
      plcol0(1);
      pllegend(&lwid, &lhei, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
               PL_POSITION_RIGHT | PL_POSITION_OUTSIDE, 0.02, 0.0, 0.06, 0, 1, 1, 0, 0,
               static_cast<PLINT>(text.size()), opts.data(), 0.8, 0.7, 2.0, 0.0, tcol.data(), text.data(), nullptr,
               nullptr, nullptr, nullptr, lcol.data(), lsty.data(), lw.data(), scol.data(), sscale.data(),
               snum.data(), sym.data());
    }
  }
  plend1();
  CompactFile(path);
}

}  // namespace hinfdob::io
