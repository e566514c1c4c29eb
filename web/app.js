// libvla robot console: polls /v1/status, /v1/scene and /v1/episodes (the history table), reads
// /v1/info once (the model card), shows the world's cameras from the
// /v1/camera WebSocket (JPEG frames; the policy's camera large), and sends instructions and e-stop / reset / start / new-episode
// commands. When the server stops answering, everything on the page is marked stale (banner,
// greyed values, fps cleared) instead of showing the last values as if live. E-STOP: the sticky
// button in the header, or the Escape key anywhere on the page.
// Plain browser JavaScript (an ES module), no build step, no network beyond this server.
import { makeApi, readToken } from "./api.js";

const $ = (id) => document.getElementById(id);

// The token (api.js readToken), or the one typed into the token form.
let token = readToken();

function setMessage(text, isError = false) {
  const m = $("message");
  m.textContent = text;
  m.style.color = isError ? "var(--danger)" : "";
}

// No status for this long: the page is stale.
const kStaleAfterMs = 1500;

const api = makeApi(() => token, () => { $("token-form").hidden = false; });

// ---- cameras ----------------------------------------------------------------------------------
// The big picture is the policy's camera (/v1/camera without a name). A world with more cameras
// (/v1/scene "cameras") gets one tile per other camera below it (/v1/camera?name=NAME), and every
// picture is labelled with its camera, the policy's input marked; a one-camera world shows just
// the picture, as before.
const camera = { name: "", img: null, frames: 0, url: null, socket: null, times: [], last: 0 };
const tiles = [];  // the other cameras' views, same fields as `camera`
let cameraNames = "";

function cameraUrl(name) {
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  const params = new URLSearchParams();
  if (name) params.set("name", name);
  if (token) params.set("token", token);
  const query = params.toString() ? "?" + params.toString() : "";
  return `${scheme}//${location.host}/v1/camera${query}`;
}

function frameRate(view) {
  return view.times.length / 2;
}

// Streams one camera into view.img; reconnects after a second unless the view was dropped.
function connectView(view, onFrame, onClose) {
  const socket = new WebSocket(cameraUrl(view.name));
  socket.binaryType = "blob";
  view.socket = socket;
  socket.onmessage = (event) => {
    const url = URL.createObjectURL(event.data);
    const img = view.img;
    img.onload = () => { if (view.url && view.url !== url) URL.revokeObjectURL(view.url); view.url = url; };
    img.src = url;
    view.frames += 1;
    img.dataset.frames = String(view.frames);
    const now = performance.now();
    view.last = now;
    view.times.push(now);
    while (view.times.length && now - view.times[0] > 2000) view.times.shift();
    onFrame(view);
  };
  socket.onclose = () => {
    view.times = [];
    onClose(view);
    if (!view.dropped) setTimeout(() => connectView(view, onFrame, onClose), 1000);
  };
}

function connectCamera() {
  camera.img = $("camera");
  connectView(camera,
    () => { $("frame-info").textContent = `${camera.frames} frames · ${frameRate(camera).toFixed(1)} fps`; },
    () => { $("frame-info").textContent = `${camera.frames} frames · camera disconnected`; });
}

function tileInfo(view, text) {
  view.info.textContent = text;
}

// Builds the tiles once per list of cameras (the list is the world's: it does not change).
function showCameras(list) {
  const cameras = Array.isArray(list) ? list : [];
  const names = cameras.map((c) => `${c.name}${c.policy_input ? "*" : ""}`).join(",");
  if (names === cameraNames) return;
  cameraNames = names;
  for (const view of tiles.splice(0)) {
    view.dropped = true;
    if (view.socket) view.socket.close();
  }
  const grid = $("camera-grid");
  const label = $("camera-label");
  const several = cameras.length > 1;
  const main = cameras.find((c) => c.policy_input);
  label.hidden = !several || !main;
  if (main) {
    label.textContent = `${main.name} · policy input`;
    $("camera").dataset.camera = main.name;
  }
  grid.hidden = !several;
  grid.replaceChildren();
  if (!several) return;
  for (const c of cameras) {
    if (main && c.name === main.name) continue;
    const figure = document.createElement("figure");
    figure.className = "camera-tile";
    figure.dataset.camera = c.name;
    const img = document.createElement("img");
    img.alt = `${c.name} camera`;
    img.dataset.frames = "0";
    img.dataset.camera = c.name;
    if (c.width > 0 && c.height > 0) img.style.aspectRatio = `${c.width} / ${c.height}`;
    const caption = document.createElement("figcaption");
    const title = document.createElement("b");
    title.textContent = c.name + (c.policy_input ? " · policy input" : "");
    const info = document.createElement("span");
    info.className = "muted";
    info.textContent = ` ${c.width}×${c.height} · no frames yet`;
    caption.append(title, info);
    figure.append(img, caption);
    grid.append(figure);
    const view = { name: c.name, img, info, frames: 0, url: null, socket: null, times: [], last: 0 };
    tiles.push(view);
    connectView(view,
      (v) => tileInfo(v, ` ${v.frames} frames · ${frameRate(v).toFixed(1)} fps`),
      (v) => tileInfo(v, ` ${v.frames} frames · camera disconnected`));
  }
}

