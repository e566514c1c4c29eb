#!/usr/bin/env bash
# Parallel closed-loop evaluation on this machine (docs/distributed.md, issue 28): wall time of
# `vla eval --closed-loop` serial and with `--workers 2`, alternately, REPEATS rounds, on
# models/nav_demo; checks every round's results.json episodes are identical to the first serial
# run's, and prints the speed-up of the best rounds.
#
#   bench/eval_workers.sh [EPISODES_PER_TARGET]     (default 6: 36 episodes with --held-out)
#
# Env: REPEATS (default 2), VLA (the binary), POLICY (default models/nav_demo), WORK (scratch).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
VLA="${VLA:-$here/build/bin/vla}"
POLICY="${POLICY:-$here/models/nav_demo}"
WORK="${WORK:-/tmp/vla_bench_eval_workers}"
N="${1:-6}"
mkdir -p "$WORK"
args=(eval --policy "$POLICY" --closed-loop "$N" --held-out --replan-every 1)

timed() {  # out dir, extra args: prints the wall seconds
  local out="$1"
  shift
  rm -rf "$out"
  local t0 t1
  t0=$(date +%s.%N)
  "$VLA" "${args[@]}" --out "$out" "$@" >"$out.log" 2>&1
  t1=$(date +%s.%N)
  python3 -c "print(f'{$t1 - $t0:.2f}')"
}

same() {  # two result dirs: the closed-loop episodes and groups equal
  python3 - "$1/results.json" "$2/results.json" <<'PY'
import json, sys
a, b = (json.load(open(p))["closed_loop"] for p in sys.argv[1:3])
print("identical" if a["episodes"] == b["episodes"] and a["groups"] == b["groups"] else "DIFFERENT")
PY
}

serial=() two=() verdicts=()
for ((i = 0; i < ${REPEATS:-2}; ++i)); do
  serial+=("$(timed "$WORK/serial_$i")")
  two+=("$(timed "$WORK/two_$i" --workers 2)")
  verdicts+=("$(same "$WORK/serial_0" "$WORK/serial_$i")/$(same "$WORK/serial_0" "$WORK/two_$i")")
done
echo "rounds (s): serial ${serial[*]} | --workers 2 ${two[*]}; results vs the first serial run: ${verdicts[*]}; load: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "${serial[*]}" "${two[*]}" "$N" <<'PY'
import sys
s = min(map(float, sys.argv[1].split())); t = min(map(float, sys.argv[2].split()))
print(f"vla eval --closed-loop {sys.argv[3]} --held-out (best round): serial {s:.2f} s, --workers 2 {t:.2f} s: {s / t:.2f}x")
PY
