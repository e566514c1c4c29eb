#!/usr/bin/env bash
# Data-parallel training throughput on this machine (docs/distributed.md, issue 28): samples/s of
#   1 rank × 1 thread, 1 rank × 2 threads, 2 ranks × 1 thread (`vla train --nproc 2`)
# on configs/nav_flow.yaml, measured side by side in one run, with the same global batch
# (batch_size 16 for one rank, 8 per rank for two: the weights they train are the same);
# and the machine's ceiling for two processes: two independent single-process, single-thread
# runs of batch 8 at the same time (no collectives at all), their samples/s summed. Data
# parallelism cannot beat that sum; where it is well under 2 × the 1 × 1 rate, the two cores
# do not run two such processes at full speed (shared caches, memory bandwidth, other tenants).
#
#   bench/distributed_train.sh [STEPS]        (default 60 steps per run; needs build/bin/vla)
#   DELAYS="0 5 20" bench/distributed_train.sh [STEPS]
#       instead: only 2 ranks × 1 thread, once per simulated network latency (VLA_DIST_DELAY_MS,
#       docs/distributed.md "Simulating a slow network"), with the communication share: rank 0's
#       time blocked in collectives over its optimizer-step time (comm_share, metrics.jsonl)
#
# Env: REPEATS (rounds, default 2), VLA (the binary), DATA (an episode set; default: 24 expert twist episodes at 128 × 128
# recorded once into $WORK), WORK (scratch, default /tmp/vla_bench_distributed), BATCH (the
# global batch, default 16). The rate is the mean examples_per_s of metrics.jsonl over the
# logged windows after the first (which holds start-up: tokenizer, normalizers, first batches).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
VLA="${VLA:-$here/build/bin/vla}"
WORK="${WORK:-/tmp/vla_bench_distributed}"
STEPS="${1:-60}"
BATCH="${BATCH:-16}"
mkdir -p "$WORK"
DATA="${DATA:-$WORK/nav_dart128}"
if [[ ! -f "$DATA/episodes.hdf5" ]]; then
  echo "recording 24 expert episodes into $DATA (once)" >&2
  "$VLA" record --task nav --out "$DATA" --episodes 24 --interface twist --perturb 0.5 \
    --width 128 --height 128 >/dev/null
fi

common=(--config "$here/configs/nav_flow.yaml" --quiet --set "data.path=$DATA"
  --set "steps=$STEPS" --set log_every=10 --set eval_every=0 --set checkpoint_every=0
  --set schedule.warmup_steps=5)

# The mean examples/s of a run's metrics lines, the first window left out.
rate() {
  python3 - "$1/metrics.jsonl" <<'PY'
import json, sys
r = [json.loads(l)["examples_per_s"] for l in open(sys.argv[1]) if '"loss"' in l]
r = r[1:] if len(r) > 1 else r
print(f"{sum(r) / len(r):.1f}")
PY
}

# Two independent runs at once (name prefix, then vla train arguments): the sum of their rates.
pair() {
  local name="$1"
  shift
  rm -rf "$WORK/${name}_a" "$WORK/${name}_b"
  "$VLA" train "${common[@]}" --out "$WORK/${name}_a" "$@" >"$WORK/${name}_a.log" 2>&1 &
  "$VLA" train "${common[@]}" --out "$WORK/${name}_b" "$@" >"$WORK/${name}_b.log" 2>&1
  wait
  python3 -c 'import sys; print(f"{float(sys.argv[1]) + float(sys.argv[2]):.1f}")' \
    "$(rate "$WORK/${name}_a")" "$(rate "$WORK/${name}_b")"
}

run() {  # name, then vla train arguments
  local name="$1"
  shift
  rm -rf "$WORK/$name"
  "$VLA" train "${common[@]}" --out "$WORK/$name" "$@" >"$WORK/$name.log" 2>&1
  rate "$WORK/$name"
}

if [[ -n "${DELAYS:-}" ]]; then
  echo "configs/nav_flow.yaml, 2 ranks x 1 thread, batch $((BATCH / 2)) per rank, $STEPS steps per run:"
  for ms in $DELAYS; do
    name="r2t1_delay$ms"
    rm -rf "$WORK/$name"
    VLA_DIST_DELAY_MS="$ms" "$VLA" train "${common[@]}" --out "$WORK/$name" --set threads=1 \
      --set "batch_size=$((BATCH / 2))" --nproc 2 >"$WORK/$name.log" 2>&1
    # The metrics lines after the first window; the run's whole share from rank 0's last line.
    python3 - "$WORK/$name" "$ms" <<'PY'
import json, re, sys
lines = [json.loads(l) for l in open(sys.argv[1] + "/metrics.jsonl") if '"loss"' in l]
lines = lines[1:] if len(lines) > 1 else lines
rate = sum(l["examples_per_s"] for l in lines) / len(lines)
share = sum(l["comm_share"] for l in lines) / len(lines)
m = re.search(r"spent ([\d.]+) of ([\d.]+) ms per optimizer step", open(sys.argv[1] + ".log").read())
per = f", {m.group(1)} of {m.group(2)} ms per step blocked (whole run)" if m else ""
print(f"  VLA_DIST_DELAY_MS={sys.argv[2]:>4}: {rate:7.1f} samples/s, comm share {share:.3f}{per}")
PY
  done
  echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi

# The three layouts interleaved, REPEATS rounds, the best round of each kept: a load beside the
# bench (a build, another test run) slows some runs, never speeds one up.
half=$((BATCH / 2))
best() { python3 -c 'import sys; print(max(map(float, sys.argv[1:])))' "$@"; }
a=() b=() c=() d=()
for ((i = 0; i < ${REPEATS:-2}; ++i)); do
  a+=("$(run r1t1 --set threads=1 --set "batch_size=$BATCH")")
  b+=("$(run r1t2 --set threads=2 --set "batch_size=$BATCH")")
  c+=("$(run r2t1 --set threads=1 --set "batch_size=$half" --nproc 2)")
  d+=("$(pair solo2 --set threads=1 --set "batch_size=$half")")
done
echo "rounds (samples/s): 1x1 ${a[*]} | 1x2 ${b[*]} | 2x1 ${c[*]} | 2 independent ${d[*]}; load: $(cut -d' ' -f1-3 /proc/loadavg)"
r11=$(best "${a[@]}") r12=$(best "${b[@]}") r21=$(best "${c[@]}") rind=$(best "${d[@]}")
python3 - "$r11" "$r12" "$r21" "$rind" "$BATCH" "$STEPS" <<'PY'
import sys
a, b, c, d = map(float, sys.argv[1:5])
print(f"configs/nav_flow.yaml, global batch {sys.argv[5]}, {sys.argv[6]} steps per run, best round, samples/s:")
print(f"  1 rank  x 1 thread : {a:8.1f}")
print(f"  1 rank  x 2 threads: {b:8.1f}   ({b / a:.2f}x of 1x1)")
print(f"  2 ranks x 1 thread : {c:8.1f}   ({c / a:.2f}x of 1x1, {c / b:.2f}x of 1x2)")
print(f"  2 independent runs : {d:8.1f}   ({d / a:.2f}x of 1x1: the ceiling; 2 ranks reach {c / d:.2f} of it)")
PY
