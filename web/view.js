// libvla dataset viewer (view.html, served by `vla view DATASET_DIR`; docs/view.md).
// Lists the episodes (GET /v1/episodes); for the one picked (GET /v1/episode?index=N) shows every
// camera and the colour-mapped depth at the scrubbed step (GET /v1/episode/frame), plots state
// and actions per dimension against step with a cursor at that step, draws the sound's waveform
// and plays it (GET /v1/episode/audio.wav), and shows the annotations and metadata. A frame set
// (GET /v1/frames) is a grid filtered by category, action and instruction text; a QA set a table.
// Plain JS, no libraries; charts use chart.js (shared with the training board).
//
// For tests and scripts the page says what it drew: each camera <img> has data-camera and, once
// the picture for a step is shown, data-t; each plot canvas has data-length (steps) and
// data-points ({"dimension name": points}); the waveform canvas data-buckets and data-samples;
// episode rows data-index; frame items data-name and data-category. window.vlaView has the state.

import { drawAxes, extent } from "./chart.js";
import { pageApi } from "./page_api.js";

const PALETTE = ["#2563eb", "#ea580c", "#16a34a", "#9333ea", "#dc2626", "#0891b2", "#ca8a04",
  "#db2777", "#4b5563", "#65a30d"];
const $ = (id) => document.getElementById(id);

// The token (when the viewer was started with --token) comes from the URL fragment "#token=…".
const { token, getJson, getBlob } = pageApi("vla-view-token");
// <img src> cannot send a header: the token goes in the query (the server accepts ?token=).
const withToken = (path) => (token ? path + "&token=" + encodeURIComponent(token) : path);

const state = {
  dataset: null,
  episodes: [],   // summaries from /v1/episodes
  index: -1,      // the episode shown
  episode: null,  // its /v1/episode body
  t: 0,
  drawn: {},      // plot id -> { length, points }
};

function showError(id, message) {
  const el = $(id);
  el.textContent = message || "";
  el.hidden = !message;
}

function setConnection(online, text) {
  const pill = $("connection");
  pill.dataset.state = online ? "online" : "stale";
  pill.textContent = text;
}

// ---- episode list ------------------------------------------------------------------------

function cell(text, className) {
  const td = document.createElement("td");
  td.textContent = text;
  if (className) td.className = className;
  return td;
}

function renderEpisodes() {
  $("episodes-count").textContent = `(${state.episodes.length})`;
  const body = $("episodes").tBodies[0];
  body.replaceChildren();
  for (const e of state.episodes) {
    const tr = document.createElement("tr");
    tr.dataset.index = String(e.index);
    if (e.error) {
      tr.append(cell(String(e.index)), cell(e.error, "error"));
      tr.lastChild.colSpan = 7;
    } else {
      tr.append(cell(String(e.index)), cell(e.instruction), cell(String(e.length)),
        cell(e.success ? "success" : "failure", e.success ? "outcome-success" : "outcome-failure"),
        cell(String(e.seed)), cell(e.target),
        cell(e.cameras.join(", ") + (e.depth ? " + depth" : "")),
        cell(e.audio_samples > 0 ? "♪" : ""));
    }
    tr.classList.toggle("selected", e.index === state.index);
    tr.addEventListener("click", () => selectEpisode(e.index));
    body.append(tr);
  }
}

// ---- one episode ---------------------------------------------------------------------------

function frameUrl(camera, t) {
  const q = new URLSearchParams({ index: String(state.index), camera, t: String(t) });
  return "/v1/episode/frame?" + q.toString();
}

// Shows camera `img`'s picture at step t. Requests can finish out of order while scrubbing:
// only the newest one is shown, and data-t changes only once its picture is decoded.
async function loadFrame(img, t) {
  const seq = (img._seq = (img._seq || 0) + 1);
  try {
    const blob = await getBlob(frameUrl(img.dataset.camera, t));
    if (seq !== img._seq) return;
    const old = img.src;
    img.src = URL.createObjectURL(blob);
    await img.decode();
    if (seq !== img._seq) return;
    img.dataset.t = String(t);
    if (old.startsWith("blob:")) URL.revokeObjectURL(old);
    showError("episode-error", "");
  } catch (e) {
    if (seq === img._seq) showError("episode-error", e.message);
  }
}

function renderCameras(episode) {
  const box = $("cameras");
  box.replaceChildren();
  const views = episode.cameras.map((c) => ({ ...c, label: c.name }));
  if (episode.depth) views.push({ ...episode.depth, label: "depth (near: red, far: blue)" });
  for (const v of views) {
    const fig = document.createElement("figure");
    const img = document.createElement("img");
    img.className = "frame";
    img.dataset.camera = v.name;
    img.width = v.width;
    img.height = v.height;
    img.alt = v.name;
    const cap = document.createElement("figcaption");
    cap.textContent = `${v.label} · ${v.width}×${v.height}`;
    fig.append(img, cap);
    box.append(fig);
  }
}

