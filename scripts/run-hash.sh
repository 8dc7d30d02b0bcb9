#!/usr/bin/env bash
# A hash of whole runs, to show that a refactor leaves every bit where it was.
# Runs the seed cell (both bench profiles' states from fresh packings, a short strain),
# one wall impact and one sphere impact, and prints one sha256 per output with the
# timing fields (wall_s, particle_steps_per_s) removed, and the run summary's `validity`
# section (added after the hashes were first taken; it reports on the values, it is not one).
# Usage: scripts/run-hash.sh [BINARY]   (default target/release/bagnold)
set -euo pipefail
bin=${1:-target/release/bagnold}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# JSON without the timing fields and any further keys named after the file.
strip() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); [d.pop(k,None) for k in ["wall_s","particle_steps_per_s"]+sys.argv[2:]]; print(json.dumps(d,sort_keys=True))' "$@"; }
for p in seed-collisional seed-dense; do
  "$bin" run "profiles/$p.toml" --out "$tmp/$p" \
    --set measure.max_strain=1.5 --set measure.min_strain=0.5 --set output.progress=false >/dev/null 2>&1 \
    || [ $? = 4 ]  # stopped at max_strain: not converged, results written
  # validity (the summary's validity section), profiles (the profile-derived keys, added
  # with profiles.csv, hashed on its own line) and ingredients (the model's parts a run
  # switched on, added with the [model] section), lid_budget (the lid law's terms, added
  # 2026-12-18; they restate the lid's history): not physics values.
  echo "$p summary    $(strip "$tmp/$p/summary.json" validity profiles ingredients lid_budget | sha256sum | cut -c1-16)"
  echo "$p timeseries $(sha256sum < "$tmp/$p/timeseries.csv" | cut -c1-16)"
  echo "$p profiles   $(sha256sum < "$tmp/$p/profiles.csv" | cut -c1-16)"
done
for w in "" "--wall" "--angle-deg 40 --spin 30 --diameter2 0.03" "--wall --angle-deg 40"; do
  "$bin" collide $w --json > "$tmp/collide.json"
  # energy_closure_rel: added to the impact's output with the wall-ledger fix.
  echo "collide $w: $(strip "$tmp/collide.json" energy_closure_rel | sha256sum | cut -c1-16)"
done
