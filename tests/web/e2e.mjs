// Browser end-to-end test of `vla serve` (run by CTest as serve_browser_e2e):
//   starts `vla serve` on a free port, opens the UI in headless Chromium (Debian's, through
//   playwright-core — no browser is ever downloaded), checks that camera frames arrive and the
//   picture changes, types an instruction, and waits until the episode runs (steps increase) or,
//   with --expect-success (a trained checkpoint), until the status reports success within the
//   step budget. With --attempts N, an episode that ends without success (e-stop, collision, step
//   budget) is followed by a new episode of the same seed and target, up to N episodes in all:
//   inference runs asynchronously in real time, so two episodes of one seed differ.
//   Saves a screenshot to OUT/e2e.png either way. Exits non-zero on failure.
//
//   node tests/web/e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --checkpoint models/nav_demo --out build/e2e --instruction "find the medical kit" \
//        --target medkit --seed 3 [--expect-success] [--attempts 1] [--timeout-s 90]
import path from "node:path";
import fs from "node:fs";
import {
  parseArgs, makeLog, sleep, waitFor as waitForEvery, startServer, makeProfile, removeProfile,
  launchBrowser, firstPage, interruptServer, finish, runMain,
} from "./lib.mjs";

const flags = {
  "--instruction": ["instruction", "string"], "--target": ["target", "string"], "--seed": ["seed", "string"],
  "--expect-success": ["expectSuccess", "switch"], "--timeout-s": ["timeoutS", "number"],
  "--attempts": ["attempts", "number"],
};
const defaults = {
  out: "e2e-out", instruction: "find the medical kit", target: "medkit", seed: "3", expectSuccess: false,
  attempts: 1, timeoutS: 90,
};

const log = makeLog("e2e");
// Polls every 200 ms (lib.mjs's default is 100), as this test always has: the episode runs in
// real time, and fewer page reads leave more of the CPU to it.
const waitFor = (predicate, timeoutMs, what) => waitForEvery(predicate, timeoutMs, what, 200);

async function main() {
  const args = parseArgs(process.argv, defaults, flags);
  fs.mkdirSync(args.out, { recursive: true });
  const serveArgs = ["serve", "--port", "0", "--seed", args.seed, "--target", args.target];
  if (args.checkpoint) serveArgs.push("--checkpoint", args.checkpoint);
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 60, stderr: "forward" });
  const profile = makeProfile("vla-e2e-chromium-");
  let context = null;
  let failed = null;
  try {
    const url = await server.url;
    log("server at", url);
    context = await launchBrowser(args.chromium, profile, { width: 1280, height: 1000 });
    const page = await firstPage(context, log);
    await page.goto(url);

    // Camera frames arrive.
    const frames = () => page.$eval("#camera", (img) => Number(img.dataset.frames || 0));
    await waitFor(async () => (await frames()) >= 3, 30000, "3 camera frames");
    log("camera frames:", await frames());

    // A digest of the picture on screen, to see it change as the robot moves.
    const digest = () => page.$eval("#camera", (img) => {
      if (!img.naturalWidth) return "";
      const c = document.createElement("canvas");
      c.width = img.naturalWidth; c.height = img.naturalHeight;
      const ctx = c.getContext("2d");
      ctx.drawImage(img, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      let h = 0;
      for (let i = 0; i < d.length; i += 7) h = (h * 31 + d[i]) >>> 0;
      return String(h);
    });
    const before = await digest();

    // Type the instruction and send it.
    const steps = async () => Number(await page.textContent("#steps"));
    const steps0 = await steps();
    await page.fill("#instruction", args.instruction);
    await page.click("#send");
    await waitFor(async () => (await page.textContent("#current-instruction")) === args.instruction,
      10000, "the status to show the instruction");
    log("instruction sent:", args.instruction);

    if (args.expectSuccess) {
      const state = () => page.getAttribute("#state", "data-state");
      const success = async () => (await page.getAttribute("#success", "data-success")) === "true";
      for (let attempt = 1; ; attempt++) {
        // Ends at success, or when the episode is over without it (e-stop latch, step budget).
        await waitFor(async () => (await success()) || ["estopped", "done"].includes(await state()),
          args.timeoutS * 1000, `the episode on "${args.instruction}" to end`);
        if (await success()) {
          log(`success after ${await steps()} steps (episode ${attempt} of at most ${args.attempts})`);
          break;
        }
        const why = `episode ${attempt} ended ${await state()} after ${await steps()} steps, ` +
          `without success (safety: ${await page.textContent("#safety-state")})`;
        if (attempt >= args.attempts) throw new Error(why);
        log(why, "- starting episode", attempt + 1, "with the same seed and target");
        await page.screenshot({ path: path.join(args.out, `e2e-episode${attempt}.png`), fullPage: true });
        const reply = await page.evaluate(async (body) => {
          const r = await fetch("/v1/episode", { method: "POST", body: JSON.stringify(body) });
          return { status: r.status, text: await r.text() };
        }, { seed: Number(args.seed), target: args.target, instruction: args.instruction });
        if (reply.status !== 200) throw new Error(`POST /v1/episode: ${reply.status} ${reply.text}`);
        await waitFor(async () => (await state()) === "running", 10000, "the new episode to run");
      }
    } else {
      // An untrained policy: the episode must run (steps increase, frames keep arriving).
      const framesBefore = await frames();
      await waitFor(async () => (await steps()) >= steps0 + 25, args.timeoutS * 1000, "25 control steps");
      await waitFor(async () => (await frames()) >= framesBefore + 5, 20000, "5 more camera frames");
      log("episode running:", await steps(), "steps,", await frames(), "frames, state",
        await page.textContent("#state"));
    }
    await waitFor(async () => (await digest()) !== before, 20000, "the camera picture to change");
    await sleep(600);  // let the map and status catch up before the picture
  } catch (e) {
    failed = e;
  }
  try {
    if (context) {
      const page = context.pages()[0];
      if (page) {
        const shot = path.join(args.out, "e2e.png");
        await page.screenshot({ path: shot, fullPage: true });
        log("screenshot:", shot);
      }
      await context.close();
    }
  } catch (e) {
    log("screenshot failed:", e.message);
  }
  removeProfile(profile);

  // SIGINT must stop the server cleanly (exit code 0); the first failure is the one reported.
  const stopped = await interruptServer(server.child);
  failed = failed || stopped;
  finish("e2e", failed);
}

runMain("e2e", main);
