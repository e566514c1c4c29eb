// Browser test of the dataset viewer (run by CTest as serve_browser_view): starts
// `vla view DATASET --port 0` on the folder make_view_dataset wrote (tests/serve/view_dataset.h:
// two episodes, 40 and 25 steps; the first with cameras front + overhead, depth, 0.75 s of
// sound and annotations; a frame set of 10 rows; 3 QA rows), opens the page in headless
// Chromium (playwright-core) and checks what it draws against the endpoints and the data:
//   - the episode table's rows equal GET /v1/episodes (index, instruction, steps, outcome,
//     seed, target);
//   - every camera and the depth show step 0; moving the scrubber to 17 shows step 17 in every
//     view (data-t), and the front picture's pixels are the ones written for step 17 (the moving
//     square is at x = 17..28), not step 0's;
//   - the state and action plots draw one point per step for every dimension, named as the
//     nav world names them;
//   - the waveform is drawn (800 buckets over 12000 samples, blue pixels on the canvas) and the
//     audio element has the WAV; the annotations' caption is shown;
//   - picking episode 2 redraws the plots with 25 points and hides the sound;
//   - the frame-set filter: category "stop" shows the 2 stop frames, text "medical" 3 frames;
//   - Ctrl-C (SIGINT) stops `vla view` cleanly.
// Bounded by --timeout-s (default 45 s). Screenshot OUT/view.png (docs/images/view.png).
//
//   node tests/web/view_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --dataset build/tests/serve/view_e2e/dataset --out build/tests/serve/view_e2e
import fs from "node:fs";
import path from "node:path";
import { parseArgs, makeLog, makeCheck, waitFor, runMain, runPageTest } from "./lib.mjs";

const log = makeLog("view-e2e");
const check = makeCheck(log);

const attr = (page, selector, name) => page.getAttribute(selector, name).catch(() => null);

// The data-t of every camera <img>, by camera name.
const shownSteps = (page) => page.evaluate(() =>
  Object.fromEntries([...document.querySelectorAll("#cameras img")].map((i) => [i.dataset.camera, i.dataset.t])));

// Pixel (x, y) of the picture a camera <img> shows, at its natural size.
const pixelOf = (page, camera, x, y) => page.evaluate(([cam, px, py]) => {
  const img = document.querySelector(`#cameras img[data-camera="${cam}"]`);
  const c = document.createElement("canvas");
  c.width = img.naturalWidth;
  c.height = img.naturalHeight;
  const ctx = c.getContext("2d");
  ctx.drawImage(img, 0, 0);
  return [...ctx.getImageData(px, py, 1, 1).data];
}, [camera, x, y]);

const plotDrawn = (page, id) => page.evaluate((i) => {
  const c = document.getElementById(i);
  return c ? { length: Number(c.dataset.length), points: JSON.parse(c.dataset.points || "{}") } : null;
}, id);

async function checkEpisodes(page, api, t) {
  const list = (await api("/v1/episodes")).episodes;
  await waitFor(() => page.evaluate(() => document.querySelectorAll("#episodes tbody tr").length === 2), t,
    "the episode table's two rows");
  const rows = await page.evaluate(() => [...document.querySelectorAll("#episodes tbody tr")].map((tr) =>
    [tr.dataset.index, ...[...tr.cells].map((c) => c.textContent)]));
  check(rows.length === list.length, `the table has one row per episode (${rows.length})`);
  list.forEach((e, i) => {
    const [index, , instruction, steps, outcome, seed, target] = rows[i];
    const want = [String(e.index), e.instruction, String(e.length), e.success ? "success" : "failure",
      String(e.seed), e.target];
    check(JSON.stringify([index, instruction, steps, outcome, seed, target]) === JSON.stringify(want),
      `row ${i} equals /v1/episodes: ${want.join(" | ")}`);
  });
}

async function checkScrubber(page, t) {
  await waitFor(async () => {
    const s = await shownSteps(page);
    return s.front === "0" && s.overhead === "0" && s.front_depth === "0";
  }, t, "front, overhead and depth showing step 0");
  check(true, "every camera and the depth show step 0");
  const before = await pixelOf(page, "front", 20, 20);
  // view_dataset.cpp: red and green say gradient or square, blue is 6 * t.
  check(Math.abs(before[0] - 80) <= 2 && Math.abs(before[1] - 100) <= 2 && before[2] <= 2,
    `front at step 0, pixel (20, 20) is the gradient with blue 0 (${before.slice(0, 3)})`);
  await page.evaluate(() => {
    const s = document.getElementById("scrubber");
    s.value = "17";
    s.dispatchEvent(new Event("input", { bubbles: true }));
  });
  await waitFor(async () => {
    const s = await shownSteps(page);
    return s.front === "17" && s.overhead === "17" && s.front_depth === "17";
  }, t, "every view showing step 17 after the scrubber moved");
  check(true, "moving the scrubber to 17 shows step 17 in front, overhead and depth");
  const after = await pixelOf(page, "front", 20, 20);
  check(Math.abs(after[0] - 240) <= 2 && Math.abs(after[1] - 200) <= 2 && Math.abs(after[2] - 102) <= 2,
    `front at step 17, pixel (20, 20) is the moving square with blue 6 * 17 (${after.slice(0, 3)})`);
  const label = await page.textContent("#step-label");
  check(label.startsWith("step 17 / 39"), `the step label says "${label}"`);
}