const LEGEND_FONT = "12px system-ui, sans-serif";

// Legend entries "name = value at the cursor", laid out left to right and wrapped to the plot's
// width (dimension names can be long: "actions_ee_delta[3]").
function legendLayout(ctx, names, row, box) {
  ctx.font = LEGEND_FONT;
  const items = [];
  let x = box.left, line = 0;
  names.forEach((name, d) => {
    const v = row ? row[d] : undefined;
    const text = `${name}${typeof v === "number" ? " = " + Number(v.toPrecision(4)) : ""}`;
    const w = 16 + ctx.measureText(text).width + 14;
    if (x > box.left && x + w > box.left + box.width) { x = box.left; line++; }
    items.push({ text, x, y: 26 + line * 16 });
    x += w;
  });
  return { items, rows: names.length ? line + 1 : 0 };
}

// One line per dimension against step, a legend with the dimensions' names, and a cursor at
// the current step.
function drawSeries(canvas, series, t) {
  const { names, values } = series;
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const box = { left: 60, top: 0, width: canvas.width - 76, height: 0 };
  const legend = legendLayout(ctx, names, values[t], box);
  box.top = 28 + 16 * legend.rows;
  box.height = canvas.height - box.top - 40;
  const length = values.length;
  const xr = [0, Math.max(1, length - 1)];
  const yr = extent(values.flat());
  drawAxes(ctx, box, xr, yr, canvas, { x: "step", y: canvas.dataset.unit || "", title: canvas.dataset.title });
  const px = (x) => box.left + ((x - xr[0]) / (xr[1] - xr[0])) * box.width;
  const py = (y) => box.top + box.height - ((y - yr[0]) / (yr[1] - yr[0])) * box.height;
  const points = {};
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.left, box.top, box.width, box.height);
  ctx.clip();
  names.forEach((name, d) => {
    ctx.strokeStyle = PALETTE[d % PALETTE.length];
    ctx.lineWidth = 1.6;
    ctx.beginPath();
    let n = 0;
    values.forEach((row, i) => {
      const v = row[d];
      if (typeof v !== "number") return;
      if (n++ === 0) ctx.moveTo(px(i), py(v)); else ctx.lineTo(px(i), py(v));
    });
    ctx.stroke();
    points[name] = n;
  });
  ctx.strokeStyle = "#111827";
  ctx.setLineDash([3, 3]);
  ctx.beginPath();
  ctx.moveTo(Math.round(px(t)) + 0.5, box.top);
  ctx.lineTo(Math.round(px(t)) + 0.5, box.top + box.height);
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.restore();
  ctx.font = LEGEND_FONT;
  ctx.textBaseline = "top";
  ctx.textAlign = "left";
  legend.items.forEach(({ text, x, y }, d) => {
    ctx.fillStyle = PALETTE[d % PALETTE.length];
    ctx.fillRect(x, y + 2, 12, 8);
    ctx.fillStyle = "#1d2330";
    ctx.fillText(text, x + 16, y);
  });
  canvas.dataset.length = String(length);
  canvas.dataset.points = JSON.stringify(points);
  state.drawn[canvas.id] = { length, points };
}

// The plotted spaces of an episode: state, actions, every extra action space.
function plotSpaces(episode) {
  const spaces = [{ id: "plot-state", title: "state", series: episode.state },
                  { id: "plot-actions", title: `actions (${episode.action_interface})`, series: episode.actions }];
  for (const [name, series] of Object.entries(episode.extra_actions)) {
    spaces.push({ id: "plot-" + name, title: name, series });
  }
  return spaces.filter((s) => s.series.values.length > 0);
}

function renderPlots(episode) {
  const box = $("plots");
  box.replaceChildren();
  for (const s of plotSpaces(episode)) {
    const canvas = document.createElement("canvas");
    canvas.id = s.id;
    canvas.className = "plot";
    canvas.width = 640;
    canvas.height = 260;
    canvas.dataset.title = s.title;
    box.append(canvas);
  }
}

function drawPlots() {
  if (!state.episode) return;
  for (const s of plotSpaces(state.episode)) drawSeries($(s.id), s.series, state.t);
}

