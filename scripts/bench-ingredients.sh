#!/bin/bash
# What the model's ingredients cost, from alternated `bagnold bench` runs (the machine is
# shared: each pair runs back to back, which goes first swapping every repetition).
#
#   scripts/bench-ingredients.sh [BIN=target/release/bagnold] [REPS=7] [OUT=ingredients.jsonl]
#
# Pairs: seed-collisional with the step compiled for it against the same scene with every
# step part compiled in but off (--widest-step: gravity and walls compiled in, none at run
# time), 20000 steps; gas-frictionless against gas-full (8000 spheres, the same start),
# 5000 steps. All on 1 thread. Prints the medians and the median of the per-repetition
# ratios, of the wall-time rates and of the thread's CPU-time rates (`cpu_s`: the time it
# ran on a core, not the time it waited for one; the steadier of the two when the machine
# is shared).
set -euo pipefail
BIN=${1:-target/release/bagnold}
REPS=${2:-7}
OUT=${3:-ingredients.jsonl}
: > "$OUT"
run() { # label, then bench arguments
  local label=$1; shift
  local load; load=$(cut -d' ' -f1 /proc/loadavg)
  local r; r=$("$BIN" bench --threads 1 --json "$@")
  echo "{\"label\":\"$label\",\"rep\":$rep,\"load1\":$load,\"r\":$r}" >> "$OUT"
}
for rep in $(seq 1 "$REPS"); do
  if [ $((rep % 2)) -eq 1 ]; then
    run cell --scene seed-collisional --steps 20000
    run cell-widest --scene seed-collisional --steps 20000 --widest-step
    run gas-full --scene gas-full --steps 5000
    run gas-frictionless --scene gas-frictionless --steps 5000
  else
    run cell-widest --scene seed-collisional --steps 20000 --widest-step
    run cell --scene seed-collisional --steps 20000
    run gas-frictionless --scene gas-frictionless --steps 5000
    run gas-full --scene gas-full --steps 5000
  fi
done
python3 - "$OUT" <<'PY'
import json, statistics as st, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
reps = sorted({d["rep"] for d in rows})
for key, what in [("particle_steps_per_s", "wall"), ("particle_steps_per_cpu_s", "cpu")]:
    rate = lambda lab, rep: next(d["r"][key] for d in rows if d["label"] == lab and d["rep"] == rep)
    print(f"\n{what} time:\n")
    print("| pair | median A (M/s) | median B (M/s) | median of B/A per repetition | range of B/A |")
    print("|---|---|---|---|---|")
    for a, b in [("cell", "cell-widest"), ("gas-full", "gas-frictionless")]:
        ra = [rate(a, r) for r in reps]
        rb = [rate(b, r) for r in reps]
        q = [y / x for x, y in zip(ra, rb)]
        print(f"| {a} (A) vs {b} (B) | {st.median(ra)/1e6:.2f} | {st.median(rb)/1e6:.2f} | {st.median(q):.3f} | {min(q):.3f}-{max(q):.3f} |")
loads = [d["load1"] for d in rows]
print(f"\n{len(reps)} repetitions; load average during the runs: {min(loads)}-{max(loads)}")
PY