// ---- status -----------------------------------------------------------------------------------
function fmt(x, digits = 2) {
  return typeof x === "number" && isFinite(x) ? x.toFixed(digits) : "—";
}

function showAction(status) {
  // A policy that thinks before it acts (vla serve --set executor.think=true): its answer.
  $("thought-line").hidden = !status.thought;
  $("thought").textContent = status.thought || "";
  if (status.command) {
    let text = status.command;
    try { text = JSON.stringify(JSON.parse(status.command), null, 2); } catch (e) { /* as is */ }
    $("action").textContent = text;
    return;
  }
  const chunk = (status.chunk && status.chunk.actions) || [];
  if (!chunk.length) { $("action").textContent = "—"; return; }
  const rows = chunk.map((row, i) => `${String(i).padStart(2)}  ` + row.map((v) => fmt(v, 3).padStart(7)).join(" "));
  const head = status.source && status.source.head ? `head ${status.source.head}, ` : "";
  $("action").textContent = `${head}chunk #${status.chunk.sequence} [${chunk.length} × ${chunk[0].length}]\n` + rows.join("\n");
}

const safetyLabels = {
  latched: (s) => `e-stop: ${s.latch_reason || "latched"}`,
  held: () => "held — press Start",
  stale: () => "stopped (stale)",
  intervening: () => "intervening",
  ok: () => "ok",
};

// The state that matters first (pill), then this episode's interventions: e-stops and faults
// pinned on top, one row per other kind with its count and last time (episode time).
function showSafety(safety) {
  const state = safety.state in safetyLabels ? safety.state : (safety.latched ? "latched" : "ok");
  const pill = $("safety-state");
  pill.dataset.state = state;
  pill.textContent = safetyLabels[state](safety);
  const counters = safety.counters || {};
  $("safety-counters").replaceChildren(...Object.entries(counters)
    .filter(([k, v]) => typeof v === "number" && (v > 0 || k === "total")).map(([k, v]) => {
      const span = document.createElement("span");
      span.className = "counter";
      span.dataset.kind = k;
      span.append(`${k.replace(/_/g, " ")} `);
      const b = document.createElement("b");
      b.textContent = String(v);
      span.append(b);
      return span;
    }));
  const rows = [];
  for (const p of (safety.pinned || []).slice().reverse()) {
    const li = document.createElement("li");
    li.className = "pinned";
    li.dataset.kind = p.kind;
    li.textContent = `t=${fmt(p.time_s, 1)} s · ${p.kind.replace(/_/g, " ")}: ${p.reason || ""}`;
    rows.push(li);
  }
  for (const g of safety.groups || []) {
    if (g.latching) continue;  // pinned above, one row per event
    const li = document.createElement("li");
    li.dataset.kind = g.kind;
    li.textContent = `${g.kind.replace(/_/g, " ")} ×${g.count} · last t=${fmt(g.last_s, 1)} s: ${g.reason || ""}`;
    rows.push(li);
  }
  $("interventions").replaceChildren(...rows);
}

const stateLabels = { held: "held — press Start", estopped: "e-stopped", done: "episode over" };

function showOutcome(s) {
  const box = $("outcome");
  const outcome = s.outcome || "";
  box.dataset.outcome = outcome;
  box.hidden = !outcome;
  if (!outcome) { box.textContent = ""; return; }
  const n = `Episode ${s.episode}`;
  const texts = {
    success: `${n} over: success after ${s.steps} steps`,
    timeout: `${n} over: timeout (the step budget is spent) after ${s.steps} steps`,
    stopped: `${n} over: the policy stopped short of the target after ${s.steps} steps`,
    wrong_target: `${n} over: the robot reached the ${(s.robot || {}).reached || "?"}, not the target ${s.target}, after ${s.steps} steps`,
  };
  box.textContent = texts[outcome] ||
    `${n} halted: ${outcome.replace(/_/g, " ")} after ${s.steps} steps — Reset e-stop and Start, or New episode`;
}

