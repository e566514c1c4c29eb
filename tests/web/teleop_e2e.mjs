// Browser test of teleoperated recording (run by CTest as serve_browser_teleop): `vla serve
// --teleop` (nav, no checkpoint) with a fresh recordings directory, headless Chromium through
// playwright-core:
//   - the console links the teleop page; the page lists the key bindings of the world's command
//     space (twist: v, omega) and shows the camera;
//   - the typed instruction starts a recording; holding W drives the robot forward along its
//     heading and holding A turns it left (pose from GET /v1/status, before and after); the page
//     shows the key held; a (fake) gamepad's stick pushed up drives it forward too;
//   - Stop, then Keep: the page counts the kept episode; GET /v1/record/episode reads it back
//     from the HDF5 dataset on disk with the typed instruction, the sample count the page showed,
//     and recorded actions that drove forward and turned left (after the safety layer);
//   - SIGINT stops the server cleanly.
// With --task tabletop the same page drives the arm instead (runArm below).
// Bounded: everything within --timeout-s (default 60 s). Screenshot OUT/teleop.png
// (tabletop: OUT/teleop-arm.png).
//
//   node tests/web/teleop_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --out build/teleop_e2e
import fs from "node:fs";
import path from "node:path";
import {
  parseArgs, makeLog, makeCheck, waitFor, sleep, startServer, withConsolePage, runAgainstServer,
  interruptServer, runMain,
} from "./lib.mjs";

const log = makeLog("teleop-e2e");
const check = makeCheck(log);
const kInstruction = "drive up to the red ball";

async function getJson(base, target) {
  const res = await fetch(new URL(target, base));
  if (!res.ok) throw new Error(`GET ${target}: HTTP ${res.status}`);
  return res.json();
}

// x, y, yaw: the nav robot's state starts with its pose.
async function pose(base) {
  const s = await getJson(base, "/v1/status");
  return { x: s.robot.state[0], y: s.robot.state[1], yaw: s.robot.state[2], state: s.state };
}

const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));

async function holdKey(page, key, ms, heldText) {
  await page.keyboard.down(key);
  await waitFor(async () => (await page.textContent("#keys-held")).includes(heldText), 2000,
    `the page to show ${key} held`);
  await sleep(ms);
  await page.keyboard.up(key);
  await waitFor(async () => (await page.textContent("#keys-held")).trim() === "none", 2000,
    `the page to show ${key} released`);
}

// The tabletop arm (--task tabletop): R raises the hand (the TCP's z from /v1/status), G closes
// the gripper; the kept episode holds 7-D joint targets ending with the closed gripper.
async function runArm(args, base, page) {
  const bindings = await page.$$eval("#bindings tr", (trs) => trs.map((tr) => tr.dataset.value || ""));
  check(["dx+", "dy-", "dz+", "dz-", "drz+"].every((b) => bindings.includes(b)),
    `the bindings cover the ee-delta space (${bindings.filter(Boolean).join(" ")})`);
  await page.fill("#instruction", kInstruction);
  await page.click("#rec-start");
  await waitFor(async () => (await page.getAttribute("#rec-state", "data-state")) === "recording", 3000,
    "recording to start");
  await page.click("#drive-title");
  const z0 = (await getJson(base, "/v1/status")).robot.position[2];
  await holdKey(page, "r", 1500, "r");
  await sleep(400);
  const z1 = (await getJson(base, "/v1/status")).robot.position[2];
  check(z1 - z0 > 0.08, `R raised the hand (${z0.toFixed(3)} → ${z1.toFixed(3)} m)`);
  await page.keyboard.press("g");
  await waitFor(async () => (await getJson(base, "/v1/teleop")).command[6] === 0, 2000, "G to close the gripper");
  // The safety layer eases the gripper shut over robot time, not wall time: on a loaded machine
  // half a wall second was not always enough (a CI run kept the episode at 1.3e-2). Wait for a
  // second of the robot's own clock.
  const t0 = (await getJson(base, "/v1/status")).robot.time_s;
  await waitFor(async () => (await getJson(base, "/v1/status")).robot.time_s - t0 >= 1.0, 10000,
    "a second of robot time after G");
  await page.click("#rec-keep");
  await waitFor(async () => (await page.getAttribute("#rec-kept", "data-kept")) === "1", 5000,
    "the page to count the kept episode");
  await page.screenshot({ path: path.join(args.out, "teleop-arm.png"), fullPage: true });
  const episode = await getJson(base, "/v1/record/episode?index=0");
  check(episode.instruction === kInstruction && episode.action_interface === "joint_position",
    `the kept episode has the typed instruction and joint targets (${episode.action_interface})`);
  check(episode.samples > 50 && episode.actions.every((a) => a.length === 7),
    `${episode.samples} samples of 7 values`);
  const grip = episode.actions.map((a) => a[6]);
  // The safety layer eases the gripper shut (its rate limits apply to every value).
  check(grip[grip.length - 1] < 0.01 && Math.max(...grip) === 1,
    `the gripper went from open to closed (last ${grip[grip.length - 1].toExponential(1)})`);
}

