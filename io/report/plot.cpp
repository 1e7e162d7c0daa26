#include "io/report/plot.h"

#include <plplot/plplot.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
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
/// kept): a 10^4-sample noisy trace otherwise makes a 2 MB SVG of invisible detail.
constexpr size_t kMaxPlotPoints = 3000;

void Thin(std::vector<PLFLT>& x, std::vector<PLFLT>& y) {
  if (x.size() <= kMaxPlotPoints) return;
  const size_t buckets = kMaxPlotPoints / 2, n = x.size();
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

PLINT SeriesColor(int c) { return kSeriesColor0 + ((c % kNumSeriesColors) + kNumSeriesColors) % kNumSeriesColors; }

void Range(const Figure& f, double* x0, double* x1) {
  *x0 = INFINITY, *x1 = -INFINITY;
  for (const auto& p : f.panels)
    for (const auto& s : p.series)
      for (double x : s.x)
        if (std::isfinite(x) && (!f.log_x || x > 0)) *x0 = std::min(*x0, x), *x1 = std::max(*x1, x);
}
}  // namespace

void WriteSvg(const Figure& fig, const std::string& path) {
  if (fig.panels.empty()) throw std::runtime_error("plot " + path + ": no panels");
  {  // PLplot reports an unwritable file by exiting; check first
    std::ofstream probe(path);
    if (!probe) throw std::runtime_error("cannot write " + path);
  }
  double x0, x1;
  Range(fig, &x0, &x1);
  if (!(x0 <= x1)) throw std::runtime_error("plot " + path + ": no finite x data");
  if (x0 == x1) {  // one point: give it a range
    const double pad = fig.log_x ? 0.0 : std::max(1.0, std::abs(x0) * 0.1);
    if (fig.log_x) x0 /= 2, x1 *= 2;
    else x0 -= pad, x1 += pad;
  }
  bool markers = false;
  for (const auto& p : fig.panels)
    for (const auto& s : p.series) markers |= s.markers;
  if (markers && !fig.log_x) {  // room for the symbols at the edges
    const double pad = 0.03 * (x1 - x0);
    x0 -= pad, x1 += pad;
  }
  const auto tx = [&](double x) { return fig.log_x ? std::log10(x) : x; };

  std::lock_guard<std::mutex> lock(g_plplot_mutex);
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("svg");
  plsfnam(path.c_str());
  const int np = static_cast<int>(fig.panels.size());
  const int h = fig.height_px > 0 ? fig.height_px : 320 * np + 80;
  plspage(0, 0, fig.width_px, h, 0, 0);
  plscmap0(kR, kG, kB, 11);
  plinit();
  plfontld(1);
  pladv(0);
  plschr(0, 0.8);
  const double top = np == 1 ? 0.9 : 0.93, bottom = np == 1 ? 0.15 : 0.08, gap = 0.06;
  const double ph = (top - bottom - gap * (np - 1)) / np;
  for (int k = 0; k < np; ++k) {
    const Panel& p = fig.panels[k];
    double y0 = INFINITY, y1 = -INFINITY;
    for (const auto& s : p.series)
      for (size_t i = 0; i < s.y.size() && i < s.x.size(); ++i)
        if (std::isfinite(s.y[i]) && std::isfinite(s.x[i]) && (!fig.log_x || s.x[i] > 0))
          y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    if (p.y_min < p.y_max) y0 = p.y_min, y1 = p.y_max;
    if (!(y0 <= y1)) throw std::runtime_error("plot " + path + ": panel '" + p.y_label + "' has no finite data");
    const double pad = y1 > y0 ? 0.06 * (y1 - y0) : std::max(1.0, std::abs(y0) * 0.1);
    if (!(p.y_min < p.y_max)) y0 -= pad, y1 += pad;
    const double vy1 = top - k * (ph + gap), vy0 = vy1 - ph;
    plvpor(0.09, 0.97, vy0, vy1);
    plwind(tx(x0), tx(x1), y0, y1);
    // grid first (light grey), then the box and labels (black)
    plcol0(2);
    plwidth(0.5);
    plbox(fig.log_x ? "gl" : "g", 0, 0, "g", 0, 0);
    plcol0(1);
    plwidth(1.0);
    const bool last = k == np - 1;
    plbox(fig.log_x ? (last ? "bclnst" : "bclst") : (last ? "bcnst" : "bcst"), 0, 0, "bcnstv", 0, 0);
    pllab(last ? fig.x_label.c_str() : "", p.y_label.c_str(), k == 0 ? fig.title.c_str() : "");
    for (double ym : p.y_marks) {
      if (ym < y0 || ym > y1) continue;
      const PLFLT xs[2] = {tx(x0), tx(x1)}, ys[2] = {ym, ym};
      plcol0(1);
      pllsty(3);
      plline(2, xs, ys);
      pllsty(1);
    }
    std::vector<PLINT> opts, lcol, lsty, scol, snum;
    std::vector<PLFLT> lw, sscale;
    std::vector<const char*> text, sym;
    for (const auto& s : p.series) {
      std::vector<PLFLT> xs, ys;
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (fig.log_x && s.x[i] <= 0)) continue;
        xs.push_back(tx(s.x[i]));
        ys.push_back(std::clamp(s.y[i], y0, y1));
      }
      if (!s.markers) Thin(xs, ys);
      plcol0(SeriesColor(s.color));
      plwidth(1.6);
      if (s.markers) {
        plssym(0, 1.1);
        plstring(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), "#(728)");
      } else {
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
      sym.push_back("#(728)");
    }
    if (p.legend && !p.series.empty()) {
      PLFLT lwid, lhei;
      std::vector<PLINT> tcol(text.size(), 1);
      plcol0(1);
      pllegend(&lwid, &lhei, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
               (p.legend_bottom ? PL_POSITION_BOTTOM : PL_POSITION_TOP) | PL_POSITION_RIGHT |
               PL_POSITION_INSIDE, 0.01, 0.02, 0.08, 0, 1, 1, 0, 0, static_cast<PLINT>(text.size()), opts.data(),
               0.8, 0.8, 2.0, 0.0, tcol.data(), text.data(), nullptr, nullptr, nullptr, nullptr, lcol.data(),
               lsty.data(), lw.data(), scol.data(), sscale.data(), snum.data(), sym.data());
    }
  }
  plend1();
}

}  // namespace hinfdob::io
