#!/usr/bin/env bash
# Side-by-side throughput of LAMMPS (Debian) and bagnold on the plane-shear
# benchmark scenes of scenes.conf, single thread.
#
#   bash benches/peers/compare.sh [SCENE|all] [RUNS]      (defaults: all 3)
#
# Options (environment):
#   BAGNOLD_BIN=path   bagnold binary (default: <repo>/target/release/bagnold)
#   BAGNOLD_BUILD=1    run `cargo build --release` first (default 0: use the binary as is)
#   FRESH=1            redo the cached preparation runs in work/
#   LMP=cmd            LAMMPS command (default: lmp)
#
# For each scene: prepare a steady sheared state once (cached in work/), then run
# LAMMPS and bagnold alternately, RUNS times each (LAMMPS, bagnold, LAMMPS, ...).
# LAMMPS particle-steps/s = atoms * steps / "Loop time" of the timed run;
# bagnold's comes from `bagnold bench --scene NAME --threads 1 --json`, key
# particle_steps_per_s.  If that command fails, bagnold is skipped with a message
# and the LAMMPS numbers are still reported.  Logs and results go to work/.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
INC="$HERE/lammps"
WORK="$HERE/work"
LMP=${LMP:-lmp}
BAGNOLD_BIN=${BAGNOLD_BIN:-$ROOT/target/release/bagnold}
SCENE=${1:-all}
RUNS=${2:-3}
export OMP_NUM_THREADS=1

case "$RUNS" in ''|*[!0-9]*) echo "RUNS must be a number" >&2; exit 2;; esac

bash "$HERE/install-lammps.sh" >"$WORK.version.tmp" 2>&1 || { cat "$WORK.version.tmp" >&2; exit 1; }
mkdir -p "$WORK"
mv "$WORK.version.tmp" "$WORK/lammps-version.txt"
LAMMPS_VERSION=$(tail -1 "$WORK/lammps-version.txt")

# scenes: name n_total nx ny sigma V prep tx ty spin timed check
mapfile -t SCENES < <(grep -v '^[[:space:]]*\(#\|$\)' "$HERE/scenes.conf")
selected=()
for line in "${SCENES[@]}"; do
  name=${line%% *}
  if [ "$SCENE" = all ] || [ "$SCENE" = "$name" ]; then selected+=("$line"); fi
