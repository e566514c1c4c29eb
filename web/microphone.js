// The console's microphone panel (an ES module beside app.js and console.js), for worlds whose
// robot hears (GET /v1/sounds: "microphone"; tabletop's bell family):
//   - the waveform of the robot's last 1 s microphone window and its log-mel spectrogram, low
//     bands at the bottom, newest on the right, so the picture scrolls left as the window moves
//     (GET /v1/audio, polled 4 times a second while the panel is shown);
//   - "play a sound": a kind from the server's list (GET /v1/sounds) and a gain, sent as
//     POST /v1/sound — it starts at the episode's current time in the robot's microphone.
// window.vlaMicrophone exposes what was fetched and drawn (tests).

import { makeApi, readToken } from "./api.js";

const $ = (id) => document.getElementById(id);
const api = makeApi(() => sessionStorage.getItem("vla-token") || readToken());
const kPollMs = 250;

const state = { polls: 0, audio: null, kinds: [], drawnColumns: 0, wavePoints: 0, played: [] };
window.vlaMicrophone = state;

function drawWaveform(audio) {
  const canvas = $("mic-wave");
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  ctx.fillStyle = "#111";
  ctx.fillRect(0, 0, w, h);
  ctx.strokeStyle = "#333";
  ctx.beginPath();
  ctx.moveTo(0, h / 2);
  ctx.lineTo(w, h / 2);
  ctx.stroke();
  const peaks = audio.peaks || [];
  ctx.fillStyle = "#7fd3ff";
  peaks.forEach(([lo, hi], i) => {
    const x0 = (i / peaks.length) * w, x1 = ((i + 1) / peaks.length) * w;
    const y0 = h / 2 - Math.max(-1, Math.min(1, hi)) * (h / 2);
    const y1 = h / 2 - Math.max(-1, Math.min(1, lo)) * (h / 2);
    ctx.fillRect(x0, y0, Math.max(1, x1 - x0), Math.max(1, y1 - y0));
  });
  state.wavePoints = peaks.length;
  canvas.dataset.points = String(peaks.length);
  canvas.dataset.rms = String(audio.rms);
}

// An inferno-like ramp: black → purple → orange → pale yellow.
function heat(v) {
  const t = Math.max(0, Math.min(1, v));
  const r = Math.round(255 * Math.min(1, 1.6 * t));
  const g = Math.round(255 * Math.max(0, Math.min(1, 1.8 * t - 0.7)));
  const b = Math.round(255 * Math.max(0, Math.min(1, t < 0.4 ? 1.5 * t : 1.4 - 1.6 * t + (t > 0.85 ? 4 * (t - 0.85) : 0))));
  return `rgb(${r},${g},${b})`;
}

function drawSpectrogram(audio) {
  const canvas = $("mic-spec");
  const ctx = canvas.getContext("2d");
  const w = canvas.width, h = canvas.height;
  ctx.fillStyle = "#000";
  ctx.fillRect(0, 0, w, h);
  const frames = (audio.mel && audio.mel.db) || [];
  const [lo, hi] = audio.db_range || [-60, 30];
  const bands = (audio.mel && audio.mel.bands) || 1;
  const cw = w / Math.max(1, frames.length), bh = h / bands;
  frames.forEach((row, x) => {
    row.forEach((db, b) => {
      ctx.fillStyle = heat((db - lo) / (hi - lo));
      ctx.fillRect(x * cw, h - (b + 1) * bh, Math.ceil(cw), Math.ceil(bh));
    });
  });
  state.drawnColumns = frames.length;
  canvas.dataset.columns = String(frames.length);
}

async function poll() {
  try {
    const audio = await api("GET", "/v1/audio");
    state.audio = audio;
    state.polls++;
    if (!audio.available) {
      $("mic-info").textContent = "no sound in this episode";
      drawWaveform({ peaks: [], rms: 0 });
      drawSpectrogram({ mel: { db: [], bands: 1 } });
      return;
    }
    $("mic-info").textContent =
      `${audio.sample_rate_hz / 1000} kHz · last ${audio.duration_s.toFixed(1)} s · ` +
      `RMS ${audio.rms.toFixed(3)} · t = ${audio.time_s.toFixed(1)} s`;
    drawWaveform(audio);
    drawSpectrogram(audio);
  } catch (e) {
    $("mic-info").textContent = e.message;
  }
}

async function play(event) {
  event.preventDefault();
  const kind = $("sound-kind").value;
  const gain = Number($("sound-gain").value);
  try {
    const r = await api("POST", "/v1/sound", { kind, gain });
    state.played.push(r);
    $("sound-message").textContent = `played ${r.kind} (gain ${r.gain}) at ${r.time_s.toFixed(2)} s`;
  } catch (e) {
    $("sound-message").textContent = e.message;
  }
}

async function start() {
  let sounds;
  try {
    sounds = await api("GET", "/v1/sounds");
  } catch (e) {
    setTimeout(start, 1000);  // no server yet (or no session): try again
    return;
  }
  state.kinds = sounds.kinds;
  if (!sounds.microphone) return;  // this world has no microphone: no panel
  const select = $("sound-kind");
  select.replaceChildren(...sounds.kinds.map((k) => {
    const o = document.createElement("option");
    o.value = o.textContent = k;
    return o;
  }));
  select.value = sounds.cue;
  $("mic-panel").hidden = false;
  $("sound-form").addEventListener("submit", play);
  const loop = async () => {
    await poll();
    setTimeout(loop, kPollMs);
  };
  loop();
}

start();
