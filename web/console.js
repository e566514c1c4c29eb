// The robot console's plots, timeline and replay (an ES module beside app.js, which keeps the
// status, camera, map and controls). Polls GET /v1/trace?since=N (only what is new) and draws:
//   - one plot per action dimension, named with its unit (nav: v [m/s], ω [rad/s]), executed
//     actions solid, the current predicted chunk dashed over them (earlier chunks faint);
//   - position, speed, control-loop rate (from the ticks' times) and inference latency per
//     chunk, with a latency histogram;
//   - on the map (an overlay canvas over app.js's #map, in its data-view transform) the current
//     chunk's trajectory, integrated from the current pose (nav twists; data-trajectory);
//   - the policy's own input image (GET /v1/policy_image) at its resolution;
//   - the timeline (timeline.js) and, after the episode, the replay scrubber (replay.js).
// window.vlaConsole exposes the trace as received and what each plot drew (tests).

import { drawTimePlot, drawHistogram, drawn } from "./plots.js";
import { drawTimeline, drawTimelineLegend } from "./timeline.js";
import { Replay } from "./replay.js";

const $ = (id) => document.getElementById(id);
const kLiveWindowS = 10;

// The token app.js keeps for this tab (sessionStorage "vla-token").
function fetchRaw(path) {
  const token = sessionStorage.getItem("vla-token") || "";
  const headers = token ? { Authorization: "Bearer " + token } : {};
  const abort = new AbortController();
  const timer = setTimeout(() => abort.abort(), 4000);
  return fetch(path, { headers, cache: "no-store", signal: abort.signal }).finally(() => clearTimeout(timer));
}

async function getJson(path) {
  const res = await fetchRaw(path);
  if (!res.ok) throw new Error(`${path}: HTTP ${res.status}`);
  return res.json();
}

// ---- the trace as received --------------------------------------------------------------------
const trace = { episode: null, ticks: [], chunks: [], events: [], frames: [], meta: {}, next: 0, chunksNext: 0 };

function resetTrace(episode) {
  Object.assign(trace, { episode, ticks: [], chunks: [], events: [], frames: [], next: 0, chunksNext: 0 });
}

// Fetches until nothing new is left (a long episode comes in pages).
async function pollTrace() {
  for (let page = 0; page < 20; page++) {
    const j = await getJson(`/v1/trace?since=${trace.next}&chunks_since=${trace.chunksNext}`);
    if (j.episode !== trace.episode) {
      const fromStart = trace.next === 0 && trace.chunksNext === 0;
      resetTrace(j.episode);
      if (!fromStart) continue;  // a new episode: ask again from its first tick
    }
    trace.ticks.push(...j.ticks);
    trace.chunks.push(...j.chunks);
    trace.events = j.events;
    trace.frames = j.frames;
    trace.meta = j;
    trace.next = j.next;
    trace.chunksNext = j.chunks_next;
    if (j.next >= j.ticks_total) break;
  }
}

function sessionState() {
  return ($("state") && $("state").dataset.state) || "";
}

// ---- plots ------------------------------------------------------------------------------------
const plots = { key: "" };

function canvasIn(box, id, height = 150) {
  const c = document.createElement("canvas");
  c.id = id;
  c.width = 560;
  c.height = height;
  c.className = "plot";
  box.append(c);
  return c;
}

// One canvas per action value, then pose, speed, loop rate, latency and its histogram; rebuilt
// only when the world's action layout changes.
function layoutPlots() {
  const names = trace.meta.action_names || [];
  const key = names.join(",");
  if (key === plots.key) return;
  plots.key = key;
  const box = $("plots");
  box.replaceChildren();
  names.forEach((_, d) => canvasIn(box, `plot-action-${d}`));
  for (const id of ["plot-position", "plot-speed", "plot-rate", "plot-latency"]) canvasIn(box, id);
  canvasIn(box, "plot-latency-hist");
}

function windowOf(cursor) {
  const last = trace.ticks.length ? trace.ticks[trace.ticks.length - 1].t : 0;
  const running = sessionState() === "running" && cursor === null;
  return running ? [Math.max(0, last - kLiveWindowS), Math.max(last, 1)] : [0, Math.max(last, 1)];
}

// The chunk in force at episode time t (null: the newest).
function chunkAt(t) {
  if (!trace.chunks.length) return -1;
  if (t === null) return trace.chunks.length - 1;
  let k = -1;
  for (let i = 0; i < trace.chunks.length && trace.chunks[i].start_s <= t; i++) k = i;
  return k;
}

function chunkSeries(d, current) {
  const out = [];
  for (let k = Math.max(0, current - 3); k <= current; k++) {
    const c = trace.chunks[k];
    const latest = k === current;
    out.push({
      label: latest ? `chunk #${c.sequence}` : "", legend: latest, dash: [5, 3],
      colour: latest ? "#ea580c" : "rgba(234, 88, 12, 0.3)", width: latest ? 2 : 1, dots: latest,
      points: c.rows.map((row, r) => [c.start_s + r * c.dt_s, row[d]]),
    });
  }
  return out;
}

