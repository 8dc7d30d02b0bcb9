#!/bin/bash
# Time two bagnold binaries alternately on the standard scenes and print medians.
#
#   scripts/bench-before-after.sh BEFORE_BIN AFTER_BIN [REPS=3] [OUT=before-after.jsonl]
#
# Each repetition runs seed-dense, seed-collisional (20000 steps) and tiled-100k (500
# steps) on 1 thread, and tiled-100k on 2 threads, with both binaries, swapping which goes
# first every repetition; one JSON line per run (the `bagnold bench --json` object plus
# the binary, the repetition and the 1-minute load average). Then prints the medians,
# their ratio, and the median stage shares. CONFIGS (e.g. "seed-dense 1 20000,tiled-100k 1
# 500": scene, threads, steps) replaces the list of runs. A binary can be a script that
# execs one with an environment (e.g. BAGNOLD_SIMD=baseline).
set -euo pipefail
BEFORE=$1
AFTER=$2
REPS=${3:-3}
OUT=${4:-before-after.jsonl}
IFS=, read -r -a configs <<< "${CONFIGS:-seed-dense 1 20000,seed-collisional 1 20000,tiled-100k 1 500,tiled-100k 2 500}"
for rep in $(seq 1 "$REPS"); do
  for cfg in "${configs[@]}"; do
    set -- $cfg
    if [ $((rep % 2)) -eq 1 ]; then order="before after"; else order="after before"; fi
    for side in $order; do
      if [ "$side" = before ]; then bin=$BEFORE; else bin=$AFTER; fi
      load=$(cut -d' ' -f1 /proc/loadavg)
      r=$("$bin" bench --scene "$1" --threads "$2" --steps "$3" --json)
      echo "{\"bin\":\"$side\",\"rep\":$rep,\"load1\":$load,\"r\":$r}" >> "$OUT"
    done
  done
done
python3 - "$OUT" <<'PY'
import json, statistics as st, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
keys = []
for d in rows:
    k = (d["r"]["scene"], d["r"]["threads"])
    if k not in keys:
        keys.append(k)
sel = lambda k, side: [d["r"] for d in rows if (d["r"]["scene"], d["r"]["threads"]) == k and d["bin"] == side]
print("| scene | threads | before | after | after/before |")
print("|---|---|---|---|---|")
for k in keys:
    b = st.median(r["particle_steps_per_s"] for r in sel(k, "before")) / 1e6
    a = st.median(r["particle_steps_per_s"] for r in sel(k, "after")) / 1e6
    print(f"| {k[0]} | {k[1]} | {b:.2f} M/s | {a:.2f} M/s | {a / b:.2f} |")
print()
stages = ["integrate", "neighbor", "filter", "force", "scatter", "servo_and_checks"]
print("| scene | threads | side | " + " | ".join(stages) + " |")
print("|---|---|---|" + "---|" * len(stages))
for k in keys:
    for side in ["before", "after"]:
        rs = sel(k, side)
        print(f"| {k[0]} | {k[1]} | {side} | " + " | ".join(
            f"{100 * st.median(r['stages'][s] for r in rs):.0f} %" for s in stages) + " |")
loads = [d["load1"] for d in rows]
print(f"\nload average during the runs: {min(loads)}-{max(loads)}")
PY