async function run(args, server) {
  const base = await server.url;
  await withConsolePage(args, server, "teleop", log, async (page) => {
    check(await page.isVisible("#teleop-link"), "the console links the teleop page");
    await page.click("#teleop-link");
    await page.waitForURL(/teleop\.html/);
    await waitFor(async () => (await page.getAttribute("#connection", "data-state")) === "online", 10000,
      "the teleop page to connect");
    if (args.task === "tabletop") {
      await runArm(args, base, page);
      return;
    }
    const bindings = await page.$$eval("#bindings tr", (trs) => trs.map((tr) => tr.dataset.value || ""));
    check(["v+", "v-", "omega+", "omega-"].every((b) => bindings.includes(b)),
      `the bindings cover the twist space (${bindings.filter(Boolean).join(" ")})`);
    await waitFor(async () => Number(await page.getAttribute("#camera", "data-frames")) >= 3, 10000,
      "camera frames");
    check(await page.$eval("#camera", (img) => img.naturalWidth > 0), "the camera picture is drawn");

    await page.fill("#instruction", kInstruction);
    await page.click("#rec-start");
    await waitFor(async () => (await page.getAttribute("#rec-state", "data-state")) === "recording", 3000,
      "recording to start");
    await page.click("#drive-title");  // the keyboard to the page, not the instruction box

    const p0 = await pose(base);
    await holdKey(page, "w", 1500, "w");
    await sleep(600);  // let it come to rest (dead man + braking)
    const p1 = await pose(base);
    const forward = (p1.x - p0.x) * Math.cos(p0.yaw) + (p1.y - p0.y) * Math.sin(p0.yaw);
    const sideways = -(p1.x - p0.x) * Math.sin(p0.yaw) + (p1.y - p0.y) * Math.cos(p0.yaw);
    log("pose", JSON.stringify(p0), "→", JSON.stringify(p1));
    check(forward > 0.25 && Math.abs(sideways) < 0.1,
      `W drove the robot forward along its heading (${forward.toFixed(3)} m, ${sideways.toFixed(3)} m sideways)`);

    await holdKey(page, "a", 1000, "a");
    await sleep(600);
    const p2 = await pose(base);
    const turned = wrap(p2.yaw - p1.yaw);
    check(turned > 0.3, `A turned the robot left (${turned.toFixed(3)} rad)`);

    // A gamepad (headless Chromium has none: the Gamepad API is stood in for with a fake pad the
    // page reads like a real one): the left stick pushed up drives forward.
    await page.evaluate(() => {
      window.fakePad = { id: "fake pad (test)", axes: [0, -1, 0, 0], buttons: [{ pressed: false }] };
      navigator.getGamepads = () => [window.fakePad];
    });
    await waitFor(async () => (await page.textContent("#gamepad")).includes("fake pad"), 2000,
      "the page to show the gamepad");
    await sleep(1000);
    await page.evaluate(() => { window.fakePad.axes = [0, 0, 0, 0]; });
    await sleep(600);
    const p3 = await pose(base);
    const padForward = (p3.x - p2.x) * Math.cos(p2.yaw) + (p3.y - p2.y) * Math.sin(p2.yaw);
    check(padForward > 0.15, `the gamepad's stick drove the robot forward (${padForward.toFixed(3)} m)`);

    await page.click("#rec-stop");
    await waitFor(async () => (await page.getAttribute("#rec-state", "data-state")) === "stopped", 3000,
      "recording to stop");
    const samples = await waitFor(async () => {
      const record = await getJson(base, "/v1/record");
      const shown = Number(await page.getAttribute("#rec-samples", "data-samples"));
      return record.state === "stopped" && shown === record.samples ? shown : null;
    }, 3000, "the page to show the recorder's sample count");
    const record = await getJson(base, "/v1/record");
    log(`recorded ${record.samples} samples over ${record.duration_s.toFixed(2)} s: ` +
        `${record.rate_hz.toFixed(2)} samples/s; control loop ${record.control_rate_hz.toFixed(2)} Hz ` +
        `(target ${record.control_hz})`);
    check(samples > 100, `the recording holds the drive (${samples} samples)`);
    await page.click("#rec-keep");
    await waitFor(async () => (await page.getAttribute("#rec-kept", "data-kept")) === "1", 5000,
      "the page to count the kept episode");
    await page.screenshot({ path: path.join(args.out, "teleop.png"), fullPage: true });

    const episode = await getJson(base, "/v1/record/episode?index=0");
    check(episode.instruction === kInstruction, `the kept episode has the typed instruction ("${episode.instruction}")`);
    check(episode.samples === samples, `the kept episode has the ${samples} samples shown (${episode.samples})`);
    check(episode.frames === samples, "every sample has a camera frame");
    const topV = Math.max(...episode.actions.map((a) => a[0]));
    const topOmega = Math.max(...episode.actions.map((a) => a[1]));
    check(topV > 0.2 && topOmega > 0.2,
      `the recorded actions drove forward (v up to ${topV.toFixed(2)}) and turned left (omega up to ${topOmega.toFixed(2)})`);
  });
  const stopped = await interruptServer(server.child);
  if (stopped) throw stopped;
  log("ok: SIGINT stopped the server cleanly");
}

async function main() {
  const args = parseArgs(process.argv, { out: "teleop-e2e-out", timeoutS: 60, task: "nav" },
    { "--timeout-s": ["timeoutS", "number"], "--task": ["task", "string"] });
  fs.mkdirSync(args.out, { recursive: true });
  const recordings = path.join(args.out, "recordings");
  fs.rmSync(recordings, { recursive: true, force: true });
  // serve_teleop_train trains into OUT/train on this recording: a fresh recording, a fresh run.
  fs.rmSync(path.join(args.out, "train"), { recursive: true, force: true });
  const serveArgs = ["serve", "--teleop", "--port", "0", "--task", args.task, "--seed", "2",
                     "--episode-log", recordings, ...(args.task === "nav" ? ["--target", "ball"] : [])];
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 30, stderr: "tail" });
  await runAgainstServer("teleop-e2e", server, args.timeoutS, () => run(args, server));
}

runMain("teleop-e2e", main);
