#!/usr/bin/env python3
"""Measures teleoperated recording: starts `vla serve --teleop --task TASK`, records SECONDS of
driving commanded over HTTP at 20 Hz (as web/teleop.js does), keeps the episode and prints the
samples written per second against the executor's control rate, plus how far the robot moved.
docs/teleop.md quotes its output.

  scripts/teleop_rate.py [--vla build/bin/vla] [--task nav|tabletop] [--seconds 10]
"""
import argparse
import json
import math
import re
import subprocess
import sys
import tempfile
import time
import urllib.request

COMMANDS = {  # the command space's values held down for the whole recording
    "nav": [0.3, 0.4],  # v m/s, omega rad/s: a slow left circle
    "tabletop": [0.0, 0.0, 0.002, 0.0, 0.0, 0.0, 1.0],  # hand up 2 mm per control step
}


def call(base, method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=10) as res:
        return json.loads(res.read())


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vla", default="build/bin/vla")
    p.add_argument("--task", default="nav", choices=sorted(COMMANDS))
    p.add_argument("--seconds", type=float, default=10.0)
    args = p.parse_args()
    out = tempfile.mkdtemp(prefix="vla-teleop-rate-")
    server = subprocess.Popen([args.vla, "serve", "--teleop", "--task", args.task, "--port", "0",
                               "--episode-log", out + "/recordings"],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        base = None
        for line in server.stdout:
            m = re.match(r"vla serve: (http://\S+?)/?$", line.strip())
            if m:
                base = m.group(1)
                break
        if base is None:
            sys.exit("vla serve printed no URL")
        call(base, "POST", "/v1/record", {"op": "start", "instruction": "measure the recorder"})
        before = call(base, "GET", "/v1/status")["robot"]["position"]
        until = time.monotonic() + args.seconds
        while time.monotonic() < until:
            call(base, "POST", "/v1/teleop/command", {"values": COMMANDS[args.task]})
            time.sleep(0.05)
        after = call(base, "GET", "/v1/status")["robot"]["position"]
        call(base, "POST", "/v1/record", {"op": "stop"})
        rec = call(base, "GET", "/v1/record")
        kept = call(base, "POST", "/v1/record", {"op": "keep"})
        episode = call(base, "GET", f"/v1/record/episode?index={kept['episode']}")
        print(f"task {args.task}: {rec['samples']} samples over {rec['duration_s']:.2f} s = "
              f"{rec['rate_hz']:.2f} samples/s written; control loop {rec['control_rate_hz']:.2f} Hz "
              f"(target {rec['control_hz']:.0f}); {rec['frames']} distinct camera frames "
              f"({rec['frames'] / max(rec['duration_s'], 1e-9):.1f}/s)")
        print(f"read back: {episode['samples']} samples, instruction '{episode['instruction']}'")
        moved = math.dist(before, after)
        print(f"robot moved {moved:.3f} m ({' '.join(f'{v:.3f}' for v in before)} -> "
              f"{' '.join(f'{v:.3f}' for v in after)})")
    finally:
        server.terminate()
        server.wait(timeout=20)


if __name__ == "__main__":
    main()