function showStatus(s) {
  $("state").textContent = stateLabels[s.state] || s.state || "—";
  $("state").dataset.state = s.state || "";
  $("held-banner").hidden = s.state !== "held";
  $("episode-number").textContent = s.episode ?? "—";
  $("target").textContent = s.target || "—";
  $("steps").textContent = String(s.steps ?? 0);
  $("episode-time").textContent = typeof s.episode_time_s === "number" ? `${fmt(s.episode_time_s, 1)} s` : "—";
  $("success").textContent = s.success ? "yes" : "no";
  $("success").dataset.success = s.success ? "true" : "false";
  $("current-instruction").textContent = s.instruction || "—";
  showReached(s);
  const ex = s.executor || {};
  showSpeed(s);
  const control = s.loop || {};
  const jitter = control.jitter_s || {};
  $("loop").textContent = control.rate_hz
    ? `${fmt(control.rate_hz, 1)} Hz · jitter p99 ${fmt((jitter.p99 || 0) * 1e3, 1)} ms · overruns ${control.overruns ?? 0}`
    : "—";
  const lat = s.inference_latency_s || {};
  $("inference").textContent = ex.inference_calls
    ? `${ex.inference_calls} calls · p50 ${fmt((lat.p50 || 0) * 1e3, 1)} ms` + (ex.inference_errors ? ` · ${ex.inference_errors} errors` : "")
    : "—";
  showAction(s);
  showOutcome(s);
  showSafety(s.safety || {});
}

// Which object the robot is at now (the world's success rule): the target, another object
// (flagged: an instruction that named another object is not a silent failure) or none.
function showReached(s) {
  const reached = (s.robot || {}).reached || "";
  const el = $("reached");
  el.dataset.reached = reached;
  el.dataset.wrong = reached && reached !== s.target ? "true" : "false";
  el.textContent = !reached ? "nothing yet"
    : reached === s.target ? `${reached} (the target)` : `${reached} — not the target ${s.target}`;
}

// The faster-than-real-time switch follows the server (another client may flip it); only
// simulated robots offer it.
function showSpeed(s) {
  const ex = s.executor || {};
  const box = $("fast");
  box.disabled = !s.simulated;
  box.parentElement.title = s.simulated
    ? "simulated robots: the clock skips ahead whenever no inference is pending"
    : "only for simulated robots";
  if (document.activeElement !== box) box.checked = !!ex.faster_than_real_time;
  box.parentElement.dataset.speedup = String(ex.speedup ?? 1);
  box.parentElement.lastChild.textContent = ex.faster_than_real_time
    ? ` faster than real time (×${fmt(ex.speedup ?? 1, 1)})` : " faster than real time";
}

// ---- connection -------------------------------------------------------------------------------
const link = { lastOk: Date.now(), stale: false };  // a grace period before the first answer

// Nothing shown may pass for live: grey the page, say so, clear what only a live server knows.
function markStale() {
  if (link.stale) return;
  link.stale = true;
  document.body.dataset.stale = "true";
  $("stale-banner").hidden = false;
  $("connection").dataset.state = "offline";
  $("connection").textContent = "disconnected";
  $("state").textContent = `unknown (was ${$("state").dataset.state || "—"})`;
  $("state").dataset.state = "unknown";
  $("held-banner").hidden = true;
  $("loop").textContent = "—";
  $("inference").textContent = "—";
  $("safety-state").dataset.state = "unknown";
  $("safety-state").textContent = "unknown (disconnected)";
  camera.times = [];
  $("frame-info").textContent = `${camera.frames} frames · no live camera`;
  for (const view of tiles) {
    view.times = [];
    tileInfo(view, ` ${view.frames} frames · no live camera`);
  }
}

function markLive() {
  link.lastOk = Date.now();
  if (!link.stale) return;
  link.stale = false;
  document.body.dataset.stale = "false";
  $("stale-banner").hidden = true;
}

function watchLink() {
  const quiet = Date.now() - link.lastOk;
  if (quiet > kStaleAfterMs) {
    markStale();
    $("stale-since").textContent = link.lastOk ? `(no answer for ${(quiet / 1000).toFixed(0)} s)` : "";
  }
  if (camera.last && performance.now() - camera.last > kStaleAfterMs && !link.stale) {
    camera.times = [];
    $("frame-info").textContent = `${camera.frames} frames · no new frames`;
  }
  for (const view of tiles) {
    if (view.last && performance.now() - view.last > kStaleAfterMs && !link.stale) {
      view.times = [];
      tileInfo(view, ` ${view.frames} frames · no new frames`);
    }
  }
}

