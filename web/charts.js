// Small canvas charts for the lab: axes with ticks, units and labels, series told apart by colour,
// dash and marker, isolated points drawn, reference lines (a budget), a legend outside the plot,
// sharp at any devicePixelRatio, and a text alternative for screen readers. Written here rather
// than taken from a charting library: the lab has no bundler and needs four small charts (this
// file is about 7 KB; uPlot, the smallest candidate, is 47 KB minified).

const FONT = '12px system-ui, sans-serif';
const INK = '#1d2330';
const MUTED = '#4a5263'; // 7.5:1 on white

/** Matches a canvas's backing store to its CSS size times devicePixelRatio; returns the context
 * scaled to CSS pixels and the CSS size. */
export function fitCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, canvas.clientWidth);
  const h = Math.max(1, canvas.clientHeight);
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  ctx.font = FONT;
  ctx.textAlign = 'left';
  ctx.textBaseline = 'alphabetic';
  ctx.setLineDash([]);
  return { ctx, w, h };
}

/** About `n` round tick values covering [lo, hi]. */
export function ticks(lo, hi, n = 4) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((s) => s >= raw) || 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toFixed(10));
  return out;
}

function fmt(v) {
  if (Math.abs(v) >= 1000) return `${(v / 1000).toFixed(v % 1000 === 0 ? 0 : 1)}k`;
  return String(+v.toFixed(3));
}

function marker(ctx, kind, x, y) {
  ctx.beginPath();
  if (kind === 'square') ctx.rect(x - 3, y - 3, 6, 6);
  else if (kind === 'triangle') {
    ctx.moveTo(x, y - 4);
    ctx.lineTo(x + 4, y + 3);
    ctx.lineTo(x - 4, y + 3);
    ctx.closePath();
  } else ctx.arc(x, y, 3, 0, Math.PI * 2);
  ctx.fill();
}

function legend(ctx, items, x0, y, maxX) {
  let x = x0;
  for (const s of items) {
    const wText = ctx.measureText(s.label).width;
    if (x + 30 + wText > maxX && x > x0) {
      x = x0;
      y += 16;
    }
    ctx.strokeStyle = s.color;
    ctx.fillStyle = s.color;
    ctx.lineWidth = 2;
    ctx.setLineDash(s.dash || []);
    ctx.beginPath();
    ctx.moveTo(x, y - 4);
    ctx.lineTo(x + 18, y - 4);
    ctx.stroke();
    ctx.setLineDash([]);
    if (s.marker) marker(ctx, s.marker, x + 9, y - 4);
    ctx.fillStyle = INK;
    ctx.fillText(s.label, x + 24, y);
    x += 36 + wText;
  }
  return y;
}

