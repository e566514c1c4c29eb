// libvla teleoperation page (vla serve --teleop): drive the robot from the keyboard or a gamepad
// (the Gamepad API) and record demonstrations. Every 50 ms while a key or stick is held it posts
// the command to /v1/teleop/command; the server's TeleopSource feeds it through the executor and
// safety layer like a policy's actions, and stops the robot when commands stop coming (dead man).
// Letting go of everything sends {"release": true} at once. The recorder (POST /v1/record)
// writes the session's ticks into an HDF5 episode dataset. Plain browser JavaScript (an ES
// module), no build.
import { makeApi, readToken } from "./api.js";

const $ = (id) => document.getElementById(id);

// The token rides in the URL fragment like the console's (index.html); kept for this tab only.
const token = readToken();
const api = makeApi(() => token);

function setMessage(text, isError = false) {
  $("message").textContent = text;
  $("message").style.color = isError ? "var(--danger)" : "";
}

// ---- key bindings ---------------------------------------------------------------------------
// Each binding adds `sign × speed` to one value of the command. Speeds are fractions of the
// command space's bounds (GET /v1/teleop), so a world with other limits needs no edit here;
// Shift halves them for fine work.
const kNavBindings = [
  { keys: ["w", "ArrowUp"], label: "forward", value: "v", sign: +1, fraction: 0.8 },
  { keys: ["s", "ArrowDown"], label: "back", value: "v", sign: -1, fraction: 0.5 },
  { keys: ["a", "ArrowLeft"], label: "turn left", value: "omega", sign: +1, fraction: 0.6 },
  { keys: ["d", "ArrowRight"], label: "turn right", value: "omega", sign: -1, fraction: 0.6 },
];
// The arm's ee deltas are per control step: 0.08 of the 5 cm cap is 4 mm/step (0.2 m/s at 50 Hz).
const kArmBindings = [
  { keys: ["w", "ArrowUp"], label: "hand +x (away)", value: "dx", sign: +1, fraction: 0.08 },
  { keys: ["s", "ArrowDown"], label: "hand −x (back)", value: "dx", sign: -1, fraction: 0.08 },
  { keys: ["a", "ArrowLeft"], label: "hand +y (left)", value: "dy", sign: +1, fraction: 0.08 },
  { keys: ["d", "ArrowRight"], label: "hand −y (right)", value: "dy", sign: -1, fraction: 0.08 },
  { keys: ["r"], label: "hand up", value: "dz", sign: +1, fraction: 0.08 },
  { keys: ["f"], label: "hand down", value: "dz", sign: -1, fraction: 0.08 },
  { keys: ["q"], label: "twist left", value: "drz", sign: +1, fraction: 0.08 },
  { keys: ["e"], label: "twist right", value: "drz", sign: -1, fraction: 0.08 },
];
const kOtherKeys = [
  ["g", "gripper: close / open (toggle)"],
  ["Shift", "half speed"],
  ["Space", "stop now"],
  ["Esc", "E-STOP"],
];

const teleop = { space: null, bindings: [], gripper: 1, held: new Set(), lastSent: "", online: false };

function keyName(event) {
  return event.key.length === 1 ? event.key.toLowerCase() : event.key;
}

function drawBindings() {
  const body = $("bindings").querySelector("tbody");
  body.replaceChildren();
  const row = (keys, label, binding) => {
    const tr = document.createElement("tr");
    const k = document.createElement("td");
    for (const key of keys) {
      const kbd = document.createElement("kbd");
      kbd.textContent = key.replace("Arrow", "");
      k.append(kbd, " ");
    }
    const l = document.createElement("td");
    l.textContent = label;
    tr.append(k, l);
    if (binding) tr.dataset.value = binding.value + (binding.sign > 0 ? "+" : "-");
    tr.dataset.keys = keys.join(" ");
    body.append(tr);
  };
  for (const b of teleop.bindings) row(b.keys, b.label, b);
  for (const [key, label] of kOtherKeys) {
    if (key === "g" && !teleop.space.names.includes("gripper")) continue;
    row([key], label, null);
  }
}

// The command from the keys and the gamepad: null when nothing is held (then: release).
function currentCommand() {
  const s = teleop.space;
  const values = s.names.map(() => 0);
  const slow = teleop.held.has("Shift") ? 0.5 : 1;
  let any = false;
  for (const b of teleop.bindings) {
    if (!b.keys.some((k) => teleop.held.has(k))) continue;
    const i = s.names.indexOf(b.value);
    if (i < 0) continue;
    const bound = b.sign > 0 ? s.max[i] : -s.min[i];
    values[i] += b.sign * b.fraction * bound * slow;
    any = true;
  }
  const pad = gamepadCommand();
  if (pad) {
    pad.forEach((v, i) => { values[i] += v; });
    any = true;
  }
  const g = s.names.indexOf("gripper");
  if (g >= 0) values[g] = teleop.gripper;
  // Keep within the bounds: the server refuses (400), not clamps, what is outside.
  for (let i = 0; i < values.length; i++) values[i] = Math.min(s.max[i], Math.max(s.min[i], values[i]));
  return any ? values : null;
}