function drawActionPlots(ticks, xRange, cursorT) {
  const names = trace.meta.action_names || [];
  const current = chunkAt(cursorT);
  names.forEach((name, d) => {
    const executed = { label: "executed", colour: "#2563eb", points: ticks.map((t) => (t.action.length ? [t.t, t.action[d]] : null)) };
    drawTimePlot($(`plot-action-${d}`), {
      title: trace.meta.action_labels[d] || name, unit: trace.meta.action_units[d] || "",
      series: [executed, ...(current >= 0 ? chunkSeries(d, current) : [])], xRange, cursor: cursorT,
    });
  });
}

const kColours = ["#2563eb", "#16a34a", "#9333ea", "#0891b2"];

function drawStatePlots(ticks, xRange, cursorT) {
  const dims = ticks.length ? ticks[ticks.length - 1].position.length : 0;
  const axis = ["x", "y", "z"];
  drawTimePlot($("plot-position"), {
    title: "position", unit: "m", xRange, cursor: cursorT,
    series: Array.from({ length: dims }, (_, k) => ({ label: axis[k] || `p${k}`, colour: kColours[k % 4], points: ticks.map((t) => [t.t, t.position[k]]) })),
  });
  const names = trace.meta.action_names || [];
  const vdims = ticks.length ? ticks[ticks.length - 1].velocity.length : 0;
  const nav = names[0] === "v" && names[1] === "omega";
  drawTimePlot($("plot-speed"), {
    title: "speed", unit: nav ? "m/s, rad/s" : "", xRange, cursor: cursorT,
    series: Array.from({ length: vdims }, (_, k) => ({
      // Nav: the drive's v and ω; an arm: its joints' velocities, named as the state names them.
      label: nav ? `${trace.meta.action_labels[k]} [${trace.meta.action_units[k]}]` : (trace.meta.state_names || [])[k] || `v${k}`,
      colour: kColours[k % 4], points: ticks.map((t) => [t.t, t.velocity[k]]),
    })),
  });
}

// Control-loop rate over the last 10 recorded ticks (their indexes count the thinned ones).
function rateSeries(ticks) {
  const out = [];
  for (let k = 10; k < ticks.length; k++) {
    const dt = ticks[k].t - ticks[k - 10].t;
    if (dt > 0) out.push([ticks[k].t, (ticks[k].i - ticks[k - 10].i) / dt]);
  }
  return out;
}

function drawTimingPlots(ticks, xRange, cursorT) {
  drawTimePlot($("plot-rate"), {
    title: "control loop", unit: "Hz", xRange, cursor: cursorT,
    series: [{ label: "rate", colour: "#0f766e", points: rateSeries(ticks) }],
  });
  const chunks = trace.chunks;
  drawTimePlot($("plot-latency"), {
    title: "inference latency", unit: "ms", xRange, cursor: cursorT,
    series: [{ label: "per chunk", colour: "#7c3aed", dots: true, points: chunks.map((c) => [c.start_s, 1000 * c.latency_s]) }],
  });
  drawHistogram($("plot-latency-hist"), chunks.map((c) => 1000 * c.latency_s), { title: "inference latency", unit: "ms", bins: 20 });
}

function tickAt(index) {
  let lo = 0, hi = trace.ticks.length - 1;
  while (lo < hi) {  // the last tick with i <= index
    const mid = (lo + hi + 1) >> 1;
    if (trace.ticks[mid].i <= index) lo = mid; else hi = mid - 1;
  }
  return trace.ticks[lo];
}

function drawPlots(cursorTick) {
  layoutPlots();
  const cursor = cursorTick === null || !trace.ticks.length ? null : tickAt(cursorTick);
  const cursorT = cursor ? cursor.t : null;
  const xRange = windowOf(cursorT);
  const ticks = trace.ticks.filter((t) => t.t >= xRange[0] - 0.1);
  drawActionPlots(ticks, xRange, cursorT);
  drawStatePlots(ticks, xRange, cursorT);
  drawTimingPlots(ticks, xRange, cursorT);
}

// ---- map overlay ------------------------------------------------------------------------------
// The robot's pose at a tick: position x, y and (where the state names it) yaw.
function poseOf(tick) {
  const names = trace.meta.state_names || [];
  const yawAt = names.indexOf("yaw");
  return { x: tick.position[0], y: tick.position[1], yaw: yawAt >= 0 ? tick.state[yawAt] : 0 };
}

// The chunk's rows still ahead of `t` as map points from `pose`. Nav: the twist rows integrated
// from the current pose (unicycle, dt each). Other worlds (an arm): the server's prediction of
// where each row puts the tool (chunk.path, the world's kinematics), from the tool's position.
function predictedPath(chunk, pose, t) {
  const names = trace.meta.action_names || [];
  if (!chunk) return [];
  if (names[0] !== "v" || names[1] !== "omega") {
    const path = chunk.path || [];
    if (path.length !== chunk.rows.length) return [];
    const ahead = path.filter((p, r) => chunk.start_s + (r + 1) * chunk.dt_s >= t);
    return ahead.length ? [[pose.x, pose.y], ...ahead.map((p) => [p[0], p[1]])] : [];
  }
  let { x, y, yaw } = pose;
  const out = [[x, y]];
  chunk.rows.forEach((row, r) => {
    if (chunk.start_s + (r + 1) * chunk.dt_s < t) return;  // already executed
    x += row[0] * Math.cos(yaw) * chunk.dt_s;
    y += row[0] * Math.sin(yaw) * chunk.dt_s;
    yaw += row[1] * chunk.dt_s;
    out.push([x, y]);
  });
  return out.length > 1 ? out : [];
}