async function pollStatus() {
  try {
    const status = await api("GET", "/v1/status");
    markLive();
    showStatus(status);
    $("connection").dataset.state = "online";
    $("connection").textContent = "online";
  } catch (e) {
    watchLink();
  }
  setTimeout(pollStatus, 250);
}

// ---- map --------------------------------------------------------------------------------------
// Scene coordinates are metres in the world frame (x right, y up); the canvas flips y.
function pointOf(p) {
  if (Array.isArray(p)) return { x: p[0], y: p[1], yaw: p[2] };
  return p || {};
}

function rectOf(r) {
  return r && r.x0 !== undefined ? { x0: r.x0, x1: r.x1, y0: r.y0, y1: r.y1 } : null;
}

// The room of this episode, with a margin so the walls around it show (0.5 m; less around a
// room under 3 m, a table), widened to take in an arm that reaches beyond it.
function sceneBounds(scene) {
  const room = rectOf(scene.room && scene.room.bounds) || rectOf(scene.ward);
  if (room) {
    const m = Math.min(0.5, 0.15 * Math.max(room.x1 - room.x0, room.y1 - room.y0));
    const b = { x0: room.x0 - m, x1: room.x1 + m, y0: room.y0 - m, y1: room.y1 + m };
    for (const p of [...(scene.links || []).map(pointOf), ...(scene.links ? [pointOf(scene.pose)] : [])]) {
      if (!isFinite(p.x) || !isFinite(p.y)) continue;
      b.x0 = Math.min(b.x0, p.x - 0.05); b.x1 = Math.max(b.x1, p.x + 0.05);
      b.y0 = Math.min(b.y0, p.y - 0.05); b.y1 = Math.max(b.y1, p.y + 0.05);
    }
    return b;
  }
  const pts = [...(scene.path || []).map(pointOf), ...(scene.objects || []).map(pointOf), pointOf(scene.pose)];
  const xs = pts.map((p) => p.x).filter(isFinite), ys = pts.map((p) => p.y).filter(isFinite);
  if (!xs.length) return { x0: -5, x1: 5, y0: -5, y1: 5 };
  return { x0: Math.min(...xs) - 1, x1: Math.max(...xs) + 1, y0: Math.min(...ys) - 1, y1: Math.max(...ys) + 1 };
}

const objectColours = { ball: "#dc2626", medkit: "#16a34a", trash_bin: "#475569" };