async function checkPlots(page, length, t) {
  const expected = { "plot-state": ["x", "y", "yaw", "v", "omega"], "plot-actions": ["v", "omega"] };
  for (const [id, names] of Object.entries(expected)) {
    const drawn = await waitFor(async () => {
      const d = await plotDrawn(page, id);
      return d && d.length === length ? d : null;
    }, t, `${id} drawn over ${length} steps`);
    check(JSON.stringify(Object.keys(drawn.points)) === JSON.stringify(names),
      `${id} names its dimensions ${names.join(", ")}`);
    check(Object.values(drawn.points).every((n) => n === length),
      `${id}: ${length} points for every dimension (${JSON.stringify(drawn.points)})`);
  }
}

async function checkSound(page, t) {
  await waitFor(async () => (await attr(page, "#waveform", "data-buckets")) === "800", t, "the waveform drawn");
  const samples = await attr(page, "#waveform", "data-samples");
  check(samples === "12000", `the waveform covers the 12000 samples (${samples})`);
  const blue = await page.evaluate(() => {
    const c = document.getElementById("waveform");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 2] > 200 && d[i] < 90 && d[i + 1] < 140) n++;
    return n;
  });
  check(blue > 500, `the waveform is drawn in blue (${blue} pixels)`);
  // The browser parsed the served WAV: its duration is the 12000 samples at 16 kHz.
  const duration = await waitFor(() => page.evaluate(() => {
    const a = document.getElementById("audio");
    return a.readyState >= 1 && isFinite(a.duration) ? a.duration : 0;
  }), t, "the audio element to load the WAV's header");
  check(Math.abs(duration - 0.75) < 0.01, `the audio element plays the WAV: ${duration} s`);
  check(!(await page.isHidden("#play")), "the play button is shown");
  const caption = await page.textContent('#annotations dd[data-key="caption"]');
  check(caption === "a robot rings a bell and drives to the ball", `the caption is shown ("${caption}")`);
}

async function checkFrames(page, api, t) {
  const items = () => page.evaluate(() => [...document.querySelectorAll("#frames .frame-item")].map((f) => f.dataset.category));
  await waitFor(async () => (await items()).length === 10, t, "the 10 frames listed");
  const stopCount = (await api("/v1/frames?category=stop")).count;
  await page.selectOption("#frame-category", "stop");
  const stops = await waitFor(async () => { const c = await items(); return c.length === stopCount ? c : null; }, t,
    `${stopCount} frames after filtering on "stop"`);
  check(stops.length === 2 && stops.every((c) => c === "stop"), `category "stop" shows its ${stops.length} frames`);
  await page.selectOption("#frame-category", "");
  await page.fill("#frame-text", "medical");
  await waitFor(async () => (await items()).length === 3, t, "3 frames whose instruction says medical");
  check(true, 'text "medical" shows the 3 frames of the medical kit');
  await page.fill("#frame-text", "");
  await waitFor(async () => (await items()).length === 10, t, "all 10 frames again");
}

async function checkPage(page, url, args) {
  const t = args.timeoutS * 1000;
  const api = async (p) => (await fetch(new URL(p, url))).json();
  await waitFor(async () => (await attr(page, "#connection", "data-state")) === "online", t, "the page online");
  await checkEpisodes(page, api, t);
  await checkPlots(page, 40, t);
  await checkScrubber(page, t);
  await checkSound(page, t);
  await page.click('#episodes tbody tr[data-index="1"]');
  await checkPlots(page, 25, t);
  await waitFor(() => page.isHidden("#sound"), t, "the sound hidden for the episode without one");
  check(true, "episode 1 has no sound: no waveform shown");
  await checkFrames(page, api, t);
  // The screenshot: episode 0 at step 17, all frames.
  await page.click('#episodes tbody tr[data-index="0"]');
  await checkPlots(page, 40, t);
  await page.evaluate(() => window.vlaView.setStep(17));
  await waitFor(async () => (await shownSteps(page)).front === "17", t, "step 17 for the screenshot");
}

async function main() {
  const args = parseArgs(process.argv, { out: "build/view_e2e", dataset: "", timeoutS: 45 },
    { "--timeout-s": ["timeoutS", "number"], "--dataset": ["dataset", "string"] });
  fs.mkdirSync(args.out, { recursive: true });
  if (!args.dataset || !fs.existsSync(path.join(args.dataset, "episodes.hdf5"))) {
    throw new Error(`--dataset ${args.dataset}: no episodes.hdf5 (run make_view_dataset first)`);
  }
  await runPageTest({
    name: "view", args, serveArgs: ["view", args.dataset, "--port", "0"], viewport: { width: 1280, height: 1000 },
    log, check, what: "viewer", body: (page, address) => checkPage(page, address, args),
  });
}

runMain("view-e2e", main);
