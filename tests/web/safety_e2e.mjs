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
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "..", "..", "web", "package.json"));
process.env.PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD = "1";
const { chromium } = require("playwright-core");

function parseArgs(argv) {
  const args = { vla: "build/bin/vla", chromium: "/usr/bin/chromium", checkpoint: "", out: "safety-e2e-out", holdS: 3 };
  for (let i = 2; i < argv.length; i++) {
    const key = argv[i];
    const value = () => argv[++i];
    if (key === "--vla") args.vla = value();
    else if (key === "--chromium") args.chromium = value();
    else if (key === "--checkpoint") args.checkpoint = value();
    else if (key === "--out") args.out = value();
    else if (key === "--hold-s") args.holdS = Number(value());
    else throw new Error(`unknown argument ${key}`);
  }
  if (!args.checkpoint) throw new Error("--checkpoint DIR is required");
  return args;
}

const log = (...m) => console.log("[safety-e2e]", ...m);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function startServer(args) {
  // A jerk limit of 0.05 m/s³ (default 20): any change in the policy's twist is clamped, so the
  // safety layer intervenes nearly every tick and the robot creeps (no collision in the test).
  // 400 steps (8 s of motion) end the episode by timeout once the checks before are done.
  const serveArgs = ["serve", "--port", "0", "--seed", "3", "--target", "medkit",
                     "--checkpoint", args.checkpoint, "--set", "robot.jerk_limit=0.05",
                     "--set", "robot.max_steps=400"];
  log("starting", args.vla, serveArgs.join(" "));
  const child = spawn(args.vla, serveArgs, { stdio: ["ignore", "pipe", "pipe"] });
  const url = new Promise((resolve, reject) => {
    let out = "";
    const timer = setTimeout(() => reject(new Error("vla serve printed no URL within 60 s")), 60000);
    child.stdout.on("data", (chunk) => {
      out += chunk;
      const m = out.match(/vla serve: (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    child.stderr.on("data", () => {});  // clamps log at debug; warnings are not needed here
    child.on("exit", (code) => { clearTimeout(timer); reject(new Error(`vla serve exited early (${code})`)); });
  });
  return { child, url };
}

async function waitFor(predicate, timeoutMs, what) {
  const until = Date.now() + timeoutMs;
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() > until) throw new Error(`timed out waiting for ${what}`);
    await sleep(100);
  }
}

function check(ok, what) {
  if (!ok) throw new Error(what);
  log("ok:", what);
}

async function main() {
  const args = parseArgs(process.argv);
  fs.mkdirSync(args.out, { recursive: true });
  const server = startServer(args);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "vla-safety-e2e-chromium-"));
  let context = null;
  let page = null;
  let failed = null;
  try {
    const url = await server.url;
    log("server at", url);
    context = await chromium.launchPersistentContext(profile, {
      executablePath: args.chromium,
      headless: true,
      args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run"],
      viewport: { width: 1280, height: 900 },
    });
    page = context.pages()[0] || (await context.newPage());
    page.on("console", (m) => { if (m.type() === "error") log("page error:", m.text()); });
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
  fs.rmSync(profile, { recursive: true, force: true });
  if (server.child.exitCode === null && server.child.signalCode === null) server.child.kill("SIGKILL");
  if (failed) {
    console.error("[safety-e2e] FAILED:", failed.message);
    process.exit(1);
  }
  log("passed");
}

main().catch((e) => { console.error("[safety-e2e] FAILED:", e); process.exit(1); });
