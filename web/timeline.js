// The episode timeline: a bar over the episode's time with one marker per event of the trace
// (instruction changes, JSON commands, safety interventions, the end), spans where the robot was
// stopped, and the replay cursor. Markers are buttons: a click asks to replay from that tick.
// Each marker carries data-kind, data-tick and data-t (episode seconds); the bar data-events (how
// many markers) and data-duration.

const kColours = {
  instruction: "#2563eb", command: "#7c3aed", end: "#15803d",
  estop: "#b91c1c", collision: "#b91c1c", fall: "#b91c1c", workspace: "#b91c1c",
  stale: "#b45309", non_finite: "#b91c1c",
};

function colourOf(kind) {
  return kColours[kind] || "#d97706";  // clamps and other non-latching interventions
}

// Spans of consecutive stopped ticks, as [t0, t1] pairs.
function stoppedSpans(ticks) {
  const spans = [];
  let start = null;
  for (const t of ticks) {
    if (t.stopped && start === null) start = t.t;
    if (!t.stopped && start !== null) { spans.push([start, t.t]); start = null; }
  }
  if (start !== null && ticks.length) spans.push([start, ticks[ticks.length - 1].t]);
  return spans;
}

// Redraws `bar` (a positioned element) for `trace` ({ticks, events}); `cursor` is the replayed
// tick's time or null; `onPick(tick)` is called when a marker is clicked.
export function drawTimeline(bar, trace, cursor, onPick) {
  const ticks = trace.ticks;
  const lastT = ticks.length ? ticks[ticks.length - 1].t : 0;
  const duration = Math.max(lastT, ...trace.events.map((e) => e.t), 1e-3);
  const pct = (t) => `${Math.max(0, Math.min(100, (100 * t) / duration))}%`;
  const parts = [];
  for (const [t0, t1] of stoppedSpans(ticks)) {
    const span = document.createElement("div");
    span.className = "tl-stopped";
    span.style.left = pct(t0);
    span.style.width = `${Math.max(0.2, (100 * (t1 - t0)) / duration)}%`;
    span.title = `stopped ${t0.toFixed(2)}–${t1.toFixed(2)} s`;
    parts.push(span);
  }
  for (const e of trace.events) {
    const m = document.createElement("button");
    m.type = "button";
    m.className = "tl-marker";
    m.dataset.kind = e.kind;
    m.dataset.tick = String(e.tick);
    m.dataset.t = String(e.t);
    m.style.left = pct(e.t);
    m.style.background = colourOf(e.kind);
    const times = e.count > 1 ? ` ×${e.count} until t=${e.last_t.toFixed(2)} s` : "";
    m.title = `t=${e.t.toFixed(2)} s · ${e.kind.replace(/_/g, " ")}${times}${e.text ? ": " + e.text : ""}`;
    m.setAttribute("aria-label", m.title);
    m.addEventListener("click", () => onPick(e.tick));
    parts.push(m);
  }
  if (typeof cursor === "number") {
    const c = document.createElement("div");
    c.className = "tl-cursor";
    c.style.left = pct(cursor);
    parts.push(c);
  }
  bar.replaceChildren(...parts);
  bar.dataset.events = String(trace.events.length);
  bar.dataset.duration = String(duration);
}

// The legend under the bar: one entry per kind present.
export function drawTimelineLegend(box, events) {
  const kinds = [...new Set(events.map((e) => e.kind))];
  box.replaceChildren(...kinds.map((k) => {
    const span = document.createElement("span");
    span.className = "tl-key";
    const dot = document.createElement("i");
    dot.style.background = colourOf(k);
    const n = events.filter((e) => e.kind === k).reduce((sum, e) => sum + (e.count || 1), 0);
    span.append(dot, ` ${k.replace(/_/g, " ")} ×${n}`);
    return span;
  }));
}
