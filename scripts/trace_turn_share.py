#!/usr/bin/env python3
"""How often a nav policy keeps turning with its target straight ahead, by distance.

    scripts/trace_turn_share.py TRACE.csv [--bearing-deg 8] [--omega 0.6] [--bin-m 0.75]

TRACE.csv is a step trace of `vla eval --trace` (docs/evaluation.md, "Step traces"). Only the
steps with the goal in view and within +-bearing-deg of the camera axis count; there the scripted
expert steers straight at the goal. For each distance bin the script prints how many such steps
the trace holds and the share in which the policy's yaw rate exceeds --omega rad/s (the search
turn is 0.9 rad/s): the "search turn with the target centred" failure of docs/training.md,
"Closed-loop diagnosis". The last bin holds everything beyond six bins.

Standard library only.
"""

import argparse
import csv
import sys


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trace", help="CSV written by vla eval --trace")
    parser.add_argument("--bearing-deg", type=float, default=8.0)
    parser.add_argument("--omega", type=float, default=0.6)
    parser.add_argument("--bin-m", type=float, default=0.75)
    args = parser.parse_args()

    last_bin = 6
    steps = [0] * (last_bin + 1)
    turning = [0] * (last_bin + 1)
    episodes = set()
    rows = 0
    try:
        with open(args.trace, newline="") as f:
            for row in csv.DictReader(f):
                rows += 1
                episodes.add(row["episode"])
                if row["goal_visible"] != "1":
                    continue
                if abs(float(row["goal_bearing_deg"])) > args.bearing_deg:
                    continue
                b = min(int(float(row["goal_distance_m"]) / args.bin_m), last_bin)
                steps[b] += 1
                turning[b] += abs(float(row["omega"])) > args.omega
    except (OSError, KeyError, ValueError) as e:
        print(f"trace_turn_share: cannot read {args.trace}: {e!r}", file=sys.stderr)
        return 1

    print(f"{len(episodes)} episodes, {rows} steps")
    for b in range(last_bin + 1):
        if steps[b] == 0:
            continue
        lo = b * args.bin_m
        span = f">= {lo:.2f} m" if b == last_bin else f"{lo:.2f}-{lo + args.bin_m:.2f} m"
        print(f"{span}: {steps[b]} steps, turning {100.0 * turning[b] / steps[b]:.0f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
