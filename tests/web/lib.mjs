// What the browser tests in tests/web/ (e2e.mjs, safety_e2e.mjs, world_e2e.mjs) share: argument
// parsing, starting `vla serve` and reading its URL, polling, headless Chromium through
// playwright-core, and stopping the server. Each test keeps its own checks; see README.md.
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
// playwright-core lives in web/node_modules (installed by `npm ci` in web/); it drives Debian's
// chromium and must never download a browser of its own.
const require = createRequire(path.join(here, "..", "..", "web", "package.json"));
process.env.PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD = "1";
const { chromium } = require("playwright-core");

// Parses `--flag value` pairs over `defaults`. Every test takes --vla, --chromium, --checkpoint
// and --out; `flags` adds its own, each mapped to [key, kind] with kind "string", "number" or
// "switch" (no value: sets true). An unknown flag throws, so a typo in the CTest line fails the
// test instead of being ignored.
export function parseArgs(argv, defaults, flags = {}) {
  const known = {
    "--vla": ["vla", "string"], "--chromium": ["chromium", "string"],
    "--checkpoint": ["checkpoint", "string"], "--out": ["out", "string"], ...flags,
  };
  const args = { vla: "build/bin/vla", chromium: "/usr/bin/chromium", checkpoint: "", ...defaults };
  for (let i = 2; i < argv.length; i++) {
    const spec = known[argv[i]];
    if (!spec) throw new Error(`unknown argument ${argv[i]}`);
    const [key, kind] = spec;
    if (kind === "switch") args[key] = true;
    else if (kind === "number") args[key] = Number(argv[++i]);
    else args[key] = argv[++i];
  }
  return args;
}

// console.log with the test's tag ("[e2e] ..."), so CTest's output says which test spoke.
export function makeLog(tag) {
  return (...m) => console.log(`[${tag}]`, ...m);
}

// A named check: throws `what` when it fails, logs "ok: what" when it holds, so the log lists
// what was verified.
export function makeCheck(log) {
  return (ok, what) => {
    if (!ok) throw new Error(what);
    log("ok:", what);
  };
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Waits for `predicate()` (async) to return truthy and returns that value, polling every
// `pollMs`; throws "timed out waiting for `what`". The page updates asynchronously, so every
// check of what it draws has to wait rather than read once.
export async function waitFor(predicate, timeoutMs, what, pollMs = 100) {
  const until = Date.now() + timeoutMs;
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() > until) throw new Error(`timed out waiting for ${what}`);
    await sleep(pollMs);
  }
}

