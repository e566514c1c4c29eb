// Browser test of a world with several cameras and an arm (run by CTest as serve_browser_world):
// `vla serve --task tabletop` with a tiny untrained policy of the tabletop's shape (front camera +
// joint state -> 10 x 7 joint targets; `serve_tiny_policy DIR --world tabletop`), headless
// Chromium through playwright-core. From what the server says (/v1/scene), it checks what the
// page draws:
//   - one picture per camera the world declares (overhead and front), each receiving frames, at
//     the declared size, not blank (a spread of pixel values), the policy's input labelled;
//   - under an instruction the steps advance;
//   - the map draws the arm: at the canvas positions of its links' segments (data-arm) the
//     pixels are the arm's colour; and the chunk's predicted path, the tool positions the
//     server predicts (/v1/trace chunks' `path`).
// Bounded: everything within --timeout-s (default 55 s). Screenshot OUT/world-tabletop.png.
//
//   node tests/web/world_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --checkpoint DIR --out build/world_e2e [--task tabletop]
import fs from "node:fs";
import path from "node:path";
import {
  parseArgs, makeLog, makeCheck, waitFor, startServer, withConsolePage, runAgainstServer, runMain,
} from "./lib.mjs";

const log = makeLog("world-e2e");
const check = makeCheck(log);

// Every camera picture on the page: its camera, frames, natural size and pixel spread.
function pictures(page) {
  return page.evaluate(async () => {
    const imgs = [document.getElementById("camera"), ...document.querySelectorAll("#camera-grid img")];
    const visible = imgs.filter((img) => img.offsetParent !== null);
    // A frame may be arriving: wait until the current one is decoded (a newer src rejects).
    await Promise.all(visible.map((img) => (img.src ? img.decode().catch(() => {}) : null)));
    return visible.map((img) => {
      let range = 0;
      if (img.complete && img.naturalWidth > 0) {
        const c = document.createElement("canvas");
        c.width = img.naturalWidth; c.height = img.naturalHeight;
        const ctx = c.getContext("2d");
        ctx.drawImage(img, 0, 0);
        const d = ctx.getImageData(0, 0, c.width, c.height).data;
        let lo = 255, hi = 0;
        for (let i = 0; i < d.length; i += 4) {
          for (let k = 0; k < 3; k++) { lo = Math.min(lo, d[i + k]); hi = Math.max(hi, d[i + k]); }
        }
        range = hi - lo;
      }
      return { camera: img.dataset.camera || "", frames: Number(img.dataset.frames || 0),
               width: img.naturalWidth, height: img.naturalHeight, range };
    });
  });
}

// The arm on the map: at each link segment's midpoint (data-arm, canvas pixels) is the pixel the
// arm's colour (#0f172a)? Returns [segments, hits].
function armOnMap(page) {
  return page.evaluate(() => {
    const canvas = document.getElementById("map");
    const points = JSON.parse(canvas.dataset.arm || "[]");
    const ctx = canvas.getContext("2d");
    let hits = 0;
    for (let i = 1; i < points.length; i++) {
      const x = Math.round((points[i - 1][0] + points[i][0]) / 2);
      const y = Math.round((points[i - 1][1] + points[i][1]) / 2);
      const d = ctx.getImageData(x, y, 1, 1).data;
      if (Math.abs(d[0] - 15) + Math.abs(d[1] - 23) + Math.abs(d[2] - 42) < 30 && d[3] > 200) hits++;
    }
    return [Math.max(points.length - 1, 0), hits];
  });
}