function strokePath(ctx, pts, X, Y) {
  ctx.beginPath();
  pts.forEach(([x, y], i) => (i ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))));
  ctx.stroke();
}

function drawOverlay(cursorTick) {
  const map = $("map"), overlay = $("map-overlay");
  const ctx = overlay.getContext("2d");
  ctx.clearRect(0, 0, overlay.width, overlay.height);
  overlay.dataset.trajectory = "[]";
  overlay.dataset.replayPose = "";
  if (!map.dataset.view || !trace.ticks.length) return;
  const v = JSON.parse(map.dataset.view);
  const X = (x) => v.pad + (x - v.x0) * v.scale;
  const Y = (y) => map.height - v.pad - (y - v.y0) * v.scale;
  const tick = cursorTick === null ? trace.ticks[trace.ticks.length - 1] : tickAt(cursorTick);
  const pose = poseOf(tick);
  const path = predictedPath(trace.chunks[chunkAt(cursorTick === null ? null : tick.t)], pose, tick.t);
  overlay.dataset.trajectory = JSON.stringify(path);
  overlay.dataset.trajectoryTick = String(tick.i);  // the pose it starts from (tests read it)
  ctx.lineWidth = 2.5;
  ctx.strokeStyle = "#ea580c";
  ctx.setLineDash([6, 4]);
  strokePath(ctx, path, X, Y);
  ctx.setLineDash([]);
  if (cursorTick === null) return;
  // Replay: the path up to the tick and the robot there, in violet.
  ctx.strokeStyle = "rgba(124, 58, 237, 0.8)";
  strokePath(ctx, trace.ticks.filter((t) => t.i <= tick.i).map((t) => [t.position[0], t.position[1]]), X, Y);
  ctx.fillStyle = "#7c3aed";
  ctx.beginPath(); ctx.arc(X(pose.x), Y(pose.y), 7, 0, 2 * Math.PI); ctx.fill();
  overlay.dataset.replayPose = JSON.stringify([pose.x, pose.y, pose.yaw]);
}

// ---- policy input -----------------------------------------------------------------------------
const policyView = { url: null };

async function pollPolicyImage() {
  try {
    const res = await fetchRaw("/v1/policy_image");
    if (res.ok) {
      const url = URL.createObjectURL(await res.blob());
      const img = $("policy-image");
      img.onload = () => {
        if (policyView.url && policyView.url !== url) URL.revokeObjectURL(policyView.url);
        policyView.url = url;
        img.dataset.width = String(img.naturalWidth);
        img.dataset.height = String(img.naturalHeight);
        $("policy-info").textContent = `${img.naturalWidth}×${img.naturalHeight} · what the policy sees`;
      };
      img.src = url;
      img.dataset.frameId = res.headers.get("X-Frame-Id") || "";
    }
  } catch (e) { /* the status poll shows a lost server */ }
  setTimeout(pollPolicyImage, 1000);
}

// ---- wiring -----------------------------------------------------------------------------------
const replay = new Replay({
  scrubber: $("scrubber"), frame: $("replay-frame"), info: $("replay-info"), live: $("replay-live"),
  download: $("trace-download"),
}, fetchRaw, render);

function render() {
  replay.update(trace, sessionState() === "running");
  const cursor = replay.tick;
  drawPlots(cursor);
  drawOverlay(cursor);
  const cursorT = cursor === null || !trace.ticks.length ? null : tickAt(cursor).t;
  drawTimeline($("timeline"), trace, cursorT, (tick) => replay.seek(tick));
  drawTimelineLegend($("timeline-legend"), trace.events);
  $("trace-info").textContent = trace.meta.ticks_total
    ? `episode ${trace.episode} · ${trace.meta.ticks_total} ticks · ${trace.chunks.length} chunks · ${trace.events.length} events`
    : "no ticks yet";
}

// Redraws only when something drawn changed (new ticks, chunks or events, the session state, the
// map's view): an idle console costs the machine next to nothing.
let drawnKey = "";
async function loop() {
  try {
    await pollTrace();
    const key = [trace.episode, trace.next, trace.chunksNext, trace.events.length,
      trace.events.reduce((n, e) => n + (e.count || 1), 0), sessionState(), $("map").dataset.view].join("|");
    if (key !== drawnKey) {
      drawnKey = key;
      render();
    }
  } catch (e) { /* the status poll shows a lost server */ }
  setTimeout(loop, 300);
}

window.vlaConsole = { trace, drawn, replay };
loop();
pollPolicyImage();
