// Browser test of the episode history table and the model card (run by CTest as
// serve_browser_history): `vla serve` (nav) with the tiny untrained policy and a 60-step budget,
// headless Chromium through playwright-core. Episode 1 runs out of steps (the robot ends it:
// "timeout"), episode 2 is e-stopped and replaced by New episode ("estop"). Then, against
// GET /v1/episodes:
//   - the table has one row per listed episode, newest first, with the API's outcome per row and
//     the e-stop's reason in its outcome cell; the success rate above it (0 of 2);
//   - the model card, opened, shows /v1/info's head;
//   - the Reached row shows /v1/status's robot.reached; the "faster than real time" switch sets
//     it on the server, and episode 3 then runs its 60 steps with the clock ahead of the wall
//     (the status's speed-up > 1.05 — real time gives exactly 1 — and the label shows it).
// Bounded: everything within --timeout-s (default 45 s). Screenshot OUT/history.png.
//
//   node tests/web/history_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --checkpoint DIR --out build/history_e2e
import fs from "node:fs";
import path from "node:path";
import {
  parseArgs, makeLog, makeCheck, waitFor, startServer, withConsolePage, runAgainstServer, runMain,
} from "./lib.mjs";

const log = makeLog("history-e2e");
const check = makeCheck(log);

const tableRows = (page) => page.$$eval("#episodes tbody tr", (trs) => trs.map((tr) => ({
  episode: Number(tr.dataset.episode),
  outcome: tr.querySelector("td.outcome").dataset.outcome,
  text: tr.querySelector("td.outcome").textContent,
})));

async function run(args, server) {
  await withConsolePage(args, server, "history", log, async (page) => {
  check((await tableRows(page)).length === 0, "no rows before any episode ended");

  // Episode 1: the step budget ends it.
  await page.fill("#instruction", "go to the medkit");
  await page.click("#send");
  await waitFor(async () => (await page.getAttribute("#state", "data-state")) === "done", 15000,
    "episode 1 to run out of steps");
  await waitFor(async () => (await tableRows(page)).length === 1, 5000, "episode 1 in the table");
  await page.click("#episode");
  await waitFor(async () => (await page.textContent("#episode-number")).trim() === "2", 5000, "episode 2");

  // Episode 2: e-stopped, then replaced.
  await page.fill("#instruction", "go to the medkit");
  await page.click("#send");
  await waitFor(async () => (await page.getAttribute("#state", "data-state")) === "running", 5000,
    "episode 2 running");
  await page.click("#estop");
  await waitFor(async () => (await page.getAttribute("#state", "data-state")) === "estopped", 5000,
    "the e-stop");
  await page.click("#episode");

  const history = await waitFor(async () => {
    const list = await page.evaluate(async () => (await fetch("/v1/episodes")).json());
    return list.episodes.length === 2 ? list : null;
  }, 5000, "two finished episodes in /v1/episodes");
  log("episodes", JSON.stringify(history.episodes.map((e) => [e.episode, e.outcome, e.reason, e.steps])));
  check(history.episodes[0].outcome === "timeout" && history.episodes[1].outcome === "estop",
    `the API lists a timeout then an e-stop (${history.episodes.map((e) => e.outcome).join(", ")})`);
  const table = await waitFor(async () => {
    const rows = await tableRows(page);
    return rows.length === history.episodes.length ? rows : null;
  }, 5000, "the history table to show the API's rows");
  check(table.length === 2, `the table has ${table.length} rows, as the API`);
  const expected = [...history.episodes].reverse();  // the table is newest first
  check(table.every((r, i) => r.episode === expected[i].episode && r.outcome === expected[i].outcome),
    `the table's rows are the API's, newest first (${JSON.stringify(table)})`);
  check(table[0].text.includes("e-stop") && table[0].text.includes(history.episodes[1].reason),
    `the e-stopped row says why ("${table[0].text}")`);
  check(table[1].text.includes("timeout") && table[1].text.includes("step budget"),
    `the timed-out row says why ("${table[1].text}")`);
  const rate = await page.textContent("#success-rate");
  check(rate.includes("0 %") && rate.includes("0 / 2"), `the success rate is shown ("${rate}")`);

  // Model card: /v1/info's head, in the opened panel.
  const info = await page.evaluate(async () => (await fetch("/v1/info")).json());
  await page.click("#model-card summary");
  const card = await page.$eval("#model-facts", (dl) => {
    const dd = dl.querySelector('dd[data-field="Head"]');
    return { open: document.getElementById("model-card").open, head: dd ? dd.textContent : null,
             visible: dd ? dd.offsetParent !== null : false };
  });
  check(card.open && card.visible && card.head === info.head,
    `the model card shows the head "${info.head}" (${JSON.stringify(card)})`);

  // Reached: the page shows what the status says (this untrained policy reaches nothing).
  const status = await page.evaluate(async () => (await fetch("/v1/status")).json());
  const reached = await page.getAttribute("#reached", "data-reached");
  check(reached === (status.robot.reached || ""), `Reached shows the status's "${status.robot.reached}"`);

  // Faster than real time: the switch reaches the server; episode 3 runs ahead of the wall.
  check(!(await page.isDisabled("#fast")), "the switch is offered for the simulated robot");
  await page.check("#fast");
  await waitFor(async () => (await page.evaluate(async () =>
    (await fetch("/v1/status")).json())).executor.faster_than_real_time, 5000, "the server to run fast");
  await page.click("#reset");  // episode 3 inherited episode 2's e-stop latch
  await page.fill("#instruction", "go to the medkit");
  await page.click("#send");
  const fast = await waitFor(async () => {
    const list = await page.evaluate(async () => (await fetch("/v1/episodes")).json());
    return list.episodes.length === 3 ? list.episodes[2] : null;
  }, 10000, "episode 3 to end");
  log("fast episode", JSON.stringify(fast));
  // The executor's clock ran ahead of the wall (the robot's own time may still lag under a heavy
  // load, when ticks overrun: robot and wall times are logged, not compared).
  const after = await page.evaluate(async () => (await fetch("/v1/status")).json());
  check(fast.outcome === "timeout" && after.executor.speedup > 1.05,
    `episode 3 ran faster than real time (clock ×${after.executor.speedup}; ` +
    `${fast.sim_time_s} s simulated in ${fast.wall_time_s} s)`);
  const speedup = Number(await page.getAttribute(".fast-switch", "data-speedup"));
  check(speedup > 1.05 && (await page.textContent(".fast-switch")).includes("×"),
    `the switch's label shows the speed-up (×${speedup})`);
  await page.screenshot({ path: path.join(args.out, "history.png"), fullPage: true });
  });
}

async function main() {
  const args = parseArgs(process.argv, { out: "history-e2e-out", timeoutS: 45 },
    { "--timeout-s": ["timeoutS", "number"] });
  if (!args.checkpoint) throw new Error("--checkpoint DIR is required");
  fs.mkdirSync(args.out, { recursive: true });
  // 60 steps: 1.2 s of motion at 50 Hz, then the robot ends episode 1 by timeout.
  const serveArgs = ["serve", "--port", "0", "--seed", "3", "--target", "medkit",
                     "--checkpoint", args.checkpoint, "--set", "robot.max_steps=60"];
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 30, stderr: "tail" });
  await runAgainstServer("history-e2e", server, args.timeoutS, () => run(args, server));
}

runMain("history-e2e", main);