function drawWaveform(audio, playheadS) {
  const canvas = $("waveform");
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const mid = canvas.height / 2, scale = canvas.height / 2 - 4;
  ctx.fillStyle = "#f8f9fb";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = "#eef0f3";
  ctx.fillRect(0, mid, canvas.width, 1);
  ctx.strokeStyle = "#2563eb";
  ctx.lineWidth = 1;
  const n = audio.peaks.length;
  ctx.beginPath();
  audio.peaks.forEach(([lo, hi], i) => {
    const x = Math.floor((i / n) * canvas.width) + 0.5;
    ctx.moveTo(x, mid - hi * scale);
    ctx.lineTo(x, mid - lo * scale + 1);
  });
  ctx.stroke();
  if (playheadS > 0) {
    const x = (playheadS / audio.duration_s) * canvas.width;
    ctx.fillStyle = "#dc2626";
    ctx.fillRect(x, 0, 2, canvas.height);
  }
  canvas.dataset.buckets = String(n);
  canvas.dataset.samples = String(audio.samples);
}

// The <audio> element loads the WAV itself (the server's Content-Security-Policy allows media
// from 'self' only, not blob: URLs), with the token in the query when there is one.
function renderSound(episode) {
  const audioEl = $("audio");
  audioEl.pause();
  audioEl.removeAttribute("src");
  $("sound").hidden = !episode.audio;
  if (!episode.audio) { audioEl.load(); return; }
  const a = episode.audio;
  drawWaveform(a, 0);
  $("sound-info").textContent = `${a.duration_s.toFixed(2)} s · ${a.sample_rate_hz} Hz · ${a.samples} samples`;
  audioEl.preload = "metadata";
  audioEl.src = withToken("/v1/episode/audio.wav?index=" + episode.index);
  audioEl.dataset.index = String(episode.index);
}

function annotationValue(v) {
  if (Array.isArray(v)) {
    const ul = document.createElement("ul");
    for (const item of v) {
      const li = document.createElement("li");
      if (item && typeof item === "object") {
        const q = item.q ?? item.question, a = item.a ?? item.answer;
        li.textContent = q !== undefined ? `${q} → ${a}` : JSON.stringify(item);
      } else {
        li.textContent = String(item);
      }
      ul.append(li);
    }
    return ul;
  }
  const span = document.createElement("span");
  span.textContent = v && typeof v === "object" ? JSON.stringify(v) : String(v);
  return span;
}

function renderAnnotations(episode) {
  const a = episode.annotations;
  $("annotations-box").hidden = a === null;
  const box = $("annotations");
  box.replaceChildren();
  if (a === null) return;
  if (typeof a !== "object" || Array.isArray(a)) { box.append(annotationValue(a)); return; }
  const dl = document.createElement("dl");
  for (const [key, value] of Object.entries(a)) {
    const dt = document.createElement("dt");
    dt.textContent = key;
    const dd = document.createElement("dd");
    dd.dataset.key = key;
    dd.append(annotationValue(value));
    dl.append(dt, dd);
  }
  box.append(dl);
}

function setStep(t) {
  const e = state.episode;
  if (!e) return;
  t = Math.max(0, Math.min(e.length - 1, Math.round(t)));
  state.t = t;
  $("scrubber").value = String(t);
  const time = e.timestamps ? ` · ${e.timestamps[t].toFixed(2)} s` : "";
  const text = e.action_texts.length ? ` · ${e.action_texts[t]}` : "";
  $("step-label").textContent = `step ${t} / ${e.length - 1}${time}${text}`;
  for (const img of document.querySelectorAll("#cameras img")) loadFrame(img, t);
  drawPlots();
  // The step's moment on the waveform (when the steps have times and nothing is playing).
  if (e.audio && e.timestamps && $("audio").paused) drawWaveform(e.audio, e.timestamps[t]);
}

async function selectEpisode(index) {
  state.index = index;
  renderEpisodes();
  $("episode").hidden = false;
  try {
    const e = await getJson("/v1/episode?index=" + index);
    if (state.index !== index) return;
    state.episode = e;
    showError("episode-error", "");
    $("episode-title").textContent = `Episode ${index}: “${e.instruction}” · ${e.success ? "success" : "failure"} · ` +
      `target ${e.target} · seed ${e.seed} · ${e.length} steps`;
    $("scrubber").max = String(Math.max(0, e.length - 1));
    renderCameras(e);
    renderPlots(e);
    renderAnnotations(e);
    $("metadata").textContent = JSON.stringify({ metadata: e.metadata, env_args: state.dataset.env_args }, null, 2);
    setStep(0);
    renderSound(e);
  } catch (err) {
    if (state.index !== index) return;
    state.episode = null;
    $("episode-title").textContent = `Episode ${index}`;
    for (const id of ["cameras", "plots", "annotations"]) $(id).replaceChildren();
    $("sound").hidden = true;
    showError("episode-error", err.message);
  }
}

// ---- frame sets and QA ----------------------------------------------------------------------

