// Small canvas charting helpers shared by the pages (board.js, view.js): tick positions, tick
// labels, padded extents and framed axes. Plain JS, no libraries; the pages draw their own
// series so each can say in data-* attributes exactly what it drew.

export function niceTicks(lo, hi, count = 5) {
  const span = hi - lo;
  const raw = span / count;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
  const ticks = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push(t);
  return ticks;
}

export function formatTick(v) {
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a < 1e-4 || a >= 1e5) return v.toExponential(1);
  return String(Number(v.toPrecision(4)));
}

// [lo, hi] of `values` padded by 5 % (a flat series gets ±10 % of its value, or ±1).
export function extent(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!isFinite(lo)) return [0, 1];
  if (lo === hi) { const d = Math.abs(lo) * 0.1 || 1; return [lo - d, hi + d]; }
  const pad = (hi - lo) * 0.05;
  return [lo - pad, hi + pad];
}

// The frame, grid, ticks and labels of a chart in `box` ({left, top, width, height}) over the
// ranges xr and yr. `labels` = {x, y, title}; by default "step" and the canvas's data-unit and
// data-title.
export function drawAxes(ctx, box, xr, yr, canvas, labels = {}) {
  const { x: xLabel = "step", y: yLabel = canvas.dataset.unit, title = canvas.dataset.title } = labels;
  const { left, top, width, height } = box;
  ctx.strokeStyle = "#1d2330";
  ctx.lineWidth = 1;
  ctx.strokeRect(left, top, width, height);
  ctx.fillStyle = "#6b7280";
  ctx.font = "11px system-ui, sans-serif";
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const t of niceTicks(xr[0], xr[1])) {
    const x = left + ((t - xr[0]) / (xr[1] - xr[0])) * width;
    ctx.fillRect(x, top + height, 1, 4);
    ctx.fillText(formatTick(t), x, top + height + 6);
  }
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const t of niceTicks(yr[0], yr[1])) {
    const y = top + height - ((t - yr[0]) / (yr[1] - yr[0])) * height;
    ctx.fillStyle = "#eef0f3";
    ctx.fillRect(left + 1, y, width - 2, 1);
    ctx.fillStyle = "#6b7280";
    ctx.fillRect(left - 4, y, 4, 1);
    ctx.fillText(formatTick(t), left - 6, y);
  }
  ctx.fillStyle = "#1d2330";
  ctx.font = "12px system-ui, sans-serif";
  ctx.textAlign = "center";
  ctx.textBaseline = "bottom";
  if (xLabel) ctx.fillText(xLabel, left + width / 2, canvas.height - 4);
  if (yLabel) {
    ctx.save();
    ctx.translate(14, top + height / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textBaseline = "middle";
    ctx.fillText(yLabel, 0, 0);
    ctx.restore();
  }
  if (title) {
    ctx.font = "bold 13px system-ui, sans-serif";
    ctx.textAlign = "left";
    ctx.textBaseline = "top";
    ctx.fillText(title, left, 6);
  }
}
