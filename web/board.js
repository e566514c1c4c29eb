// libvla training board (board.html, served by `vla board RUNS_DIR`; docs/board.md).
// Polls GET /v1/runs and, for the ticked runs, GET /v1/runs/metrics?run=NAME&since=N every 2 s,
// keeping what it already has (only new records come over the wire), and draws loss, validation
// loss, learning rate and throughput against step on <canvas>, one colour per run (two runs:
// both on the same axes), dashed lines where a stage begins. Plain JS, no libraries.
//
// For tests and scripts each canvas says what it drew: data-points = {"run": points plotted},
// data-boundaries = [{"run", "step", "stage"}] (where a later stage begins); window.vlaBoard
// has the same (points(key)).

import { drawAxes, extent } from "./chart.js";
import { pageApi } from "./page_api.js";

const POLL_MS = 2000;
const MAX_SELECTED = 2;
const COLOURS = ["#2563eb", "#ea580c"];
const CHART_KEYS = ["loss", "val_loss", "lr", "examples_per_s"];

const $ = (id) => document.getElementById(id);

// The token (when the board was started with --token) comes from the URL fragment "#token=…".
const { getJson } = pageApi("vla-board-token");

const state = {
  runs: [],          // from /v1/runs
  selected: [],      // run names, in the order ticked (their colours)
  touched: false,    // the user changed the selection: no more default pick
  data: new Map(),   // run name -> { generation, next, records, malformed }
  drawn: {},         // chart key -> { points: {run: n}, boundaries: [...] }
};

// Fetches the run's records it does not have yet, page by page; starts over when the file was
// rewritten (a new generation: a resumed run drops the lines after its checkpoint).
async function fetchRun(name) {
  let entry = state.data.get(name);
  if (!entry) {
    entry = { generation: null, next: 0, records: [], malformed: 0 };
    state.data.set(name, entry);
  }
  for (let page = 0; page < 1000; page++) {
    const q = new URLSearchParams({ run: name, since: String(entry.next) });
    const r = await getJson("/v1/runs/metrics?" + q.toString());
    if (entry.generation !== null && r.generation !== entry.generation) {
      entry.generation = r.generation;
      entry.next = 0;
      entry.records = [];
      continue;
    }
    entry.generation = r.generation;
    entry.records.push(...r.records);
    entry.next = r.next;
    entry.malformed = r.malformed;
    if (r.next >= r.total) break;
  }
}

function colourOf(name) {
  return COLOURS[state.selected.indexOf(name)] || "transparent";
}

function renderRuns(runsDir) {
  $("runs-dir").textContent = runsDir ? `(${runsDir})` : "";
  $("no-runs").hidden = state.runs.length > 0;
  const list = $("runs");
  list.replaceChildren();
  for (const run of state.runs) {
    const li = document.createElement("li");
    const label = document.createElement("label");
    const box = document.createElement("input");
    box.type = "checkbox";
    box.checked = state.selected.includes(run.name);
    box.dataset.run = run.name;
    box.addEventListener("change", () => toggle(run.name, box.checked));
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = colourOf(run.name);
    const name = document.createElement("span");
    name.className = "run-name";
    name.textContent = run.name;
    const info = document.createElement("span");
    info.className = "muted";
    const step = run.last_step === null ? "no step yet" : `step ${run.last_step}`;
    const stages = run.stages.filter((s) => s).join(" → ");
    info.textContent = `${run.points} lines · ${step}` + (stages ? ` · ${stages}` : "");
    label.append(box, swatch, name, info);
    if (run.malformed > 0) {
      const warn = document.createElement("span");
      warn.className = "warn";
      warn.textContent = `${run.malformed} malformed line${run.malformed === 1 ? "" : "s"} skipped`;
      label.append(warn);
    }
    li.append(label);
    list.append(li);
  }
}

function toggle(name, on) {
  state.touched = true;
  state.selected = state.selected.filter((n) => n !== name);
  if (on) {
    state.selected.push(name);
    while (state.selected.length > MAX_SELECTED) state.selected.shift();
  }
  refresh();
}

// ---- drawing -----------------------------------------------------------------------------

// Where each stage begins in a run: the first record of every new stage.
function boundaries(records) {
  const out = [];
  let last;
  for (const r of records) {
    if (r.stage !== last) { out.push({ step: r.step, stage: r.stage || "" }); last = r.stage; }
  }
  return out;
}