async function run(args, server) {
  await withConsolePage(args, server, "world", log, async (page) => {

  // What the server says the world has.
  const scene = await page.evaluate(async () => (await fetch("/v1/scene")).json());
  const cameras = scene.cameras || [];
  log("world", scene.world, "cameras", JSON.stringify(cameras));
  check(scene.world === args.task, `the scene is the ${args.task} world's`);
  check(cameras.length >= 2, `the world declares several cameras (${cameras.map((c) => c.name).join(", ")})`);
  const policyCamera = cameras.find((c) => c.policy_input);
  check(policyCamera !== undefined, "one of them is the policy's input");

  // One picture per camera, all live, at the declared size, not blank.
  const ready = async () => {
    const list = await pictures(page);
    return list.length === cameras.length && list.every((p) => p.frames >= 3 && p.width > 0) ? list : null;
  };
  const shown = await waitFor(ready, 20000, `${cameras.length} camera pictures with 3 frames each`);
  log("pictures", JSON.stringify(shown));
  for (const c of cameras) {
    const p = shown.find((s) => s.camera === c.name);
    check(p !== undefined, `camera ${c.name} is shown`);
    check(p.width === c.width && p.height === c.height, `camera ${c.name} is ${c.width}×${c.height} (${p.width}×${p.height})`);
    check(p.range > 40, `camera ${c.name} is not blank (pixel spread ${p.range})`);
  }
  const label = await page.textContent("#camera-label");
  check(!(await page.$eval("#camera-label", (e) => e.hidden)) && label.includes(policyCamera.name) &&
    label.includes("policy input"), `the big picture is labelled as the policy's input ("${label}")`);

  // The episode runs.
  await page.fill("#instruction", "put the red cube in the bin");
  await page.click("#send");
  await waitFor(async () => Number(await page.textContent("#steps")) >= 10, 15000, "10 control steps");
  check(true, "steps advance under the instruction");

  // The arm is drawn where its links are.
  check((scene.links || []).length >= 3, `the scene has the arm's links (${(scene.links || []).length})`);
  const [segments, hits] = await waitFor(async () => {
    const r = await armOnMap(page);
    return r[0] > 0 ? r : null;
  }, 5000, "the map to draw the arm");
  check(segments === scene.links.length - 1, `the map drew ${segments} arm segments from the scene's links`);
  check(hits * 2 >= segments, `the arm's colour lies under ${hits} of its ${segments} segment midpoints`);

  // The predicted path of the arm's chunk on the map: the tool's positions the server predicts
  // from the world's kinematics (a chunk's `path` in /v1/trace), drawn from the tool onwards.
  const drawn = await waitFor(async () => {
    const t = await page.$eval("#map-overlay", (c) => JSON.parse(c.dataset.trajectory || "[]"));
    return t.length > 1 ? t : null;
  }, 10000, "the arm's predicted path on the map");
  const trace = await page.evaluate(async () => (await fetch("/v1/trace")).json());
  const predicted = trace.chunks.flatMap((c) => c.path || []).map((p) => `${p[0]},${p[1]}`);
  const onPath = drawn.slice(1).filter((p) => predicted.includes(`${p[0]},${p[1]}`)).length;
  check(trace.chunks.length > 0 && trace.chunks.every((c) => (c.path || []).length === c.rows.length),
    `every traced chunk carries one predicted tool position per row (${trace.chunks.length} chunks)`);
  check(onPath === drawn.length - 1,
    `the drawn path's ${drawn.length - 1} points are the server's predicted tool positions (${onPath} found)`);

  // The target picker lists the world's targets; New episode starts the one picked (and the
  // server survives it: the tabletop env rebuilds its renderer on reset).
  const options = await page.$$eval("#target-pick option", (os) => os.map((o) => o.value));
  check(JSON.stringify(options) === JSON.stringify(scene.targets || []),
    `the target picker lists the world's targets (${options.join(", ")})`);
  const next = options.find((t) => t !== scene.target);
  check(next !== undefined, "the world has a second target to pick");
  await page.selectOption("#target-pick", next);
  await page.click("#episode");
  await waitFor(async () => (await page.textContent("#target")).includes(next.replace(/_/g, " ")) ||
    (await page.textContent("#target")).includes(next), 10000, `the status to show target ${next}`);
  const status = await (await fetch(new URL("/v1/status", page.url()))).json();
  check(status.target === next, `the new episode's target is ${next} (${status.target})`);
  await waitFor(async () => (await pictures(page)).length === cameras.length, 10000,
    "camera pictures after the new episode");
  await page.screenshot({ path: path.join(args.out, `world-${args.task}.png`), fullPage: true });
  });
}

async function main() {
  const args = parseArgs(process.argv, { out: "world-e2e-out", task: "tabletop", timeoutS: 55 },
    { "--task": ["task", "string"], "--timeout-s": ["timeoutS", "number"] });
  if (!args.checkpoint) throw new Error("--checkpoint DIR is required");
  fs.mkdirSync(args.out, { recursive: true });
  const serveArgs = ["serve", "--port", "0", "--task", args.task, "--seed", "3", "--checkpoint", args.checkpoint];
  // 30 s for the URL (within the 55 s bound); the stderr tail goes into an early-exit error.
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 30, stderr: "tail" });
  await runAgainstServer("world-e2e", server, args.timeoutS, () => run(args, server));
}

runMain("world-e2e", main);