let releaseSent = true;
async function sendCommand() {
  if (!teleop.space || !teleop.online) return;
  const values = currentCommand();
  $("keys-held").textContent = teleop.held.size ? [...teleop.held].join(" + ") : "none";
  for (const tr of $("bindings").querySelectorAll("tr")) {
    tr.firstChild.classList.toggle("held", tr.dataset.keys.split(" ").some((k) => teleop.held.has(k)));
  }
  try {
    if (values) {
      $("command").textContent = values.map((v, i) => `${teleop.space.names[i]} ${v.toFixed(3)}`).join(", ");
      releaseSent = false;
      await api("POST", "/v1/teleop/command", { values });
    } else if (!releaseSent) {
      releaseSent = true;
      $("command").textContent = "stopped";
      await api("POST", "/v1/teleop/command", { release: true });
    }
  } catch (e) {
    setMessage(e.message, true);
  }
}

function sendGripperToggle() {
  if (!teleop.space || !teleop.space.names.includes("gripper")) return;
  teleop.gripper = teleop.gripper > 0.5 ? 0 : 1;
  // A gripper change is a command even with no motion key held.
  api("POST", "/v1/teleop/command", { values: teleop.space.names.map((n) => (n === "gripper" ? teleop.gripper : 0)) })
    .catch((e) => setMessage(e.message, true));
}

document.addEventListener("keydown", (event) => {
  if (event.target && event.target.tagName === "INPUT") {
    if (event.key === "Escape") estop();
    return;  // typing the instruction is not driving
  }
  const key = keyName(event);
  if (key === "Escape") { estop(); return; }
  if (key === " ") { teleop.held.clear(); sendCommand(); event.preventDefault(); return; }
  if (key === "g" && !event.repeat) { sendGripperToggle(); return; }
  if (key === "Shift" || teleop.bindings.some((b) => b.keys.includes(key))) {
    teleop.held.add(key);
    event.preventDefault();
    sendCommand();
  }
});
document.addEventListener("keyup", (event) => {
  teleop.held.delete(keyName(event));
  if (event.key.length === 1) teleop.held.delete(event.key.toUpperCase());
  sendCommand();
});
// A page that loses the keyboard never sees the key-ups: let go of everything.
window.addEventListener("blur", () => { teleop.held.clear(); sendCommand(); });

// ---- gamepad --------------------------------------------------------------------------------
// Standard mapping: left stick = drive (nav: v, omega; arm: dx, dy), right stick = arm dz and
// drz, button 0 (A / cross) toggles the gripper. Sticks inside the dead zone count as released.
const kDeadZone = 0.15;
let padButtonWas = false;
function gamepadCommand() {
  const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
  const pad = pads[0];
  if (!pad) { $("gamepad").textContent = "none (press a button on it to connect)"; return null; }
  const axis = (i) => (Math.abs(pad.axes[i] || 0) > kDeadZone ? pad.axes[i] : 0);
  const pressed = pad.buttons.map((b, i) => (b.pressed ? i : -1)).filter((i) => i >= 0);
  $("gamepad").textContent = `${pad.id.slice(0, 40)} — axes ${pad.axes.slice(0, 4).map((a) => a.toFixed(2)).join(" ")}` +
    (pressed.length ? ` — buttons ${pressed.join(" ")}` : "");
  const a0 = !!(pad.buttons[0] && pad.buttons[0].pressed);
  if (a0 && !padButtonWas) sendGripperToggle();
  padButtonWas = a0;
  const s = teleop.space;
  const values = s.names.map(() => 0);
  const set = (name, stick, fraction) => {
    const i = s.names.indexOf(name);
    if (i >= 0 && stick !== 0) values[i] = -stick * fraction * (stick < 0 ? s.max[i] : -s.min[i]);
  };
  if (s.interface === "twist") {
    set("v", axis(1), 0.8);      // stick up (negative) = forward
    set("omega", axis(0), 0.6);  // stick left (negative) = turn left (positive omega)
  } else {
    set("dx", axis(1), 0.08);
    set("dy", axis(0), 0.08);
    set("dz", axis(3), 0.08);
    set("drz", axis(2), 0.08);
  }
  return values.some((v) => v !== 0) ? values : null;
}

// ---- robot status and safety ----------------------------------------------------------------
function fmt(list, digits = 2) {
  return Array.isArray(list) && list.length ? list.map((v) => Number(v).toFixed(digits)).join(", ") : "—";
}

