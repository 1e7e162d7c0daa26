// The page's own script (a C++ raw string, included by io/report/html.cpp): it
// draws every figure of the embedded report with dygraphs, adds the marks, the
// labelled points, the unit circle, trace toggles and a shared zoom per figure,
// and records in #hinfdob-status how many charts were drawn.
R"JS(
(function () {
  'use strict';
  var status = document.getElementById('hinfdob-status');
  function fail(msg) {
    window.hinfdobErrors.push(String(msg));
    var el = document.getElementById('hinfdob-errors');
    el.textContent = window.hinfdobErrors.join('\n');
    el.hidden = false;
  }
  if (typeof Dygraph === 'undefined') {
    status.setAttribute('data-library', 'missing');
    return;
  }
  var report = JSON.parse(document.getElementById('hinfdob-report').textContent);
  var charts = 0, drawn = 0;

  // a log axis' tick: 0.004, 20 (dygraphs' default writes 4.00e-3)
  function tick(v) { return String(Number(v.toPrecision(2))); }

  function shape(ctx, sym, cx, cy, color, r) {
    ctx.save();
    ctx.strokeStyle = color;
    ctx.fillStyle = color;
    ctx.lineWidth = 1.4;
    ctx.beginPath();
    if (sym === 'circle') {
      ctx.arc(cx, cy, r + 1, 0, 2 * Math.PI);
    } else if (sym === 'cross' || sym === 'asterisk') {
      ctx.moveTo(cx - r, cy - r); ctx.lineTo(cx + r, cy + r);
      ctx.moveTo(cx - r, cy + r); ctx.lineTo(cx + r, cy - r);
      if (sym === 'asterisk') { ctx.moveTo(cx, cy - r - 1); ctx.lineTo(cx, cy + r + 1); }
    } else if (sym === 'plus') {
      ctx.moveTo(cx - r - 1, cy); ctx.lineTo(cx + r + 1, cy);
      ctx.moveTo(cx, cy - r - 1); ctx.lineTo(cx, cy + r + 1);
    } else {
      ctx.rect(cx - r, cy - r, 2 * r, 2 * r);
    }
    ctx.stroke();
    ctx.restore();
  }

  // One row per distinct x (a series with two points at one x, as a conjugate
  // pair has, gets a second row), null where a series has no point.
  function rows(panel) {
    var n = panel.series.length, out = [], labels = [], byX = {};
    panel.series.forEach(function (s, k) {
      for (var i = 0; i < s.x.length; ++i) {
        if (s.x[i] === null) continue;
        var key = String(s.x[i]), list = byX[key] || (byX[key] = []), row = null;
        for (var j = 0; j < list.length; ++j) if (out[list[j]][k + 1] === null) { row = list[j]; break; }
        if (row === null) {
          var r = [s.x[i]];
          for (var c = 0; c < n; ++c) r.push(null);
          out.push(r);
          labels.push([]);
          row = out.length - 1;
          list.push(row);
        }
        out[row][k + 1] = s.y[i];
        if (s.point_labels && s.point_labels[i]) labels[row].push(s.point_labels[i]);
      }
    });
    var order = out.map(function (_, i) { return i; });
    order.sort(function (a, b) { return out[a][0] - out[b][0] || a - b; });
    return { data: order.map(function (i) { return out[i]; }), labels: order.map(function (i) { return labels[i]; }) };
  }

  // dygraphs' toDomXCoord is linear; a log x axis needs toPercentXCoord
  function dom(g, area, x, y) {
    return [area.x + g.toPercentXCoord(x) * area.w, g.toDomYCoord(y)];
  }

  function underlay(fig, panel, first) {
    return function (ctx, area, g) {
      ctx.save();
      ctx.strokeStyle = '#444';
      ctx.fillStyle = '#222';
      ctx.font = '12px sans-serif';
      ctx.lineWidth = 1;
      ctx.setLineDash([3, 3]);
      if (fig.z_plane) {
        ctx.beginPath();
        for (var t = 0; t <= 360; ++t) {
          var p = dom(g, area, Math.cos(t * Math.PI / 180), Math.sin(t * Math.PI / 180));
          if (t === 0) ctx.moveTo(p[0], p[1]); else ctx.lineTo(p[0], p[1]);
        }
        ctx.stroke();
      }
      panel.y_marks.forEach(function (m) {
        var y = g.toDomYCoord(m.value);
        if (!(y >= area.y && y <= area.y + area.h)) return;
        ctx.beginPath(); ctx.moveTo(area.x, y); ctx.lineTo(area.x + area.w, y); ctx.stroke();
        if (m.label) ctx.fillText(m.label, area.x + 6, m.value >= 0 ? y - 4 : y + 13);
      });
      panel.x_marks.forEach(function (m) {
        var x = dom(g, area, m.value, 0)[0];
        if (!(x >= area.x && x <= area.x + area.w)) return;
        ctx.beginPath(); ctx.moveTo(x, area.y); ctx.lineTo(x, area.y + area.h); ctx.stroke();
        if (m.label && first) ctx.fillText(m.label, x + 4, area.y + 14);
      });
      ctx.setLineDash([]);
      panel.notes.forEach(function (n) {
        var p = dom(g, area, n.x, n.y);
        if (!(p[0] >= area.x && p[0] <= area.x + area.w && p[1] >= area.y && p[1] <= area.y + area.h)) return;
        ctx.beginPath(); ctx.arc(p[0], p[1], 4, 0, 2 * Math.PI); ctx.stroke();
        var w = ctx.measureText(n.text).width;
        var left = n.left || p[0] + 8 + w > area.x + area.w;
        ctx.fillText(n.text, left ? p[0] - 8 - w : p[0] + 8, n.above ? p[1] - 8 : p[1] + 16);
      });
      ctx.restore();
    };
  }

  document.querySelectorAll('.figure').forEach(function (box) {
    var fig = report.sections[+box.getAttribute('data-section')].figures[+box.getAttribute('data-figure')];
    var graphs = [], syncing = false;
    var toggles = box.querySelector('.toggles');
    var pointInfo = box.querySelector('.point');
    fig.panels.forEach(function (panel, p) {
      var div = box.querySelectorAll('.chart')[p];
      var rd = rows(panel);
      if (rd.data.length === 0) return;
      ++charts;
      var names = [], series = {}, colors = [];
      panel.series.forEach(function (s) {
        var name = s.label, k = 2;
        while (names.indexOf(name) >= 0) name = s.label + ' (' + (k++) + ')';
        names.push(name);
        colors.push(s.color);
        var o = { strokeWidth: s.markers ? 0 : 1.6, drawPoints: !!s.markers, pointSize: 4 };
        if (s.dashed) o.strokePattern = [7, 4];
        if (s.markers) {
          o.drawPointCallback = function (g, name, ctx, cx, cy, color) { shape(ctx, s.symbol, cx, cy, color, 4); };
          o.drawHighlightPointCallback = function (g, name, ctx, cx, cy, color) { shape(ctx, s.symbol, cx, cy, color, 6); };
        }
        series[name] = o;
      });
      var opts = {
        labels: ['x'].concat(names),
        colors: colors,
        series: series,
        connectSeparatedPoints: true,
        xlabel: p === fig.panels.length - 1 ? fig.x_label : '',
        ylabel: panel.y_label,
        logscale: !!panel.log_y,
        axes: { x: { logscale: !!fig.log_x }, y: {} },
        legend: 'follow',
        labelsSeparateLines: true,
        hideOverlayOnMouseOut: true,
        underlayCallback: underlay(fig, panel, p === 0),
        highlightCallback: function (e, x, pts, row) {
          var l = rd.labels[row];
          pointInfo.textContent = l && l.length ? 'point ' + l.join('; ') : '';
        },
        unhighlightCallback: function () { pointInfo.textContent = ''; },
        drawCallback: function (g, initial) {
          if (initial) {
            var r = g.graphDiv.getBoundingClientRect();
            div.setAttribute('data-width', Math.round(r.width));
            div.setAttribute('data-height', Math.round(r.height));
            div.setAttribute('data-rendered', g.graphDiv.querySelector('canvas') ? '1' : '0');
            ++drawn;
            status.setAttribute('data-drawn', drawn);
            return;
          }
          if (syncing) return;
          syncing = true;
          var range = g.xAxisRange();
          graphs.forEach(function (o) { if (o !== g) o.updateOptions({ dateWindow: range }); });
          syncing = false;
        }
      };
      if (fig.log_x) opts.axes.x.axisLabelFormatter = tick;
      if (panel.log_y) opts.axes.y.axisLabelFormatter = tick;
      if (panel.y_min < panel.y_max) opts.valueRange = [panel.y_min, panel.y_max];
      if (fig.z_plane) {
        var lo = -1.1, hi = 1.1;
        panel.series.forEach(function (s) {
          s.x.concat(s.y).forEach(function (v) { if (v !== null) { lo = Math.min(lo, v * 1.05); hi = Math.max(hi, v * 1.05); } });
        });
        opts.valueRange = [lo, hi];
        opts.dateWindow = [lo, hi];
      }
      try {
        graphs.push(new Dygraph(div, rd.data, opts));
      } catch (err) {
        fail('figure ' + fig.id + ': ' + err);
      }
    });
    // one toggle per trace name, for every panel of the figure
    var seen = [];
    fig.panels.forEach(function (panel) {
      panel.series.forEach(function (s) { if (seen.indexOf(s.label) < 0) seen.push(s.label); });
    });
    seen.forEach(function (label) {
      var id = box.id + '-t' + seen.indexOf(label);
      var span = document.createElement('label');
      var cb = document.createElement('input');
      cb.type = 'checkbox'; cb.checked = true; cb.id = id;
      cb.addEventListener('change', function () {
        fig.panels.forEach(function (panel, p) {
          var g = graphs[p];
          if (!g) return;
          panel.series.forEach(function (s, k) { if (s.label === label) g.setVisibility(k, cb.checked); });
        });
      });
      span.appendChild(cb);
      span.appendChild(document.createTextNode(' ' + label));
      toggles.appendChild(span);
    });
  });
  status.setAttribute('data-charts', charts);
  status.setAttribute('data-errors', window.hinfdobErrors.length);
  status.textContent = charts + ' charts';
})();
)JS"
