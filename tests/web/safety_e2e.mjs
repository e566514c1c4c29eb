// Browser test of the operator-safety parts of the web UI (run by CTest as
// serve_browser_safety): `vla serve` with a tiny untrained policy and a tight jerk limit (so the
// safety layer clamps nearly every tick), headless Chromium through playwright-core. It checks
// what the page draws:
//   - the safety pill says "intervening" while clamps flood in;
//   - the Escape key is the e-stop; the e-stop stays in the interventions list, pinned, through
//     seconds of further clamps;
//   - after Reset the steps counter does not advance for --hold-s seconds, until Start;
//   - at a 400 px wide viewport the E-STOP button is inside the viewport after scrolling down;
//   - the end of the episode (a 400-step budget: a timeout) is shown in the outcome banner;
//   - killing the server turns the page stale (banner, greyed page, no fps, state unknown).
// Screenshots go to OUT/. Exits non-zero on failure.
//
//   node tests/web/safety_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --checkpoint DIR --out build/safety_e2e [--hold-s 3]
import fs from "node:fs";
import path from "node:path";
import {
  parseArgs, makeLog, makeCheck, sleep, waitFor, startServer, makeProfile, removeProfile, launchBrowser,
  firstPage, killServer, finish, runMain,
} from "./lib.mjs";

const log = makeLog("safety-e2e");
const check = makeCheck(log);