async function pollStatus() {
  try {
    const s = await api("GET", "/v1/status");
    teleop.online = true;
    $("connection").dataset.state = "online";
    $("connection").textContent = "online";
    $("state").textContent = s.state;
    const r = s.robot;
    const yaw = Array.isArray(r.state) && r.state.length >= 3 && teleop.space && teleop.space.interface === "twist"
      ? `, yaw ${Number(r.state[2]).toFixed(2)} rad` : "";
    $("pose").textContent = fmt(r.position) + yaw;
    $("pose").dataset.position = JSON.stringify(r.position);
    $("velocity").textContent = fmt(r.velocity);
    $("safety-state").dataset.state = s.safety.state;
    $("safety-state").textContent = s.safety.state;
    $("safety-reason").textContent = s.safety.latch_reason || (s.executor.stopped ? s.executor.stop_reason : "driving") || "—";
    $("episode-info").textContent = `#${s.episode} seed ${s.seed} target ${s.target}, ${s.steps} steps` +
      (s.outcome ? ` — ${s.outcome}` : "");
    $("loop").textContent = `${Number(s.loop.rate_hz).toFixed(1)} Hz`;
  } catch (e) {
    teleop.online = false;
    $("connection").dataset.state = "offline";
    $("connection").textContent = "offline";
  }
}

async function pollRecord() {
  try {
    const r = await api("GET", "/v1/record");
    $("rec-state").dataset.state = r.state;
    $("rec-state").textContent = r.state + (r.state === "stopped" && r.stop_reason ? ` (${r.stop_reason})` : "");
    $("rec-samples").textContent = `${r.samples} (${r.frames} camera frames, ${Number(r.duration_s).toFixed(1)} s)`;
    $("rec-samples").dataset.samples = r.samples;
    $("rec-rate").textContent = r.samples > 1
      ? `${Number(r.rate_hz).toFixed(1)} samples/s; control loop ${Number(r.control_rate_hz).toFixed(1)} Hz (target ${r.control_hz})`
      : "—";
    $("rec-kept").textContent = `${r.episodes_kept} this session` +
      (r.last_kept >= 0 ? ` (last: episode ${r.last_kept}, ${r.last_kept_samples} samples)` : "");
    $("rec-kept").dataset.kept = r.episodes_kept;
    $("rec-kept").dataset.lastKept = r.last_kept;
    $("rec-dir").textContent = `${r.dir} — ${r.dataset_episodes} episodes`;
  } catch (e) {
    if (e.status === 404) $("not-teleop").hidden = false;
  }
}

async function record(op) {
  const body = { op };
  if (op === "start") body.instruction = $("instruction").value.trim();
  try {
    const r = await api("POST", "/v1/record", body);
    setMessage(op === "keep" ? `kept as episode ${r.episode}` : `${op}: ok`);
  } catch (e) {
    setMessage(e.message, true);
  }
  pollRecord();
}

async function estop() {
  try {
    await api("POST", "/v1/estop", { reason: "operator e-stop (teleop page)" });
    setMessage("e-stopped");
  } catch (e) {
    setMessage(e.message, true);
  }
}

async function simple(path, body, done) {
  try {
    await api("POST", path, body);
    setMessage(done);
  } catch (e) {
    setMessage(e.message, true);
  }
}

// ---- camera ---------------------------------------------------------------------------------
// Polled JPEGs (GET /v1/camera): one request in flight at a time, so a slow link lowers the
// frame rate instead of queueing.
let frames = 0;
async function pollCamera() {
  try {
    const headers = token ? { Authorization: "Bearer " + token } : {};
    const res = await fetch("/v1/camera", { headers, cache: "no-store" });
    if (res.ok) {
      const url = URL.createObjectURL(await res.blob());
      const img = $("camera");
      const old = img.src;
      img.src = url;
      if (old.startsWith("blob:")) URL.revokeObjectURL(old);
      frames += 1;
      img.dataset.frames = frames;
      $("frame-info").textContent = `${frames} frames`;
    }
  } catch (e) { /* the status poll shows offline */ }
  setTimeout(pollCamera, 100);
}

async function init() {
  $("estop").addEventListener("click", estop);
  $("reset").addEventListener("click", () => simple("/v1/reset", {}, "e-stop released: press Start"));
  $("start").addEventListener("click", () => simple("/v1/start", {}, "started"));
  $("episode").addEventListener("click", () => simple("/v1/episode", {}, "new episode"));
  $("rec-start").addEventListener("click", () => record("start"));
  $("rec-stop").addEventListener("click", () => record("stop"));
  $("rec-keep").addEventListener("click", () => record("keep"));
  $("rec-discard").addEventListener("click", () => record("discard"));
  $("record-form").addEventListener("submit", (e) => { e.preventDefault(); record("start"); });
  for (;;) {
    try {
      teleop.space = await api("GET", "/v1/teleop");
      break;
    } catch (e) {
      if (e.status === 404) { $("not-teleop").hidden = false; return; }
      await new Promise((r) => setTimeout(r, 1000));
    }
  }
  teleop.bindings = teleop.space.interface === "twist" ? kNavBindings : kArmBindings;
  const g = teleop.space.names.indexOf("gripper");
  if (g >= 0) teleop.gripper = teleop.space.max[g];
  $("interface").textContent = `${teleop.space.interface}: ${teleop.space.names.join(", ")}`;
  $("deadman").textContent = `${Math.round(teleop.space.deadman_s * 1000)} ms`;
  drawBindings();
  await pollStatus();
  setInterval(pollStatus, 250);
  setInterval(pollRecord, 300);
  setInterval(sendCommand, 50);  // re-sends held keys (and reads the gamepad) within the dead man
  pollRecord();
  pollCamera();
}

init();
