#!/usr/bin/env bash
# Measured normal restitution vs impact speed for both damping calibrations (README table).
# Usage: scripts/restitution-table.sh [EPS] [STEPS_PER_CONTACT]
set -euo pipefail
eps=${1:-0.75}
n=${2:-200}
bin=${BAGNOLD:-target/release/bagnold}
printf '| damping | target ε | 0.01 m/s | 0.1 m/s | 1 m/s | 10 m/s |\n|---|---|---|---|---|---|\n'
for mode in "restitution" "seed-formula --damping-stiffness tangent" "seed-formula --damping-stiffness secant"; do
  for other in "" "--wall"; do
    row="| ${mode/--damping-stiffness /k = }${other:+, wall} | $eps |"
    for v in 0.01 0.1 1 10; do
      # shellcheck disable=SC2086
      e=$($bin collide --damping $mode $other --friction 0 --restitution "$eps" --speed "$v" \
            --steps-per-contact "$n" --json | python3 -c 'import json,sys; print("%.4f" % json.load(sys.stdin)["normal_restitution"])')
      row="$row $e |"
    done
    echo "$row"
  done
done
