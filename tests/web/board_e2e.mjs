// Browser test of the training board (run by CTest as serve_browser_board): writes two fake runs
// with known metrics under OUT/runs (run_a: 37 training points over two stages, 4 validation
// points and one malformed line; run_b: 23 training points, 2 validation points), starts
// `vla board OUT/runs --port 0`, opens the page in headless Chromium (playwright-core) and checks
// what it draws, from the canvases' data-points / data-boundaries and their pixels:
//   - the run list shows both runs, run_a's malformed line counted;
//   - ticking run_b next to run_a draws both on every chart: 37/23 loss, lr and throughput
//     points, 4/2 validation points, both runs' colours on the loss canvas;
//   - run_a's stage boundary (finetune at step 210) is marked;
//   - live: lines appended to run_b's metrics.jsonl while the page is open appear (23 → 28);
//   - Ctrl-C (SIGINT) stops `vla board` cleanly.
// Bounded by --timeout-s (default 40 s). Screenshot OUT/board.png.
//
//   node tests/web/board_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium --out build/board_e2e
import fs from "node:fs";
import path from "node:path";
import { parseArgs, makeLog, makeCheck, waitFor, runMain, runPageTest } from "./lib.mjs";

const log = makeLog("board-e2e");
const check = makeCheck(log);
const COLOURS = { run_a: [0x25, 0x63, 0xeb], run_b: [0xea, 0x58, 0x0c] };  // board.js COLOURS

function trainLine(step, stage, loss) {
  return JSON.stringify({ step, stage, loss, lr: 1e-3 * (1 - step / 1000), grad_norm: 0.5,
                          examples_per_s: 200 + (step % 7) });
}

// run_a: steps 10..370, stage "pretrain" through step 200, "finetune" from 210.
function writeRuns(dir) {
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(path.join(dir, "run_a"), { recursive: true });
  fs.mkdirSync(path.join(dir, "run_b"), { recursive: true });
  const a = [];
  for (let i = 1; i <= 37; i++) {
    const stage = i <= 20 ? "pretrain" : "finetune";
    a.push(trainLine(10 * i, stage, 3 / i));
    if (i % 10 === 0) a.push(JSON.stringify({ step: 10 * i, stage, val_loss: 3.2 / i }));
    if (i === 5) a.push("{ this line is torn");
  }
  a.push(JSON.stringify({ step: 370, stage: "finetune", val_loss: 0.1 }));
  fs.writeFileSync(path.join(dir, "run_a", "metrics.jsonl"), a.join("\n") + "\n");
  fs.writeFileSync(path.join(dir, "run_a", "config.yaml"), "stages: [pretrain, finetune]\n");
  const b = [];
  for (let i = 1; i <= 23; i++) b.push(trainLine(15 * i, "train", 2.5 / Math.sqrt(i)));
  b.push(JSON.stringify({ step: 150, stage: "train", val_loss: 1.0 }));
  b.push(JSON.stringify({ step: 345, stage: "train", val_loss: 0.7 }));
  fs.writeFileSync(path.join(dir, "run_b", "metrics.jsonl"), b.join("\n") + "\n");
}

// `vla board ARGS`; resolves the URL it prints ("vla board: http://...").
const drawnPoints = (page, key) =>
  page.evaluate((k) => JSON.parse(document.getElementById("chart-" + k).dataset.points || "{}"), key);

// Pixels of each run's colour on a canvas (within a small tolerance).
function colourPixels(page, key) {
  return page.evaluate(([k, colours]) => {
    const c = document.getElementById("chart-" + k);
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    const counts = {};
    for (const [run, rgb] of Object.entries(colours)) {
      let n = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (Math.abs(d[i] - rgb[0]) < 12 && Math.abs(d[i + 1] - rgb[1]) < 12 &&
            Math.abs(d[i + 2] - rgb[2]) < 12 && d[i + 3] > 200) n++;
      }
      counts[run] = n;
    }
    return counts;
  }, [key, COLOURS]);
}

async function checkPage(page, args, runsDir) {
  const t = args.timeoutS * 1000;
  await waitFor(() => page.evaluate(() => document.querySelectorAll("#runs input").length === 2), t,
    "both runs listed");
  const listText = await page.textContent("#runs");
  check(listText.includes("run_a") && listText.includes("run_b"), "the run list names run_a and run_b");
  check(/1 malformed line skipped/.test(listText), "run_a's malformed line is counted in the list");
  // run_a is ticked by default; tick run_b too: both on the same axes.
  await waitFor(async () => (await drawnPoints(page, "loss")).run_a === 37, t, "run_a's 37 loss points");
  await page.check('#runs input[data-run="run_b"]');
  const both = await waitFor(async () => {
    const p = await drawnPoints(page, "loss");
    return p.run_a === 37 && p.run_b === 23 ? p : null;
  }, t, "loss points 37 (run_a) and 23 (run_b)");
  check(both.run_a === 37 && both.run_b === 23, "loss chart: 37 + 23 points");
  const val = await drawnPoints(page, "val_loss");
  check(val.run_a === 4 && val.run_b === 2, `validation chart: 4 + 2 points (got ${JSON.stringify(val)})`);
  for (const key of ["lr", "examples_per_s"]) {
    const p = await drawnPoints(page, key);
    check(p.run_a === 37 && p.run_b === 23, `${key} chart: 37 + 23 points (got ${JSON.stringify(p)})`);
  }
  const bounds = await page.evaluate(() => JSON.parse(document.getElementById("chart-loss").dataset.boundaries));
  check(bounds.some((b) => b.run === "run_a" && b.stage === "finetune" && b.step === 210),
    "run_a's stage boundary (finetune at step 210) is marked");
  const pixels = await colourPixels(page, "loss");
  check(pixels.run_a > 100 && pixels.run_b > 100,
    `both runs drawn in their colours on the loss chart (${JSON.stringify(pixels)} pixels)`);

  // Live: training goes on in run_b while the page is open.
  const extra = [];
  for (let i = 24; i <= 28; i++) extra.push(trainLine(15 * i, "train", 2.5 / Math.sqrt(i)));
  fs.appendFileSync(path.join(runsDir, "run_b", "metrics.jsonl"), extra.join("\n") + "\n");
  await waitFor(async () => (await drawnPoints(page, "loss")).run_b === 28, t,
    "run_b's appended lines drawn (23 -> 28 loss points)");
  check(true, "live: run_b grew from 23 to 28 points while the page was open");
  const after = await drawnPoints(page, "loss");
  check(after.run_a === 37, "run_a unchanged at 37 points");
}

async function main() {
  const args = parseArgs(process.argv, { out: "build/board_e2e", timeoutS: 40 },
    { "--timeout-s": ["timeoutS", "number"] });
  fs.mkdirSync(args.out, { recursive: true });
  const runsDir = path.join(args.out, "runs");
  writeRuns(runsDir);
  await runPageTest({
    name: "board", args, serveArgs: ["board", runsDir, "--port", "0"], viewport: { width: 1280, height: 900 },
    log, check, what: "board", body: (page) => checkPage(page, args, runsDir),
  });
}

runMain("board-e2e", main);
