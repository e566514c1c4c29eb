// Browser test of the console's microphone panel (run by CTest as serve_browser_microphone):
// `vla serve --task tabletop --target bell` with a tiny untrained policy of the tabletop's shape,
// headless Chromium through playwright-core. It checks, against what the server says:
//   - the panel is shown (GET /v1/sounds: "microphone") and its kind list is the server's;
//   - the waveform and spectrogram canvases draw GET /v1/audio's window (256 peaks, one column
//     per log-mel frame, not all black);
//   - Play sound (a bell, before the episode starts, so it is the episode's bell and the
//     untrained arm's motion does not end the episode) is heard: after Send the drawn window's
//     RMS rises from the silence before t = 0 past the room noise.
// Bounded: everything within --timeout-s (default 50 s). Screenshot OUT/microphone.png.
//
//   node tests/web/microphone_e2e.mjs --vla build/bin/vla --chromium /usr/bin/chromium \
//        --checkpoint DIR --out build/microphone_e2e
import fs from "node:fs";
import path from "node:path";
import {
  parseArgs, makeLog, makeCheck, waitFor, startServer, withConsolePage, runAgainstServer, runMain,
} from "./lib.mjs";

const log = makeLog("microphone-e2e");
const check = makeCheck(log);

// What the two canvases hold: the data attributes the panel sets and whether any pixel of the
// spectrogram is lit.
function panel(page) {
  return page.evaluate(() => {
    const wave = document.getElementById("mic-wave"), spec = document.getElementById("mic-spec");
    const d = spec.getContext("2d").getImageData(0, 0, spec.width, spec.height).data;
    let lit = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 60) lit++;
    return { hidden: document.getElementById("mic-panel").hidden, points: Number(wave.dataset.points || 0),
             rms: Number(wave.dataset.rms || 0), columns: Number(spec.dataset.columns || 0), lit,
             polls: window.vlaMicrophone ? window.vlaMicrophone.polls : 0,
             time: window.vlaMicrophone && window.vlaMicrophone.audio ? window.vlaMicrophone.audio.time_s : 0 };
  });
}

async function run(args, server) {
  await withConsolePage(args, server, "microphone", log, async (page) => {
    const sounds = await page.evaluate(async () => (await fetch("/v1/sounds")).json());
    check(sounds.microphone === true, "the tabletop world has a microphone");
    await waitFor(async () => !(await panel(page)).hidden, 10000, "the microphone panel");
    const kinds = await page.$$eval("#sound-kind option", (os) => os.map((o) => o.value));
    check(JSON.stringify(kinds) === JSON.stringify(sounds.kinds), `the kind list is the server's (${kinds.join(", ")})`);
    check((await page.$eval("#sound-kind", (s) => s.value)) === "bell", "the bell is picked first");

    const before = await waitFor(async () => {
      const p = await panel(page);
      return p.polls >= 2 && p.columns > 0 ? p : null;
    }, 10000, "the panel to draw a window");
    log("before", JSON.stringify(before));
    check(before.points === 256, `the waveform has 256 buckets (${before.points})`);
    check(before.columns > 40, `the spectrogram has one column per frame (${before.columns})`);
    check(before.rms < 0.02, `silence before t = 0 (RMS ${before.rms})`);

    await page.fill("#sound-gain", "0.8");
    await page.click("#sound-play");
    await waitFor(async () => (await page.textContent("#sound-message")).startsWith("played bell"), 5000,
      "the server to play the bell");
    await page.fill("#instruction", "If the bell rings, pick up the tape and put it in the bin.");
    await page.click("#send");
    const after = await waitFor(async () => {
      const p = await panel(page);
      return p.time > 0.4 ? p : null;
    }, 20000, "a window 0.4 s into the episode");
    log("after", JSON.stringify(after));
    check(after.rms > 0.05, `the bell is heard: RMS ${after.rms} (room noise is 0.01)`);
    check(after.lit > 100, `the spectrogram lights up (${after.lit} bright pixels)`);
    await page.screenshot({ path: path.join(args.out, "microphone.png"), fullPage: true });
  });
}

async function main() {
  const args = parseArgs(process.argv, { out: "microphone-e2e-out", timeoutS: 50 },
    { "--timeout-s": ["timeoutS", "number"] });
  if (!args.checkpoint) throw new Error("--checkpoint DIR is required");
  fs.mkdirSync(args.out, { recursive: true });
  const serveArgs = ["serve", "--port", "0", "--task", "tabletop", "--target", "bell", "--seed", "3",
    "--checkpoint", args.checkpoint];
  const server = startServer(args.vla, serveArgs, { log, urlTimeoutS: 30, stderr: "tail" });
  await runAgainstServer("microphone-e2e", server, args.timeoutS, () => run(args, server));
}

runMain("microphone-e2e", main);
