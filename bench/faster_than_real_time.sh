#!/usr/bin/env bash
# `vla serve` faster than real time vs real time (docs/serve.md): one nav episode each way, same
# seed and target, with models/nav_demo; prints steps, outcome, episode (robot) time, the
# executor's speed-up and the wall time. Usage: bench/faster_than_real_time.sh [VLA binary]
set -e
VLA=${1:-build/bin/vla}
log=$(mktemp); $VLA serve --port 0 --seed 3 --target medkit > $log 2>&1 &
pid=$!; trap "kill $pid 2>/dev/null" EXIT
for i in $(seq 100); do url=$(grep -o 'http://[^ ]*' $log | head -1); [ -n "$url" ] && break; sleep 0.2; done
url=${url%%\?*}; url=${url%/}
run() {
  curl -s -XPOST $url/v1/speed -d "{\"faster_than_real_time\": $1}" >/dev/null
  curl -s -XPOST $url/v1/episode -d '{"seed": 3, "target": "medkit", "instruction": "find the medical kit"}' >/dev/null
  t0=$(date +%s.%N)
  while :; do s=$(curl -s $url/v1/status); st=$(echo "$s" | python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["state"], j["steps"], j["outcome"], round(j["episode_time_s"],1), round(j["executor"]["speedup"],2))'); set -- $st; [ "$1" = done ] && break; sleep 0.2; done
  t1=$(date +%s.%N); echo "fast=$FAST: $st wall=$(echo "$t1-$t0"|bc)"
}
FAST=false run false; FAST=true run true; FAST=false run false; FAST=true run true
