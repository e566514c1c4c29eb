// Browser test of the console's plots, timeline, replay and episode log (run by CTest as
// serve_browser_console): `vla serve` (nav) with the tiny untrained policy and a 160-step
// budget (3.2 s: the e-stop must come before it ends on a loaded machine; longer, the untrained
// policy may collide), headless Chromium through playwright-core. One episode: an instruction,
// a changed instruction, an e-stop, reset and Start, then the step budget ends it. Checked
// against what the server says (GET /v1/trace, /v1/status), not against fixed numbers:
//   - the policy input image has the policy's input size (status.source.image_width/height);
//   - while running, the map overlay draws the current chunk's predicted path from the latest
//     pose (its first point is that tick's position);
//   - after the episode, each action plot (titled with its name and unit: v [m/s], ω [rad/s])
//     drew one executed point per moving tick of the trace, ending at the trace's last action
//     value, and the newest chunk's rows dashed over it; the latency histogram counts one sample
//     per chunk; the timeline has one marker per trace event, in order (instruction ×2, estop,
//     end among them);
//   - moving the scrubber to a tick shows the frame the trace lists for that tick (its frame id),
//     puts the plots' cursor at that tick's time and the replayed robot at that tick's position;
//     clicking the e-stop marker moves the scrubber to its tick;
//   - the download is valid JSON with every tick of the trace.
// Bounded: everything within --timeout-s (default 60 s). Screenshots OUT/console.png (after the
// episode) and OUT/console-replay.png (scrubbed to a tick; docs/images/console.png is the same
// view of a models/nav_demo episode).
//
//   node tests/web/console_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --checkpoint DIR --out build/console_e2e
import fs from "node:fs";
import path from "node:path";
import {
  parseArgs, makeLog, makeCheck, waitFor, sleep, startServer, withConsolePage, runAgainstServer, runMain,
} from "./lib.mjs";

const log = makeLog("console-e2e");
const check = makeCheck(log);
const near = (a, b) => Math.abs(a - b) < 1e-9;

const getJson = (page, url) => page.evaluate(async (u) => (await fetch(u)).json(), url);
const dataOf = (page, sel, key) => page.$eval(sel, (el, k) => el.dataset[k], key);
const stateOf = (page) => page.getAttribute("#state", "data-state");

async function runEpisode(page) {
  await page.fill("#instruction", "go to the medkit");
  await page.click("#send");
  await waitFor(async () => (await stateOf(page)) === "running", 15000, "the episode to run");
  // The changed instruction and the e-stop come first, within a second of the start: the step
  // budget is 3.2 s of simulated time, and on a loaded machine a slow check before them let the
  // budget end the episode first (the e-stop was then refused with 400).
  await sleep(400);
  await page.fill("#instruction", "find the medical kit");
  await page.click("#send");
  await sleep(300);
  await page.click("#estop");
  await waitFor(async () => (await stateOf(page)) === "estopped", 15000, "the e-stop");
  await page.click("#reset");
  await page.click("#start");
  // Live: the predicted path of the current chunk, from the latest pose the page has.
  // Read in one turn of the page: the path, the tick it was drawn from and how many ticks came
  // since (ticks keep arriving between a draw and this read, more so on a loaded machine).
  const live = await waitFor(() => page.evaluate(() => {
    const overlay = document.getElementById("map-overlay");
    const path = JSON.parse(overlay.dataset.trajectory || "[]");
    const ticks = window.vlaConsole.trace.ticks;
    const from = ticks.findIndex((t) => String(t.i) === overlay.dataset.trajectoryTick);
    return path.length > 1 && from >= 0
      ? { path, at: ticks[from].position, behind: ticks.length - 1 - from } : null;
  }), 15000, "the predicted path on the map");
  check(near(live.path[0][0], live.at[0]) && near(live.path[0][1], live.at[1]) && live.behind <= 25,
    `the predicted path starts at the robot's position at the latest tick it was drawn for ` +
    `(${JSON.stringify(live.path[0])}, ${live.behind} ticks since)`);
  await waitFor(async () => (await stateOf(page)) === "done", 30000, "the step budget to end the episode");
}

async function checkPlots(page, trace, status) {
  const names = trace.action_names;
  check(names.length === 2 && trace.action_units[0] === "m/s" && trace.action_units[1] === "rad/s",
    `the trace names nav's actions with units (${names} ${trace.action_units})`);
  const moving = trace.ticks.filter((t) => t.action.length > 0);
  for (let d = 0; d < names.length; d++) {
    const sel = `#plot-action-${d}`;
    const series = JSON.parse(await dataOf(page, sel, "series"));
    const title = `${await dataOf(page, sel, "title")} [${await dataOf(page, sel, "unit")}]`;
    const executed = series[0];
    const lastAction = moving[moving.length - 1];
    check(executed.n === moving.length,
      `${title}: ${executed.n} executed points drawn, one per moving tick of the trace (${moving.length})`);
    check(near(executed.last[0], lastAction.t) && near(executed.last[1], lastAction.action[d]),
      `${title}: the last point is the trace's last action (${JSON.stringify(executed.last)})`);
    const chunk = series.find((s) => s.label.startsWith("chunk #"));
    const newest = trace.chunks[trace.chunks.length - 1];
    check(chunk && chunk.label === `chunk #${newest.sequence}` && chunk.n === newest.rows.length,
      `${title}: the newest chunk (#${newest.sequence}, ${newest.rows.length} rows) is overlaid`);
  }
  const titles = await page.$$eval("#plots canvas", (cs) => cs.map((c) => `${c.dataset.title} [${c.dataset.unit}]`));
  check(titles[0] === "v [m/s]" && titles[1] === "ω [rad/s]", `the action plots are titled ${titles.slice(0, 2)}`);
  const samples = Number(await dataOf(page, "#plot-latency-hist", "samples"));
  const counts = JSON.parse(await dataOf(page, "#plot-latency-hist", "counts"));
  check(samples === trace.chunks.length && counts.reduce((a, b) => a + b, 0) === samples,
    `the latency histogram holds one sample per chunk (${samples} of ${trace.chunks.length})`);
  const policy = await page.$eval("#policy-image", (img) => [img.naturalWidth, img.naturalHeight]);
  check(policy[0] === status.source.image_width && policy[1] === status.source.image_height,
    `the policy input image is ${policy.join("×")}, the policy's input size`);
}