function drawChart(canvas) {
  const key = canvas.dataset.key;
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const box = { left: 64, top: 28, width: canvas.width - 80, height: canvas.height - 72 };
  const series = state.selected.map((name) => {
    const records = (state.data.get(name) || { records: [] }).records;
    const points = records.filter((r) => typeof r[key] === "number").map((r) => [r.step, r[key]]);
    return { name, colour: colourOf(name), points, bounds: boundaries(records) };
  });
  const drawn = { points: {}, boundaries: [] };
  for (const s of series) drawn.points[s.name] = s.points.length;
  const all = series.flatMap((s) => s.points);
  const xr = extent(series.flatMap((s) => s.bounds.map((b) => b.step)).concat(all.map((p) => p[0])));
  const yr = extent(all.map((p) => p[1]));
  drawAxes(ctx, box, xr, yr, canvas);
  const px = (x) => box.left + ((x - xr[0]) / (xr[1] - xr[0])) * box.width;
  const py = (y) => box.top + box.height - ((y - yr[0]) / (yr[1] - yr[0])) * box.height;
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.left, box.top, box.width, box.height);
  ctx.clip();
  ctx.font = "11px system-ui, sans-serif";
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  series.forEach((s, i) => {
    ctx.strokeStyle = s.colour;
    ctx.fillStyle = s.colour;
    ctx.setLineDash([4, 4]);
    s.bounds.forEach((b, j) => {
      // The first stage is named at the left edge; every later one gets its dashed line.
      const x = j === 0 ? box.left : Math.round(px(b.step)) + 0.5;
      if (j > 0) {
        drawn.boundaries.push({ run: s.name, step: b.step, stage: b.stage });
        ctx.beginPath(); ctx.moveTo(x, box.top); ctx.lineTo(x, box.top + box.height); ctx.stroke();
      }
      if (b.stage) ctx.fillText(b.stage, x + 3, box.top + 3 + 13 * i);
    });
    ctx.setLineDash([]);
    ctx.lineWidth = 2;
    ctx.beginPath();
    s.points.forEach(([x, y], j) => (j ? ctx.lineTo(px(x), py(y)) : ctx.moveTo(px(x), py(y))));
    ctx.stroke();
    if (s.points.length < 80) {
      for (const [x, y] of s.points) { ctx.beginPath(); ctx.arc(px(x), py(y), 2.5, 0, 2 * Math.PI); ctx.fill(); }
    }
  });
  ctx.restore();
  drawLegend(ctx, series, box, all.length === 0);
  canvas.dataset.points = JSON.stringify(drawn.points);
  canvas.dataset.boundaries = JSON.stringify(drawn.boundaries);
  state.drawn[key] = drawn;
}

function drawLegend(ctx, series, box, empty) {
  ctx.font = "12px system-ui, sans-serif";
  ctx.textBaseline = "top";
  ctx.textAlign = "right";
  let x = box.left + box.width;
  for (let i = series.length - 1; i >= 0; i--) {
    const s = series[i];
    const label = `${s.name} (${s.points.length})`;
    ctx.fillStyle = "#1d2330";
    ctx.fillText(label, x, 8);
    x -= ctx.measureText(label).width + 6;
    ctx.fillStyle = s.colour;
    ctx.fillRect(x - 12, 10, 12, 8);
    x -= 24;
  }
  if (empty) {
    ctx.fillStyle = "#6b7280";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(series.length ? "no points yet" : "tick a run", box.left + box.width / 2,
      box.top + box.height / 2);
  }
}

function drawAll() {
  for (const key of CHART_KEYS) drawChart($("chart-" + key));
}

// ---- polling -----------------------------------------------------------------------------

let polling = false;
let timer = null;

async function refresh() {
  if (polling) return;
  polling = true;
  clearTimeout(timer);
  try {
    const body = await getJson("/v1/runs");
    state.runs = body.runs;
    const names = new Set(state.runs.map((r) => r.name));
    state.selected = state.selected.filter((n) => names.has(n));
    if (!state.touched && state.selected.length === 0 && state.runs.length) {
      state.selected = [state.runs[0].name];
    }
    for (const name of state.selected) await fetchRun(name);
    renderRuns(body.runs_dir);
    drawAll();
    const pill = $("connection");
    pill.dataset.state = "live";
    pill.textContent = "live · " + new Date().toLocaleTimeString();
  } catch (e) {
    const pill = $("connection");
    pill.dataset.state = "stale";
    pill.textContent = "stale: " + e.message;
  } finally {
    polling = false;
    timer = setTimeout(refresh, POLL_MS);
  }
}

window.vlaBoard = {
  state,
  points: (key) => (state.drawn[key] || { points: {} }).points,
  select: (names) => { state.touched = true; state.selected = names.slice(-MAX_SELECTED); return refresh(); },
};

drawAll();
refresh();