// Starts `vla <serveArgs>` (which should include `--port 0`, so parallel runs never collide)
// and returns { child, url }: url resolves once the server prints "vla <subcommand>: http://..."
// (`vla serve`, `vla board`), and
// rejects if it exits first or prints nothing within urlTimeoutS. stderr: "forward" (to ours),
// "drop" (e.g. a flood of clamp warnings), or "tail" (keep the last 2000 characters and put them
// in the early-exit error).
export function startServer(vla, serveArgs, { log, urlTimeoutS = 60, stderr = "forward" }) {
  log("starting", vla, serveArgs.join(" "));
  const name = `vla ${serveArgs[0]}`;
  const child = spawn(vla, serveArgs, { stdio: ["ignore", "pipe", "pipe"] });
  let errors = "";
  const url = new Promise((resolve, reject) => {
    let out = "";
    const timer = setTimeout(() => reject(new Error(`${name} printed no URL within ${urlTimeoutS} s`)),
      urlTimeoutS * 1000);
    child.stdout.on("data", (chunk) => {
      out += chunk;
      const at = out.indexOf(`${name}: http://`);
      const m = at >= 0 ? out.slice(at + name.length + 2).match(/^(http:\/\/\S+)/) : null;
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    child.stderr.on("data", (chunk) => {
      if (stderr === "forward") process.stderr.write(chunk);
      else if (stderr === "tail") errors = (errors + chunk).slice(-2000);
    });
    child.on("exit", (code) => {
      clearTimeout(timer);
      reject(new Error(`${name} exited early (${code})` + (stderr === "tail" ? `: ${errors}` : "")));
    });
  });
  return { child, url };
}

// A fresh Chromium profile directory in the temp dir: a persistent context needs one, and a new
// one per run keeps cache and storage from leaking between runs. Remove it with removeProfile.
export function makeProfile(prefix) {
  return fs.mkdtempSync(path.join(os.tmpdir(), prefix));
}

export function removeProfile(profile) {
  fs.rmSync(profile, { recursive: true, force: true });
}

// Headless Chromium at `executablePath` (Debian's) on `profile`. --no-sandbox: Chromium's sandbox
// will not start as root or in a container without user namespaces, where CTest often runs;
// --disable-gpu: headless needs none; the rest keep the browser off the network and out of
// first-run work, so a run is quiet and the same offline.
export function launchBrowser(executablePath, profile, viewport) {
  return chromium.launchPersistentContext(profile, {
    executablePath,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run"],
    viewport,
  });
}

// The context's page (a persistent context opens with one), with the page's console errors in
// the test's log, where a broken app.js shows first. The caller navigates, so it holds the page
// (for a failure screenshot) even when goto fails.
export async function firstPage(context, log) {
  const page = context.pages()[0] || (await context.newPage());
  page.on("console", (m) => { if (m.type() === "error") log("page error:", m.text()); });
  return page;
}

// SIGINT must stop the server cleanly: resolves null when it exits 0 within 15 s, else an Error
// (exit code, or no exit at all: then it is SIGKILLed so nothing is left running).
export async function interruptServer(child) {
  const exited = new Promise((resolve) => child.on("exit", (code, signal) => resolve({ code, signal })));
  child.kill("SIGINT");
  const result = await Promise.race([exited, sleep(15000).then(() => null)]);
  if (!result) {
    child.kill("SIGKILL");
    return new Error("vla serve did not stop within 15 s of SIGINT");
  }
  if (result.code !== 0) return new Error(`vla serve exited with ${result.code ?? result.signal} after SIGINT`);
  return null;
}

// SIGKILL the server unless it has already exited (a test that does not check shutdown, or one
// that failed half-way), so no `vla serve` outlives the test.
export function killServer(child) {
  if (child.exitCode === null && child.signalCode === null) child.kill("SIGKILL");
}

// Opens the console at the server's URL in a fresh headless Chromium, waits until the page says
// it is online, and runs `body(page)`; on failure saves OUT/<name>-failed.png; always closes the
// browser and removes its profile.
export async function withConsolePage(args, server, name, log, body) {
  const url = await server.url;
  log("server at", url);
  const profile = makeProfile(`vla-${name}-e2e-chromium-`);
  let context = null;
  let page = null;
  try {
    context = await launchBrowser(args.chromium, profile, { width: 1280, height: 1000 });
    page = await firstPage(context, log);
    await page.goto(url);
    await waitFor(async () => (await page.getAttribute("#connection", "data-state")) === "online", 15000,
      "the page to connect");
    await body(page);
  } catch (e) {
    if (page) await page.screenshot({ path: path.join(args.out, `${name}-failed.png`), fullPage: true }).catch(() => {});
    throw e;
  } finally {
    if (context) await context.close().catch((e) => log("closing the browser failed:", e.message));
    removeProfile(profile);
  }
}

// Runs `body()` (a promise-returning function) against a started server within `timeoutS`
// seconds, then kills the server and ends the test (finish): a hung page fails the test instead
// of running into CTest's timeout.
export async function runAgainstServer(tag, server, timeoutS, body) {
  let failed = null;
  let timer = null;
  try {
    const limit = new Promise((_, reject) => {
      timer = setTimeout(() => reject(new Error(`the test took longer than ${timeoutS} s`)), timeoutS * 1000);
    });
    await Promise.race([body(), limit]);
  } catch (e) {
    failed = e;
  }
  clearTimeout(timer);
  killServer(server.child);
  finish(tag, failed);
}

// A standalone page's test (board_e2e, view_e2e): starts `vla <serveArgs>` (its URL within
// 20 s), opens it in a fresh headless Chromium at `viewport`, runs `body(page, address)`, saves
// OUT/<name>.png (OUT/<name>-failed.png on failure), then checks that SIGINT stops the server
// with exit status 0 and ends the test (finish, tag "<name>-e2e"). Past timeoutS + 20 s the
// server is killed and the test fails, so a hang never runs into CTest's own timeout.
export async function runPageTest({ name, args, serveArgs, viewport, log, check, what, body }) {
  const { child, url } = startServer(args.vla, serveArgs, { log, urlTimeoutS: 20 });
  const profile = makeProfile(`vla-${name}-e2e-`);
  let context = null, page = null, failed = null;
  const deadline = setTimeout(() => { killServer(child); log("FAILED: over the time limit"); process.exit(1); },
    (args.timeoutS + 20) * 1000);
  try {
    const address = await url;
    log(what, "at", address);
    context = await launchBrowser(args.chromium, profile, viewport);
    page = await firstPage(context, log);
    await page.goto(address);
    await body(page, address);
    await page.screenshot({ path: path.join(args.out, `${name}.png`), fullPage: true });
    log("screenshot", path.join(args.out, `${name}.png`));
  } catch (e) {
    failed = e;
    if (page) await page.screenshot({ path: path.join(args.out, `${name}-failed.png`), fullPage: true }).catch(() => {});
  } finally {
    if (context) await context.close().catch(() => {});
    removeProfile(profile);
  }
  if (!failed) {
    const stopped = await interruptServer(child);
    if (stopped) failed = stopped;
    else check(true, `SIGINT stops vla ${serveArgs[0]} with exit status 0`);
  }
  killServer(child);
  clearTimeout(deadline);
  finish(`${name}-e2e`, failed);
}

// The end of a test: "[tag] FAILED: message" and exit status 1, or "[tag] passed".
export function finish(tag, failed) {
  if (failed) {
    console.error(`[${tag}] FAILED:`, failed.message);
    process.exit(1);
  }
  console.log(`[${tag}]`, "passed");
}

// Runs the test's async main; an error escaping it (bad arguments, say) fails the test with its
// stack.
export function runMain(tag, main) {
  main().catch((e) => { console.error(`[${tag}] FAILED:`, e); process.exit(1); });
}