async function checkTimeline(page, trace) {
  const markers = await page.$$eval("#timeline .tl-marker", (ms) => ms.map((m) => ({ kind: m.dataset.kind, tick: Number(m.dataset.tick) })));
  check(markers.length === trace.events.length,
    `the timeline has ${markers.length} markers, one per trace event (${trace.events.length})`);
  check(markers.every((m, i) => m.kind === trace.events[i].kind && m.tick === trace.events[i].tick),
    `the markers are the trace's events in order (${markers.map((m) => m.kind).join(", ")})`);
  const kinds = markers.map((m) => m.kind);
  check(kinds.filter((k) => k === "instruction").length === 2 && kinds.includes("estop") && kinds[kinds.length - 1] === "end",
    "two instructions, the e-stop and the end are marked");
}

async function checkReplay(page, trace) {
  const tick = trace.frames[Math.min(3, trace.frames.length - 1)].tick + 2;
  const expected = trace.frames.filter((f) => f.tick <= tick).pop().id;
  await page.$eval("#scrubber", (el, v) => { el.value = String(v); el.dispatchEvent(new Event("input")); }, tick);
  await waitFor(async () => (await dataOf(page, "#replay-frame", "tick")) === String(tick), 15000, "the replayed frame");
  const frameId = await dataOf(page, "#replay-frame", "frameId");
  check(frameId === String(expected), `scrubbed to tick ${tick}: frame #${frameId} shown, the trace's frame for it (#${expected})`);
  const at = trace.ticks.find((t) => t.i === tick);
  const cursor = Number(await dataOf(page, "#plot-action-0", "cursor"));
  check(near(cursor, at.t), `the plots' cursor is at tick ${tick}'s time (${cursor} s)`);
  const pose = JSON.parse(await dataOf(page, "#map-overlay", "replayPose"));
  check(near(pose[0], at.position[0]) && near(pose[1], at.position[1]), `the map shows the robot at tick ${tick}'s position`);
  await page.screenshot({ path: path.join(args.out, "console-replay.png"), fullPage: true });
  const estop = trace.events.find((e) => e.kind === "estop");
  await page.click(`#timeline .tl-marker[data-kind="estop"]`);
  await waitFor(async () => (await page.$eval("#scrubber", (el) => el.value)) === String(estop.tick), 10000,
    "the e-stop marker to move the scrubber");
  check(true, `clicking the e-stop marker replays from its tick (${estop.tick})`);
}

async function checkDownload(page, trace) {
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#trace-download")]);
  const file = await download.path();
  const doc = JSON.parse(fs.readFileSync(file, "utf8"));
  check(download.suggestedFilename() === `episode-${trace.episode}.json`, `the download is ${download.suggestedFilename()}`);
  check(doc.ticks.length === trace.ticks_total && doc.ticks.every((t, i) => t.i === i),
    `the downloaded log is JSON with all ${doc.ticks.length} ticks`);
  check(doc.events.length === trace.events.length && doc.latency_s.length === doc.chunks.length,
    "it has the events and one latency sample per chunk");
}

let args;

async function run(server) {
  await withConsolePage(args, server, "console", log, async (page) => {
    await runEpisode(page);
    const trace = await waitFor(async () => {
      const t = await getJson(page, "/v1/trace");
      const seen = await page.evaluate(() => window.vlaConsole.trace.ticks.length);
      return t.ended && seen === t.ticks_total && t.ticks.length === t.ticks_total ? t : null;
    }, 5000, "the page to hold the whole trace");
    await sleep(500);  // one more render with everything
    log(`trace: ${trace.ticks_total} ticks, ${trace.chunks.length} chunks, ${trace.events.length} events, ${trace.frames.length} frames`);
    const status = await getJson(page, "/v1/status");
    await checkPlots(page, trace, status);
    await checkTimeline(page, trace);
    await page.screenshot({ path: path.join(args.out, "console.png"), fullPage: true });
    await checkReplay(page, trace);
    await checkDownload(page, trace);
  });
}

async function main() {
  args = parseArgs(process.argv, { out: "console-e2e-out", timeoutS: 60 }, { "--timeout-s": ["timeoutS", "number"] });
  if (!args.checkpoint) throw new Error("--checkpoint DIR is required");
  fs.mkdirSync(args.out, { recursive: true });
  // 100 steps: 2 s of motion at 50 Hz, then the robot ends the episode by timeout.
  const serveArgs = ["serve", "--port", "0", "--seed", "3", "--target", "medkit",
                     "--checkpoint", args.checkpoint, "--set", "robot.max_steps=160"];
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 30, stderr: "tail" });
  await runAgainstServer("console-e2e", server, args.timeoutS, () => run(server));
}

runMain("console-e2e", main);
