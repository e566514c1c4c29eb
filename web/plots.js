// Small canvas plots for the robot console (no library, no network): time series with a legend,
// gaps where a series has null, dashed overlays and a cursor line; and a histogram.
// Every plot writes what it drew into its canvas's data-* attributes — data-series: per series
// its label, point count, first / last point (in data units) and data-x-range — and keeps the
// full point lists in `drawn` (by canvas id), so tests can check the drawing against the data.

export const drawn = {};

function niceStep(span, count) {
  const raw = span / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
}

function ticks(lo, hi, count) {
  if (!(hi > lo)) return [lo];
  const step = niceStep(hi - lo, count);
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(t);
  return out;
}

function label(v) {
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a < 1e-3 || a >= 1e5) return v.toExponential(1);
  return String(Number(v.toPrecision(3)));
}

// [lo, hi] of every finite y in `series`, padded; a flat series gets a band around it.
function yExtent(series) {
  let lo = Infinity, hi = -Infinity;
  for (const s of series) {
    for (const p of s.points) {
      if (!p || !isFinite(p[1])) continue;
      lo = Math.min(lo, p[1]);
      hi = Math.max(hi, p[1]);
    }
  }
  if (!isFinite(lo)) return [-1, 1];
  if (lo === hi) { const d = Math.abs(lo) * 0.1 || 0.1; return [lo - d, hi + d]; }
  const pad = (hi - lo) * 0.08;
  return [lo - pad, hi + pad];
}

function frame(ctx, canvas, box, title, unit) {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.strokeStyle = "#dde1e7";
  ctx.lineWidth = 1;
  ctx.strokeRect(box.left + 0.5, box.top + 0.5, box.width, box.height);
  ctx.fillStyle = "#1d2330";
  ctx.font = "bold 12px system-ui, sans-serif";
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.fillText(unit ? `${title} [${unit}]` : title, box.left, 4);
}

// Draws `opts.series` ([{label, colour, points: [[x, y] | null, ...], dash?, width?, legend?}])
// over x in opts.xRange (default: the points' span), with opts.cursor (an x) as a vertical line.
export function drawTimePlot(canvas, opts) {
  const ctx = canvas.getContext("2d");
  const box = { left: 46, top: 22, width: canvas.width - 56, height: canvas.height - 42 };
  frame(ctx, canvas, box, opts.title, opts.unit);
  const series = opts.series || [];
  let [x0, x1] = opts.xRange || [Infinity, -Infinity];
  if (!opts.xRange) {
    for (const s of series) for (const p of s.points) if (p) { x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); }
  }
  if (!isFinite(x0)) { x0 = 0; x1 = 1; }
  if (x1 <= x0) x1 = x0 + 1;
  const [y0, y1] = opts.yRange || yExtent(series);
  const X = (x) => box.left + ((x - x0) / (x1 - x0)) * box.width;
  const Y = (y) => box.top + box.height - ((y - y0) / (y1 - y0)) * box.height;

  ctx.font = "10px system-ui, sans-serif";
  ctx.fillStyle = "#6b7280";
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const t of ticks(y0, y1, 4)) {
    ctx.fillStyle = "#f1f5f9";
    ctx.fillRect(box.left + 1, Y(t), box.width - 1, 1);
    ctx.fillStyle = "#6b7280";
    ctx.fillText(label(t), box.left - 4, Y(t));
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const t of ticks(x0, x1, 6)) ctx.fillText(label(t), X(t), box.top + box.height + 3);
  ctx.textAlign = "right";
  ctx.fillText(opts.xLabel || "s", box.left + box.width, box.top + box.height + 3);

  ctx.save();
  ctx.beginPath();
  ctx.rect(box.left, box.top, box.width, box.height);
  ctx.clip();
  for (const s of series) {
    ctx.strokeStyle = s.colour || "#2563eb";
    ctx.lineWidth = s.width || 1.5;
    ctx.setLineDash(s.dash || []);
    ctx.beginPath();
    let open = false;
    for (const p of s.points) {
      if (!p || !isFinite(p[1])) { open = false; continue; }
      if (open) ctx.lineTo(X(p[0]), Y(p[1])); else ctx.moveTo(X(p[0]), Y(p[1]));
      open = true;
    }
    ctx.stroke();
    if (s.dots) {
      ctx.fillStyle = s.colour || "#2563eb";
      for (const p of s.points) if (p) ctx.fillRect(X(p[0]) - 1.5, Y(p[1]) - 1.5, 3, 3);
    }
  }
  ctx.setLineDash([]);
  if (typeof opts.cursor === "number") {
    ctx.strokeStyle = "#dc2626";
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(X(opts.cursor), box.top);
    ctx.lineTo(X(opts.cursor), box.top + box.height);
    ctx.stroke();
  }
  ctx.restore();

  // Legend, right-aligned in the title row.
  let lx = canvas.width - 6;
  ctx.font = "11px system-ui, sans-serif";
  ctx.textBaseline = "top";
  ctx.textAlign = "right";
  for (const s of [...series].reverse()) {
    if (s.legend === false) continue;
    ctx.fillStyle = s.colour || "#2563eb";
    ctx.fillText(s.label, lx, 5);
    lx -= ctx.measureText(s.label).width + 6;
    ctx.fillRect(lx - 10, 10, 10, 2);
    lx -= 16;
  }

  const summary = series.map((s) => {
    const pts = s.points.filter((p) => p && isFinite(p[1]));
    return { label: s.label, n: pts.length, first: pts[0] || null, last: pts[pts.length - 1] || null };
  });
  canvas.dataset.title = opts.title;
  canvas.dataset.unit = opts.unit || "";
  canvas.dataset.series = JSON.stringify(summary);
  canvas.dataset.xRange = JSON.stringify([x0, x1]);
  canvas.dataset.cursor = typeof opts.cursor === "number" ? String(opts.cursor) : "";
  drawn[canvas.id] = series.map((s) => ({ label: s.label, points: s.points.filter((p) => p && isFinite(p[1])) }));
}