/** The axis titles and the two axis lines of a chart with margins `m` on a w x h canvas. */
function axes(ctx, opts, m, w, h) {
  ctx.fillStyle = INK;
  if (opts.xLabel) ctx.fillText(opts.xLabel, m.l + (w - m.l - m.r) / 2, h - 4);
  if (opts.yLabel) {
    ctx.save();
    ctx.translate(12, m.t + (h - m.t - m.b) / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.fillText(opts.yLabel, 0, 0);
    ctx.restore();
  }
  ctx.strokeStyle = MUTED;
  ctx.beginPath();
  ctx.moveTo(m.l, m.t);
  ctx.lineTo(m.l, h - m.b);
  ctx.lineTo(w - m.r, h - m.b);
  ctx.stroke();
}

/**
 * A line chart. `series`: [{ label, color, dash, marker, points: [[x, y], ...] }] (NaN y: a gap;
 * a point with no neighbour is drawn as its marker). `opts`: { xLabel, yLabel, xMin, xMax, yMin,
 * yMax, refs: [{ y, label, color }], empty: the text shown while there are no points }. Returns a
 * one-sentence text alternative.
 */
export function lineChart(canvas, series, opts = {}) {
  const { ctx, w, h } = fitCanvas(canvas);
  const all = series.flatMap((s) => s.points).filter((p) => Number.isFinite(p[0]) && Number.isFinite(p[1]));
  const refs = (opts.refs || []).filter((r) => Number.isFinite(r.y));
  const xs = all.map((p) => p[0]);
  const ys = all.map((p) => p[1]).concat(refs.map((r) => r.y));
  const xMin = opts.xMin ?? Math.min(0, ...xs);
  const xMax = Math.max(opts.xMax ?? -Infinity, ...xs, xMin + 1);
  const yMin = opts.yMin ?? Math.min(0, ...ys);
  // At least one unit of span, so that a chart with no data yet has distinct ticks.
  const yMax = Math.max(opts.yMax ?? -Infinity, ...ys.map((v) => v * 1.05), yMin + 1);
  // Legend on top, outside the plot.
  ctx.textBaseline = 'alphabetic';
  const legendBottom = legend(ctx, series.concat(refs.map((r) => ({ label: r.label, color: r.color, dash: [2, 3] }))), 8, 14, w - 8);
  const m = { l: 50, r: 10, t: legendBottom + 8, b: 34 };
  const X = (x) => m.l + ((x - xMin) / (xMax - xMin)) * (w - m.l - m.r);
  const Y = (y) => h - m.b - ((y - yMin) / (yMax - yMin)) * (h - m.t - m.b);
  // Axes, ticks and labels.
  ctx.strokeStyle = '#c6cbd4';
  ctx.fillStyle = MUTED;
  ctx.lineWidth = 1;
  ctx.textAlign = 'right';
  for (const v of ticks(yMin, yMax)) {
    ctx.beginPath();
    ctx.moveTo(m.l, Y(v));
    ctx.lineTo(w - m.r, Y(v));
    ctx.stroke();
    ctx.fillText(fmt(v), m.l - 4, Y(v) + 4);
  }
  ctx.textAlign = 'center';
  for (const v of ticks(xMin, xMax, Math.max(2, Math.floor((w - m.l) / 70)))) {
    ctx.fillText(fmt(v), X(v), h - m.b + 15);
  }
  axes(ctx, opts, m, w, h);
  for (const r of refs) {
    ctx.strokeStyle = r.color;
    ctx.setLineDash([2, 3]);
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(m.l, Y(r.y));
    ctx.lineTo(w - m.r, Y(r.y));
    ctx.stroke();
    ctx.setLineDash([]);
  }
  if (!all.length && opts.empty) {
    ctx.fillStyle = MUTED;
    ctx.textAlign = 'center';
    ctx.fillText(opts.empty, m.l + (w - m.l - m.r) / 2, m.t + (h - m.t - m.b) / 2);
  }
  // Series.
  for (const s of series) {
    ctx.strokeStyle = s.color;
    ctx.fillStyle = s.color;
    ctx.lineWidth = 2;
    ctx.setLineDash(s.dash || []);
    const pts = s.points;
    const ok = (p) => p && Number.isFinite(p[0]) && Number.isFinite(p[1]);
    ctx.beginPath();
    let pen = false;
    for (const p of pts) {
      if (!ok(p)) {
        pen = false;
        continue;
      }
      if (pen) ctx.lineTo(X(p[0]), Y(p[1]));
      else ctx.moveTo(X(p[0]), Y(p[1]));
      pen = true;
    }
    ctx.stroke();
    ctx.setLineDash([]);
    const every = Math.max(1, Math.ceil(pts.length / 25));
    pts.forEach((p, i) => {
      const isolated = ok(p) && !ok(pts[i - 1]) && !ok(pts[i + 1]);
      if (ok(p) && (isolated || i % every === 0 || i === pts.length - 1)) marker(ctx, s.marker || 'circle', X(p[0]), Y(p[1]));
    });
  }
  canvas.dataset.points = String(Math.max(0, ...series.map((s) => s.points.filter(ok2).length)));
  const text = series
    .map((s) => {
      const last = [...s.points].reverse().find(ok2);
      return last ? `${s.label}: ${s.points.filter(ok2).length} points, last ${fmt(last[1])} at ${fmt(last[0])}` : `${s.label}: no data`;
    })
    .join('; ');
  canvas.setAttribute('aria-label', `${opts.title || 'chart'}. ${text}.`);
  return text;
}

function ok2(p) {
  return p && Number.isFinite(p[0]) && Number.isFinite(p[1]);
}

/**
 * A grouped bar chart. `series`: [{ label, color, pattern, counts }] over shared `labels`.
 * `opts`: { xLabel, yLabel, title }. Returns a text alternative.
 */
export function barChart(canvas, series, labels, opts = {}) {
  const { ctx, w, h } = fitCanvas(canvas);
  const legendBottom = legend(ctx, series.map((s) => ({ label: s.label, color: s.color, marker: s.marker })), 8, 14, w - 8);
  const m = { l: 40, r: 8, t: legendBottom + 10, b: 34 };
  const max = Math.max(1, ...series.flatMap((s) => s.counts));
  const Y = (v) => h - m.b - (v / max) * (h - m.t - m.b);
  ctx.strokeStyle = '#c6cbd4';
  ctx.fillStyle = MUTED;
  ctx.textAlign = 'right';
  for (const v of ticks(0, max).filter((v) => Number.isInteger(v))) {
    ctx.beginPath();
    ctx.moveTo(m.l, Y(v));
    ctx.lineTo(w - m.r, Y(v));
    ctx.stroke();
    ctx.fillText(String(v), m.l - 4, Y(v) + 4);
  }
  const bins = Math.max(1, labels.length);
  const bw = (w - m.l - m.r) / bins;
  ctx.textAlign = 'center';
  labels.forEach((l, i) => {
    ctx.fillStyle = MUTED;
    ctx.fillText(l, m.l + (i + 0.5) * bw, h - m.b + 15);
    series.forEach((s, k) => {
      const v = s.counts[i] || 0;
      const x = m.l + i * bw + 2 + (k * (bw - 4)) / series.length;
      const bwk = (bw - 4) / series.length - 1;
      ctx.fillStyle = s.color;
      ctx.fillRect(x, Y(v), bwk, Y(0) - Y(v));
      if (s.hatch && v > 0) {
        // Hatching tells the series apart without colour.
        ctx.save();
        ctx.beginPath();
        ctx.rect(x, Y(v), bwk, Y(0) - Y(v));
        ctx.clip();
        ctx.strokeStyle = '#ffffff';
        ctx.lineWidth = 1.5;
        // 45-degree lines the bar's whole height, so that a tall bar is hatched to its top.
        const tall = Y(0) - Y(v);
        for (let d = -tall; d < bwk; d += 6) {
          ctx.beginPath();
          ctx.moveTo(x + d, Y(0));
          ctx.lineTo(x + d + tall, Y(v));
          ctx.stroke();
        }
        ctx.restore();
      }
    });
  });
  axes(ctx, opts, m, w, h);
  const total = (s) => s.counts.reduce((a, b) => a + b, 0);
  canvas.dataset.bars = String(series.reduce((a, s) => a + total(s), 0));
  const text = series.map((s) => `${s.label}: ${labels.map((l, i) => `${l}: ${s.counts[i] || 0}`).join(', ')}`).join('; ');
  canvas.setAttribute('aria-label', `${opts.title || 'chart'}. ${text}.`);
  return text;
}
