// Plots with error bars: uPlot (vendored, web/package.json) draws points,
// lines, axes and legend; drawOverlays() adds the whiskers (y, and x where
// epsilon is measured) and an optional mean +- error band on its canvas.
(function (T) {
  'use strict';

  const {
    finite, fmt, el,
  } = T;

  // The range [lo, hi] of values +- errors, padded by 6 %; null when empty.
  function paddedRange(values, errs) {
    let lo = Infinity, hi = -Infinity;
    values.forEach((v, i) => {
      if (v === null || !finite(v)) return;
      const e = errs && finite(errs[i]) ? errs[i] : 0;
      lo = Math.min(lo, v - e);
      hi = Math.max(hi, v + e);
    });
    if (!finite(lo)) return null;
    const span = hi - lo || Math.abs(hi) * 0.02 || 1;
    return [lo - 0.06 * span, hi + 0.06 * span];
  }

  // Whiskers (y, and x where given) for every shown series, and an optional
  // horizontal band (mean +- err), on the plot's own canvas.
  function drawOverlays(u) {
    const o = u.tapsim;
    if (!o) return;
    const ctx = u.ctx;
    const px = uPlot.pxRatio || 1;
    ctx.save();
    ctx.beginPath();
    ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    ctx.clip();
    for (const band of o.bands || []) {
      if (!finite(band.mean)) continue;
      const y0 = u.valToPos(band.mean - band.err, band.scale, true);
      const y1 = u.valToPos(band.mean + band.err, band.scale, true);
      const ym = u.valToPos(band.mean, band.scale, true);
      ctx.fillStyle = band.fill;
      ctx.fillRect(u.bbox.left, Math.min(y0, y1), u.bbox.width, Math.abs(y1 - y0));
      ctx.strokeStyle = band.stroke;
      ctx.lineWidth = px;
      ctx.setLineDash([6 * px, 4 * px]);
      ctx.beginPath();
      ctx.moveTo(u.bbox.left, ym);
      ctx.lineTo(u.bbox.left + u.bbox.width, ym);
      ctx.stroke();
      ctx.setLineDash([]);
    }
    const cap = 4 * px;
    const xs = u.data[0];
    for (let si = 1; si < u.series.length; si++) {
      const s = u.series[si];
      const yerr = o.yerr && o.yerr[si - 1];
      if (!s.show || !yerr) continue;
      ctx.strokeStyle = o.colors[si - 1];
      ctx.lineWidth = 1.2 * px;
      ctx.beginPath();
      for (let i = 0; i < xs.length; i++) {
        const y = u.data[si][i];
        if (y === null || xs[i] === null) continue;
        const cx = u.valToPos(xs[i], 'x', true);
        const cy = u.valToPos(y, s.scale, true);
        const ey = yerr[i];
        if (ey > 0) {
          const a = u.valToPos(y - ey, s.scale, true), b = u.valToPos(y + ey, s.scale, true);
          ctx.moveTo(cx, a); ctx.lineTo(cx, b);
          ctx.moveTo(cx - cap, a); ctx.lineTo(cx + cap, a);
          ctx.moveTo(cx - cap, b); ctx.lineTo(cx + cap, b);
        }
        const ex = o.xerr && o.xerr[i];
        if (ex > 0) {
          const a = u.valToPos(xs[i] - ex, 'x', true), b = u.valToPos(xs[i] + ex, 'x', true);
          ctx.moveTo(a, cy); ctx.lineTo(b, cy);
          ctx.moveTo(a, cy - cap); ctx.lineTo(a, cy + cap);
          ctx.moveTo(b, cy - cap); ctx.lineTo(b, cy + cap);
        }
      }
      ctx.stroke();
    }
    ctx.restore();
  }

  // [lo, hi] around the positive values, a factor 1.6 wide on each side, for
  // a log scale; null when none is positive.
  function logRange(values) {
    const pos = values.filter((v) => v !== null && finite(v) && v > 0);
    if (pos.length === 0) return null;
    return [Math.min(...pos) / 1.6, Math.max(...pos) * 1.6];
  }

  // Draws (or redraws) the plot in `container`.
  //   spec: { x: {label, values, err?, integer?}, series: [{label, color, values, err?, scale?}],
  //           axes: {scaleKey: label}, bands?: [...], height?, logY? }
  // logY: the 'y' scale is logarithmic (values <= 0 are not drawn).
  // Sets container.dataset.points to the points of the first series.
  function drawPlot(container, spec) {
    if (container._plot) {
      container._plot.destroy();
      container._plot = null;
    }
    container.textContent = '';
    const order = spec.x.values.map((_, i) => i)
      .filter((i) => finite(spec.x.values[i]))
      .sort((a, b) => spec.x.values[a] - spec.x.values[b]);
    const pick = (arr) => order.map((i) => (arr && finite(arr[i]) ? arr[i] : null));
    const data = [order.map((i) => spec.x.values[i]), ...spec.series.map((s) => pick(s.values))];
    const points = data[1] ? data[1].filter((v) => v !== null).length : 0;
    container.dataset.points = String(points);
    if (points === 0) {
      container.append(el('p', { class: 'muted', text: spec.empty || 'No points yet.' }));
      return;
    }
    const scaleKeys = [...new Set(spec.series.map((s) => s.scale || 'y'))];
    const scales = { x: { time: false, range: () => paddedRange(data[0], pick(spec.x.err)) } };
    for (const key of scaleKeys) {
      const vals = [], errs = [];
      spec.series.forEach((s, si) => {
        if ((s.scale || 'y') !== key) return;
        data[si + 1].forEach((v, i) => { vals.push(v); errs.push(s.err ? pick(s.err)[i] : 0); });
      });
      for (const b of spec.bands || []) {
        if (b.scale === key) { vals.push(b.mean); errs.push(b.err); }
      }
      scales[key] = key === 'y' && spec.logY ?
        { distr: 3, log: 10, range: () => logRange(vals) || [0.1, 10] } :
        { range: () => paddedRange(vals, errs) || [0, 1] };
    }
    // x.integer: ticks at whole numbers only (arch sizes).
    const axes = [spec.x.integer ? { label: spec.x.label, incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000] } :
      { label: spec.x.label }];
    scaleKeys.forEach((key, k) => {
      axes.push({ scale: key, label: spec.axes[key], side: k === 0 ? 3 : 1, grid: { show: k === 0 }, size: 60 });
    });
    // Without a cursor over the plot the legend shows each series' last
    // plotted value (uPlot leaves it "–" until hovered); with one, the value
    // under it.
    const lastIdx = (arr) => {
      for (let i = arr.length - 1; i >= 0; i--) if (arr[i] !== null && finite(arr[i])) return i;
      return null;
    };
    const legendValue = (digits) => (u, v, si, idx) => {
      if (idx === null || idx === undefined) {
        const j = lastIdx(u.data[si === 0 ? 1 : si]);
        return j === null ? '–' : fmt(u.data[si][j], digits);
      }
      return v === null ? '–' : fmt(v, digits);
    };
    const width = Math.max(280, container.clientWidth || 600);
    const opts = {
      width,
      height: spec.height || 320,
      scales,
      axes,
      legend: { show: true },
      cursor: { points: { size: 8 } },
      series: [
        { label: spec.x.label, value: legendValue(4) },
        ...spec.series.map((s) => ({
          label: s.label,
          scale: s.scale || 'y',
          stroke: s.color,
          width: s.lineWidth === undefined ? 1 : s.lineWidth,
          spanGaps: false,
          points: { show: true, size: s.pointSize || 7, stroke: s.color, fill: s.color },
          value: legendValue(5),
        })),
      ],
      hooks: { draw: [drawOverlays] },
    };
    const u = new uPlot(opts, data, container);
    u.tapsim = {
      colors: spec.series.map((s) => s.color),
      yerr: spec.series.map((s) => (s.err ? pick(s.err) : null)),
      xerr: spec.x.err ? pick(spec.x.err) : null,
      bands: spec.bands || [],
    };
    u.redraw(false);
    container._plot = u;
  }

  function resizePlots() {
    for (const c of document.querySelectorAll('.plot')) {
      if (c._plot && c.clientWidth) c._plot.setSize({ width: c.clientWidth, height: c._plot.height });
    }
  }
  window.addEventListener('resize', () => requestAnimationFrame(resizePlots));

  Object.assign(T, { drawPlot });
})(window.tapsim = window.tapsim || {});