function fillOptions(select, counts) {
  if (select.options.length > 1) return;
  for (const [name, n] of Object.entries(counts)) {
    const o = document.createElement("option");
    o.value = name;
    o.textContent = `${name} (${n})`;
    select.append(o);
  }
}

let framesSeq = 0;
async function loadFrames() {
  const seq = ++framesSeq;
  const q = new URLSearchParams({ category: $("frame-category").value, action: $("frame-action").value,
    q: $("frame-text").value, limit: "1000" });
  try {
    const r = await getJson("/v1/frames?" + q.toString());
    if (seq !== framesSeq) return;
    showError("frames-error", "");
    fillOptions($("frame-category"), r.categories);
    fillOptions($("frame-action"), r.actions);
    $("frames-count").textContent = `(${r.count} of ${r.total}` + (r.items.length < r.count ? `, first ${r.items.length} shown)` : ")");
    const grid = $("frames");
    grid.replaceChildren();
    for (const item of r.items) {
      const fig = document.createElement("figure");
      fig.className = "frame-item";
      fig.dataset.name = item.name;
      fig.dataset.category = item.category;
      const img = document.createElement("img");
      img.loading = "lazy";
      img.alt = item.name;
      img.src = withToken("/v1/frames/image?name=" + encodeURIComponent(item.name));
      const cap = document.createElement("figcaption");
      const cat = document.createElement("span");
      cat.className = "cat";
      cat.textContent = item.category;
      const code = document.createElement("code");
      code.textContent = item.output;
      cap.append(cat, document.createTextNode(" · " + item.instruction), code);
      fig.append(img, cap);
      grid.append(fig);
    }
    grid.dataset.count = String(r.count);
  } catch (e) {
    if (seq === framesSeq) showError("frames-error", e.message);
  }
}

async function loadQa() {
  try {
    const r = await getJson("/v1/qa?" + new URLSearchParams({ q: $("qa-text").value, limit: "1000" }).toString());
    $("qa-count").textContent = `(${r.count} of ${r.total})`;
    const body = $("qa").tBodies[0];
    body.replaceChildren();
    for (const item of r.items) {
      const tr = document.createElement("tr");
      const td = document.createElement("td");
      const img = document.createElement("img");
      img.loading = "lazy";
      img.src = withToken("/v1/frames/image?name=" + encodeURIComponent(item.name));
      td.append(img);
      tr.append(td, cell(item.question), cell(item.answer));
      body.append(tr);
    }
  } catch (e) {
    $("qa-count").textContent = e.message;
  }
}

function debounce(fn, ms) {
  let timer = null;
  return () => { clearTimeout(timer); timer = setTimeout(fn, ms); };
}

// ---- start ----------------------------------------------------------------------------------

function wireControls() {
  $("scrubber").addEventListener("input", () => setStep(Number($("scrubber").value)));
  $("step-prev").addEventListener("click", () => setStep(state.t - 1));
  $("step-next").addEventListener("click", () => setStep(state.t + 1));
  $("play").addEventListener("click", () => $("audio").play().catch((e) => showError("episode-error", e.message)));
  $("audio").addEventListener("timeupdate", () => {
    if (state.episode && state.episode.audio) drawWaveform(state.episode.audio, $("audio").currentTime);
  });
  $("frame-category").addEventListener("change", loadFrames);
  $("frame-action").addEventListener("change", loadFrames);
  $("frame-text").addEventListener("input", debounce(loadFrames, 200));
  $("qa-text").addEventListener("input", debounce(loadQa, 200));
}

async function start() {
  wireControls();
  try {
    state.dataset = await getJson("/v1/dataset");
  } catch (e) {
    setConnection(false, "stale: " + e.message);
    showError("dataset-error", e.message);
    return;
  }
  const d = state.dataset;
  setConnection(true, "online");
  $("dataset-dir").textContent = `${d.dir} · ${d.kinds.join(", ")}`;
  const errors = ["episodes", "frames", "qa"].map((k) => d[k] && d[k].error).filter(Boolean);
  showError("dataset-error", errors.join("; "));
  if (d.kinds.includes("episodes")) {
    $("episodes-panel").hidden = false;
    try {
      state.episodes = (await getJson("/v1/episodes")).episodes;
      renderEpisodes();
      const first = state.episodes.find((e) => !e.error);
      if (first) await selectEpisode(first.index);
    } catch (e) {
      showError("dataset-error", e.message);
    }
  }
  if (d.kinds.includes("frames")) { $("frames-panel").hidden = false; await loadFrames(); }
  if (d.kinds.includes("qa")) { $("qa-panel").hidden = false; await loadQa(); }
}

window.vlaView = { state, selectEpisode, setStep, loadFrames, ready: start() };
