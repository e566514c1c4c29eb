// Replay of the episode after it ran: a scrubber over the trace's ticks that shows the camera
// frame recorded at that tick (GET /v1/trace/frame?tick=T) and tells the console to draw the map
// and the plots at that tick; and the episode log download (GET /v1/trace/log). While the
// episode runs the scrubber is off and everything shows live.
// The replayed frame's <img> carries data-tick (the tick asked for) and data-frame-id (the
// server's X-Frame-Id of the frame it sent).

export class Replay {
  // el: {scrubber, frame, info, live, download}; fetchRaw(path) → Response (with the token);
  // onChange() redraws the console.
  constructor(el, fetchRaw, onChange) {
    this.el = el;
    this.fetchRaw = fetchRaw;
    this.onChange = onChange;
    this.tick = null;       // the replayed tick, null = live
    this.enabled = false;
    this.loading = 0;       // request counter: only the newest answer is shown
    this.url = null;
    el.scrubber.addEventListener("input", () => this.seek(Number(el.scrubber.value)));
    el.live.addEventListener("click", () => this.stop());
    el.download.addEventListener("click", () => this.download());
  }

  // Called with every trace update: the scrubber spans the ticks, and is usable only when the
  // episode is not running.
  update(trace, running) {
    const ticks = trace.ticks;
    const last = ticks.length ? ticks[ticks.length - 1].i : 0;
    this.el.scrubber.max = String(last);
    this.enabled = !running && ticks.length > 0;
    this.el.scrubber.disabled = !this.enabled;
    this.el.live.disabled = this.tick === null;
    this.el.download.disabled = ticks.length === 0;
    if (!this.enabled && this.tick !== null) this.stop();
    if (this.tick === null) {
      this.el.scrubber.value = String(last);
      this.el.info.textContent = this.enabled
        ? "episode over: drag to replay camera, map and plots"
        : running ? "live (replay after the episode)" : "no episode yet";
    }
  }

  async seek(tick) {
    if (!this.enabled) return;
    this.tick = tick;
    this.el.scrubber.value = String(tick);
    this.el.live.disabled = false;
    this.el.frame.parentElement.hidden = false;
    this.onChange();
    const ask = ++this.loading;
    try {
      const res = await this.fetchRaw(`/v1/trace/frame?tick=${tick}`);
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      const blob = await res.blob();
      if (ask !== this.loading) return;  // a newer seek is on its way
      const url = URL.createObjectURL(blob);
      if (this.url) URL.revokeObjectURL(this.url);
      this.url = url;
      this.el.frame.src = url;
      this.el.frame.dataset.tick = String(tick);
      this.el.frame.dataset.frameId = res.headers.get("X-Frame-Id") || "";
      this.el.info.textContent = `replaying tick ${tick} · frame #${this.el.frame.dataset.frameId} ` +
        `(rendered at tick ${res.headers.get("X-Tick")})`;
    } catch (e) {
      this.el.info.textContent = `tick ${tick}: no frame (${e.message})`;
    }
  }

  stop() {
    this.tick = null;
    this.loading++;
    this.el.frame.parentElement.hidden = true;
    this.el.live.disabled = true;
    this.onChange();
  }

  async download() {
    try {
      const res = await this.fetchRaw("/v1/trace/log");
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      const name = (res.headers.get("Content-Disposition") || "").match(/filename="([^"]+)"/);
      const url = URL.createObjectURL(await res.blob());
      const a = document.createElement("a");
      a.href = url;
      a.download = name ? name[1] : "episode.json";
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
    } catch (e) {
      this.el.info.textContent = `download failed: ${e.message}`;
    }
  }
}