done
if [ ${#selected[@]} -eq 0 ]; then
  echo "unknown scene '$SCENE'; known: $(printf '%s ' "${SCENES[@]%% *}")" >&2
  exit 2
fi

if [ "${BAGNOLD_BUILD:-0}" = 1 ]; then
  echo "building bagnold (cargo build --release) ..."
  (cd "$ROOT" && cargo build --release --quiet) || echo "bagnold: build failed; it will be skipped"
fi

stamp=$(date -u +%Y%m%dT%H%M%SZ)
RESULTS="$WORK/results-$stamp.jsonl"
: >"$RESULTS"

# warn when the machine is busy: both engines share it and the numbers suffer
busy_note() {
  local load
  load=$(cut -d' ' -f1 /proc/loadavg)
  awk -v l="$load" 'BEGIN { exit !(l > 0.8) }' && echo "  (note: load average $load before this run; the machine is not idle)"
  return 0
}

# prepare (or reuse) the sheared steady state for a set of prep parameters
prepare() {
  local n_total=$1 nx=$2 ny=$3 sigma=$4 V=$5 prep=$6
  local key
  key=$(cat "$INC/make_packing.py" "$INC/in.prep" "$INC"/*.lmp \
        <(echo "$n_total $nx $ny $sigma $V $prep") | sha1sum | cut -c1-10)
  local state="$WORK/state-$key.data"
  if [ -s "$state" ] && [ "${FRESH:-0}" != 1 ]; then
    echo "$state"; return 0
  fi
  python3 "$INC/make_packing.py" --n-total "$n_total" --nx "$nx" --ny "$ny" \
    --out "$WORK/pack-$key.data" --csv "$WORK/pack-$key.csv" >&2
  echo "  preparing state $key: sigma=$sigma Pa V=$V m/s, $prep steps (not timed) ..." >&2
  if ! "$LMP" -in "$INC/in.prep" -var inc "$INC" -var sigma "$sigma" -var V "$V" \
        -var steps "$prep" -var nthermo $((prep / 10)) \
        -var data_in "$WORK/pack-$key.data" -var data_out "$state.tmp" \
        -log "$WORK/prep-$key.log" -screen none >/dev/null 2>&1; then
    echo "LAMMPS preparation failed; see $WORK/prep-$key.log" >&2
    grep -m3 ERROR "$WORK/prep-$key.log" >&2 || true
    return 1
  fi
  mv "$state.tmp" "$state"
  grep '^PREP_END' "$WORK/prep-$key.log" | sed 's/^/  /' >&2
  echo "$state"
}

echo "CPU: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1), $(nproc) cores"
echo "$LAMMPS_VERSION"
echo "runs per engine: $RUNS, alternating; single thread"

for line in "${selected[@]}"; do
  read -r name n_total nx ny sigma V prep tx ty spin timed check <<<"$line"
  echo
  echo "== $name: $n_total x ${tx}x${ty} particles, sigma=$sigma Pa, V=$V m/s, $timed timed steps"
  state=$(prepare "$n_total" "$nx" "$ny" "$sigma" "$V" "$prep")
  bag_ok=1
  for run in $(seq 1 "$RUNS"); do
    # --- LAMMPS
    log="$WORK/bench-$name-$stamp-$run.log"
    busy_note
    if "$LMP" -in "$INC/in.bench" -var inc "$INC" -var sigma "$sigma" -var V "$V" \
         -var data_in "$state" -var tile_x "$tx" -var tile_y "$ty" \
         -var spin "$spin" -var timed "$timed" -var check "$check" \
         -log "$log" -screen none >/dev/null 2>&1; then
      lam=$(python3 "$HERE/peerlib.py" lammps "$log")
      python3 -c 'import json,sys; r=json.loads(sys.argv[1]); c=r.get("check",{});
print("  LAMMPS  run %s: %.3f M particle-steps/s  (%d atoms x %d steps in %.2f s; %d rebuilds; sigma_bottom/applied %.2f, e_cell %.2f)"
 % (sys.argv[2], r["particle_steps_per_s"]/1e6, r["atoms"], r["steps"], r["loop_s"], r.get("neighbor_builds",-1),
    c.get("sigma_bottom",0)/max(c.get("sigma_applied",1),1), c.get("e_cell",float("nan"))))' "$lam" "$run"
    else
      echo "  LAMMPS  run $run: FAILED, see $log"; grep -m3 ERROR "$log" || true
      lam=null
    fi
    # --- bagnold
    bag=null
    if [ $bag_ok = 1 ]; then
      out="$WORK/bagnold-$name-$stamp-$run.out"
      busy_note
      if [ -x "$BAGNOLD_BIN" ] && \
         "$BAGNOLD_BIN" bench --scene "$name" --threads 1 --json >"$out" 2>"$out.err" && \
         bag=$(python3 "$HERE/peerlib.py" bagnold "$out"); then
        python3 -c 'import json,sys; r=json.loads(sys.argv[1]);
print("  bagnold run %s: %.3f M particle-steps/s" % (sys.argv[2], r["particle_steps_per_s"]/1e6))' "$bag" "$run"
      else
        bag=null; bag_ok=0
        if [ ! -x "$BAGNOLD_BIN" ]; then
          echo "  bagnold: skipped, no binary at $BAGNOLD_BIN (cargo build --release, or BAGNOLD_BUILD=1)"
        else
          echo "  bagnold: skipped, '$BAGNOLD_BIN bench --scene $name --threads 1 --json' failed or printed no particle_steps_per_s:"
          tail -n 3 "$out.err" "$out" 2>/dev/null | sed 's/^/    /'
        fi
      fi
    fi
    printf '{"scene": "%s", "run": %d, "lammps": %s, "bagnold": %s}\n' \
      "$name" "$run" "$lam" "$bag" >>"$RESULTS"
  done
done

echo
echo "CPU: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1); $LAMMPS_VERSION; medians of $RUNS runs"
python3 "$HERE/peerlib.py" table "$RESULTS"
echo
echo "results: $RESULTS"