// A histogram of `values` in opts.bins bins over [min, max] of the values; data-counts has the
// bin counts, data-edges the bin edges.
export function drawHistogram(canvas, values, opts = {}) {
  const ctx = canvas.getContext("2d");
  const box = { left: 40, top: 22, width: canvas.width - 50, height: canvas.height - 42 };
  frame(ctx, canvas, box, opts.title || "histogram", opts.unit);
  const finite = values.filter((v) => isFinite(v));
  const bins = opts.bins || 20;
  let lo = Math.min(...finite), hi = Math.max(...finite);
  if (!finite.length) { lo = 0; hi = 1; }
  if (hi <= lo) { hi = lo + 1; }
  const counts = new Array(bins).fill(0);
  for (const v of finite) counts[Math.min(bins - 1, Math.floor(((v - lo) / (hi - lo)) * bins))] += 1;
  const top = Math.max(1, ...counts);
  const w = box.width / bins;
  ctx.fillStyle = opts.colour || "#7c3aed";
  counts.forEach((c, i) => {
    const h = (c / top) * box.height;
    ctx.fillRect(box.left + i * w + 1, box.top + box.height - h, Math.max(1, w - 2), h);
  });
  ctx.fillStyle = "#6b7280";
  ctx.font = "10px system-ui, sans-serif";
  ctx.textBaseline = "top";
  ctx.textAlign = "left";
  ctx.fillText(label(lo), box.left, box.top + box.height + 3);
  ctx.textAlign = "right";
  ctx.fillText(label(hi), box.left + box.width, box.top + box.height + 3);
  ctx.textBaseline = "middle";
  ctx.fillText(String(top), box.left - 4, box.top + 4);
  ctx.fillText("0", box.left - 4, box.top + box.height);
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  ctx.fillText(`${finite.length} samples`, box.left + box.width / 2, box.top + box.height + 3);
  canvas.dataset.counts = JSON.stringify(counts);
  canvas.dataset.edges = JSON.stringify([lo, hi]);
  canvas.dataset.samples = String(finite.length);
}