function drawScene(scene) {
  const canvas = $("map");
  const ctx = canvas.getContext("2d");
  const b = sceneBounds(scene);
  const pad = 16;
  const scale = Math.min((canvas.width - 2 * pad) / (b.x1 - b.x0), (canvas.height - 2 * pad) / (b.y1 - b.y0));
  const X = (x) => pad + (x - b.x0) * scale;
  const Y = (y) => canvas.height - pad - (y - b.y0) * scale;
  canvas.dataset.view = JSON.stringify({ x0: b.x0, y0: b.y0, pad, scale });  // console.js's overlay
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.save();
  ctx.beginPath(); ctx.rect(pad, pad, canvas.width - 2 * pad, canvas.height - 2 * pad); ctx.clip();
  const room = rectOf(scene.room && scene.room.bounds);
  if (room) {
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(X(room.x0), Y(room.y1), (room.x1 - room.x0) * scale, (room.y1 - room.y0) * scale);
  }
  ctx.fillStyle = "#475569";
  for (const w of scene.walls || []) {
    ctx.fillRect(X(w.cx - w.hx), Y(w.cy + w.hy), 2 * w.hx * scale, 2 * w.hy * scale);
  }
  ctx.restore();

  for (const o of scene.objects || []) {
    if (o.present === false) continue;
    const p = pointOf(o);
    const isTarget = o.goal === true || o.name === scene.target;
    const isItem = o.name in objectColours;
    ctx.fillStyle = o.colour || objectColours[o.name] || "#cbd5e1";
    ctx.save();
    ctx.translate(X(p.x), Y(p.y));
    ctx.rotate(-(p.yaw || 0));
    if (o.circle || o.radius) {
      const r = (o.radius || o.half_x || 0.15) * scale;
      ctx.beginPath(); ctx.arc(0, 0, Math.max(r, 3), 0, 2 * Math.PI); ctx.fill();
    } else {
      const hx = (o.half_x || 0.15) * scale, hy = (o.half_y || 0.15) * scale;
      ctx.fillRect(-hx, -hy, 2 * hx, 2 * hy);
    }
    ctx.restore();
    if (isTarget) {
      ctx.strokeStyle = "#f59e0b"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(X(p.x), Y(p.y), 12, 0, 2 * Math.PI); ctx.stroke();
    }
    if (isItem) {
      ctx.fillStyle = "#334155"; ctx.font = "11px system-ui";
      ctx.fillText(o.name.replace(/_/g, " "), X(p.x) + 10, Y(p.y) - 10);
    }
  }

  // An arm (scene.links: its joint origins, base first) seen from above.
  // Its joints' canvas positions go to data-arm (what was drawn where, for tests).
  const links = (scene.links || []).map(pointOf);
  if (links.length > 1) {
    ctx.save();
    ctx.strokeStyle = "#0f172a"; ctx.lineWidth = 4; ctx.lineCap = ctx.lineJoin = "round"; ctx.beginPath();
    links.forEach((p, i) => (i ? ctx.lineTo(X(p.x), Y(p.y)) : ctx.moveTo(X(p.x), Y(p.y))));
    ctx.stroke();
    ctx.restore();
  }
  canvas.dataset.arm = JSON.stringify(links.length > 1 ? links.map((p) => [X(p.x), Y(p.y)]) : []);

  const path = (scene.path || []).map(pointOf);
  if (path.length > 1) {
    ctx.strokeStyle = "#2563eb"; ctx.lineWidth = 2; ctx.beginPath();
    path.forEach((p, i) => (i ? ctx.lineTo(X(p.x), Y(p.y)) : ctx.moveTo(X(p.x), Y(p.y))));
    ctx.stroke();
  }

  const r = pointOf(scene.pose || path[path.length - 1]);
  if (isFinite(r.x)) {
    const yaw = r.yaw || 0;
    ctx.fillStyle = "#1d4ed8";
    ctx.beginPath(); ctx.arc(X(r.x), Y(r.y), 7, 0, 2 * Math.PI); ctx.fill();
    ctx.strokeStyle = "#1d4ed8"; ctx.lineWidth = 2; ctx.beginPath();
    ctx.moveTo(X(r.x), Y(r.y));
    const heading = links.length > 1 ? 0.08 : 0.6;  // an arm's tool is short, a base's view long
    ctx.lineTo(X(r.x + heading * Math.cos(yaw)), Y(r.y + heading * Math.sin(yaw)));
    ctx.stroke();
    $("map-info").textContent = `robot (${fmt(r.x)}, ${fmt(r.y)}) m, ${fmt(yaw * 180 / Math.PI, 0)}°`;
  }
}

// The world's targets for the next episode (New episode asks for the one picked); filled once,
// with the episode's own target selected.
function showTargets(targets, current) {
  const pick = $("target-pick");
  if (!Array.isArray(targets) || pick.options.length === targets.length) return;
  pick.replaceChildren(...targets.map((t) => new Option(t.replace(/_/g, " "), t)));
  if (targets.includes(current)) pick.value = current;
}

async function pollScene() {
  try {
    const scene = await api("GET", "/v1/scene");
    drawScene(scene);
    showCameras(scene.cameras);
    showTargets(scene.targets, scene.target);
  } catch (e) { /* shown by the status poll */ }
  setTimeout(pollScene, 500);
}

// ---- episode history (GET /v1/episodes) -------------------------------------------------------
const kOutcomeWords = {
  success: "success", timeout: "timeout", stopped: "stopped", wrong_target: "wrong target",
  reset: "stopped by the user",
  estop: "e-stop", collision: "collision", fall: "fall", workspace: "workspace",
};
let historyKey = "";
function showEpisodes(list) {
  const rows = list.episodes || [];
  const key = `${list.total}:${rows.length}`;
  if (key === historyKey) return;  // nothing new: keep the table (and its scroll) as it is
  historyKey = key;
  $("success-rate").textContent = rows.length === 0 ? "no finished episodes yet"
    : `success rate ${(100 * list.success_rate).toFixed(0)} % (${list.successes} / ${rows.length})` +
      (list.total > rows.length ? `, last ${rows.length} of ${list.total}` : "");
  $("success-rate").dataset.rate = String(list.success_rate);
  const body = $("episodes").tBodies[0];
  body.replaceChildren();
  for (const e of [...rows].reverse()) {  // newest first
    const tr = document.createElement("tr");
    tr.dataset.episode = String(e.episode);
    const cell = (text, cls) => {
      const td = document.createElement("td");
      td.textContent = text;
      if (cls) td.className = cls;
      tr.appendChild(td);
      return td;
    };
    cell(String(e.episode));
    cell(String(e.seed));
    cell(e.target || "—");
    cell(e.instruction || "—");
    const out = cell(kOutcomeWords[e.outcome] || e.outcome, "outcome");
    out.dataset.outcome = e.outcome;
    if (e.reason) {
      const why = document.createElement("span");
      why.className = "reason";
      why.textContent = e.reason;
      out.appendChild(why);
    }
    cell(String(e.steps));
    cell(`${fmt(e.sim_time_s, 1)} s`);
    body.appendChild(tr);
  }
}