async function main() {
  const args = parseArgs(process.argv, { out: "safety-e2e-out", holdS: 3 }, { "--hold-s": ["holdS", "number"] });
  if (!args.checkpoint) throw new Error("--checkpoint DIR is required");
  fs.mkdirSync(args.out, { recursive: true });
  // A jerk limit of 0.05 m/s³ (default 20): any change in the policy's twist is clamped, so the
  // safety layer intervenes nearly every tick and the robot creeps (no collision in the test).
  // 400 steps (8 s of motion) end the episode by timeout once the checks before are done.
  const serveArgs = ["serve", "--port", "0", "--seed", "3", "--target", "medkit",
                     "--checkpoint", args.checkpoint, "--set", "robot.jerk_limit=0.05",
                     "--set", "robot.max_steps=400"];
  // stderr dropped: clamps log at debug; warnings are not needed here.
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 60, stderr: "drop" });
  const profile = makeProfile("vla-safety-e2e-chromium-");
  let context = null;
  let page = null;
  let failed = null;
  try {
    const url = await server.url;
    log("server at", url);
    context = await launchBrowser(args.chromium, profile, { width: 1280, height: 900 });
    page = await firstPage(context, log);
    await page.goto(url);
    const text = (sel) => page.textContent(sel);
    const attr = (sel, name) => page.getAttribute(sel, name);
    const steps = async () => Number(await text("#steps"));
    const pill = () => attr("#safety-state", "data-state");
    const pinnedEstops = () => page.$$eval("#interventions li.pinned[data-kind=estop]", (l) => l.length);

    await waitFor(async () => (await attr("#connection", "data-state")) === "online", 20000, "the page to connect");
    await page.fill("#instruction", "find the medical kit");
    await page.click("#send");
    await waitFor(async () => (await steps()) >= 10, 30000, "10 control steps");

    // Clamps flood in: the pill says so (not "ok").
    await waitFor(async () => (await pill()) === "intervening", 15000, 'the safety pill to show "intervening"');
    check((await text("#safety-state")).includes("intervening"), 'the pill reads "intervening" during clamps');
    check((await page.$$("#interventions li:not(.pinned)")).length >= 1, "the clamps are listed, grouped by kind");

    // The keyboard shortcut, with the focus in the instruction field as an operator's would be.
    await page.focus("#instruction");
    await page.keyboard.press("Escape");
    await waitFor(async () => (await attr("#state", "data-state")) === "estopped", 5000, "Escape to e-stop the robot");
    await waitFor(async () => (await pill()) === "latched", 5000, "the pill to show the latch");
    await waitFor(async () => (await pinnedEstops()) === 1, 5000, "the e-stop pinned in the list");
    check(true, "the Escape key triggers the e-stop");

    // Reset: released, not restarted. Let braking end, then the steps must stay put.
    await page.click("#reset");
    await waitFor(async () => (await attr("#state", "data-state")) === "held", 5000, "the held state after Reset");
    check(!(await page.$eval("#held-banner", (e) => e.hidden)), "the page says the robot waits for Start");
    await sleep(500);
    const heldSteps = await steps();
    const holdUntil = Date.now() + args.holdS * 1000;
    while (Date.now() < holdUntil) {
      const now = await steps();
      if (now !== heldSteps) throw new Error(`steps advanced from ${heldSteps} to ${now} after Reset, before Start`);
      await sleep(200);
    }
    check(true, `steps stayed at ${heldSteps} for ${args.holdS} s after Reset`);
    check((await pill()) === "held", "the pill shows held");

    await page.click("#start");
    await waitFor(async () => (await steps()) > heldSteps + 10, 15000, "steps to advance after Start");
    check((await attr("#state", "data-state")) === "running", "Start runs the robot again");
    // Seconds of further clamps: the e-stop is still listed (pinned), the pill intervening.
    await waitFor(async () => (await pill()) === "intervening", 15000, "clamps after Start");
    await sleep(2500);
    check((await pinnedEstops()) === 1, "the e-stop stays in the list through the clamps");
    await page.screenshot({ path: path.join(args.out, "safety-1280.png"), fullPage: true });

    // 400 px wide: scroll to the bottom; the E-STOP is still within the viewport.
    await page.setViewportSize({ width: 400, height: 760 });
    await page.evaluate(() => window.scrollTo(0, document.body.scrollHeight));
    await sleep(300);
    const box = await page.evaluate(() => {
      const r = document.getElementById("estop").getBoundingClientRect();
      return { top: r.top, bottom: r.bottom, left: r.left, right: r.right, w: innerWidth, h: innerHeight, y: scrollY };
    });
    log("E-STOP at 400 px:", JSON.stringify(box));
    check(box.y > 100, "the page scrolled");
    check(box.top >= 0 && box.bottom <= box.h && box.left >= 0 && box.right <= box.w,
      "the E-STOP is inside a 400 px wide viewport after scrolling");
    await page.screenshot({ path: path.join(args.out, "safety-400.png") });
    await page.setViewportSize({ width: 1280, height: 900 });

    // The step budget runs out: the page marks the end of the episode and how it ended.
    check(await page.$eval("#outcome", (e) => e.hidden), "no outcome banner while the episode runs");
    // The tiny policy is untrained, so where it creeps is an accident of its weights: the episode
    // ends by the 400-step budget (a timeout) or, if it reaches furniture first, by a collision
    // latch. Either way the banner must show the outcome the server reports.
    const serverOutcome = () => page.evaluate(async () => (await (await fetch("/v1/status")).json()).outcome || "");
    const ended = async () => {
      const state = await attr("#state", "data-state");
      const outcome = await serverOutcome();
      return state === "done" || (state === "estopped" && outcome === "collision") ? outcome : "";
    };
    const outcome = await waitFor(ended, 30000, "the episode to end (400 steps or a collision)");
    check(outcome === "timeout" || outcome === "collision", `the server reports the end: "${outcome}"`);
    await waitFor(async () => !(await page.$eval("#outcome", (e) => e.hidden)), 5000, "the outcome banner");
    check((await attr("#outcome", "data-outcome")) === outcome, `the banner's outcome is the server's (${outcome})`);
    check((await text("#outcome")).includes(outcome), `the banner says so: "${await text("#outcome")}"`);
    await page.screenshot({ path: path.join(args.out, "safety-outcome.png") });

    // The server goes away: the page must say its data is stale.
    server.child.kill("SIGKILL");
    await waitFor(async () => !(await page.$eval("#stale-banner", (e) => e.hidden)), 8000, "the stale banner");
    check((await text("#stale-banner")).includes("disconnected"), "the banner says disconnected");
    check((await attr("body", "data-stale")) === "true", "the page is greyed as stale");
    check((await attr("#state", "data-state")) !== "running", 'the state no longer says "running"');
    check(!/\d fps/.test(await text("#frame-info")), "the fps is cleared");
    check((await pill()) === "unknown", "the safety pill is unknown");
    await page.screenshot({ path: path.join(args.out, "safety-stale.png"), fullPage: true });
  } catch (e) {
    failed = e;
    if (page) await page.screenshot({ path: path.join(args.out, "safety-failed.png"), fullPage: true }).catch(() => {});
  }
  try {
    if (context) await context.close();
  } catch (e) {
    log("closing the browser failed:", e.message);
  }
  removeProfile(profile);
  killServer(server.child);  // the test SIGKILLs it itself; this covers a failure before that
  finish("safety-e2e", failed);
}

runMain("safety-e2e", main);