async function pollEpisodes() {
  try {
    showEpisodes(await api("GET", "/v1/episodes"));
  } catch (e) { /* shown by the status poll */ }
  setTimeout(pollEpisodes, 1000);
}

// ---- model card (GET /v1/info) ----------------------------------------------------------------
function showModelCard(info) {
  $("model-head").textContent = info.head || "—";
  const facts = [
    ["Head", info.head],
    ["Parameters", info.parameters !== undefined ? Number(info.parameters).toLocaleString("en") : undefined],
    ["Training recipe", info.recipe],
    ["Action horizon", info.action_horizon],
    ["Action dim", info.action_dim],
    ["Step", info.dt_s !== undefined ? `${info.dt_s} s` : undefined],
    ["Cameras", (info.cameras || []).join(", ") || "none"],
    ["Image size", info.image_size ? `${info.image_size[1]} × ${info.image_size[0]}` : undefined],
    ["State dim", info.state_dim],
    ["Text commands", info.json_commands ? "yes" : "no"],
    ["Protocol", info.protocol],
  ];
  const dl = $("model-facts");
  dl.replaceChildren();
  for (const [name, value] of facts) {
    if (value === undefined || value === null || value === "") continue;
    const dt = document.createElement("dt");
    dt.textContent = name;
    const dd = document.createElement("dd");
    dd.textContent = String(value);
    dd.dataset.field = name;
    dl.append(dt, dd);
  }
  const readme = $("model-readme");
  readme.hidden = !info.readme;
  readme.textContent = info.readme || "";
}

async function loadModelCard() {
  try {
    showModelCard(await api("GET", "/v1/info"));
  } catch (e) {
    setTimeout(loadModelCard, 2000);  // the server is not there yet: try again
  }
}

// ---- controls ---------------------------------------------------------------------------------
function action(label, method, path, bodyFn) {
  return async (event) => {
    if (event) event.preventDefault();
    try {
      await api(method, path, bodyFn ? bodyFn() : {});
      setMessage(label);
    } catch (e) {
      setMessage(e.message, true);
    }
  };
}

$("instruction-form").addEventListener("submit", action("instruction sent", "POST", "/v1/instruction",
  () => ({ instruction: $("instruction").value.trim() })));
const estop = action("e-stop engaged", "POST", "/v1/estop", () => ({ reason: "operator e-stop (web UI)" }));
$("estop").addEventListener("click", estop);
// Escape anywhere (even while typing an instruction) is the e-stop; capture phase, so no other
// handler can swallow it.
document.addEventListener("keydown", (event) => {
  if (event.key !== "Escape" || event.repeat) return;
  event.preventDefault();
  estop();
}, true);
$("reset").addEventListener("click", action("e-stop released; press Start to move", "POST", "/v1/reset"));
$("start").addEventListener("click", action("started", "POST", "/v1/start"));
$("episode").addEventListener("click", action("new episode", "POST", "/v1/episode",
  () => ($("target-pick").value ? { target: $("target-pick").value } : {})));
$("fast").addEventListener("change", (event) => action(
  event.target.checked ? "running faster than real time" : "running in real time", "POST", "/v1/speed",
  () => ({ faster_than_real_time: event.target.checked }))());
$("token-form").addEventListener("submit", (event) => {
  event.preventDefault();
  token = $("token").value.trim();
  sessionStorage.setItem("vla-token", token);
  $("token-form").hidden = true;
  if (camera.socket) camera.socket.close();
  for (const view of tiles) if (view.socket) view.socket.close();
});

connectCamera();
setInterval(watchLink, 500);
pollStatus();
pollScene();
pollEpisodes();
loadModelCard();
