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
#   WAIT_IDLE=S        before each run wait up to S seconds for the other core(s)
#                      to go idle (default 0: don't wait)
#   START=bagnold      where LAMMPS's particles come from (default bagnold):
#                        bagnold  `bagnold export SCENE --lammps-data`: the steady state
#                                 bagnold's bench prepares, so both engines time the same
#                                 particles (polydisperse platforms; tiled-100k exported
#                                 tiled); needs the bagnold binary
#                        lammps   LAMMPS's own state: make_packing.py (monodisperse
#                                 platforms) sheared to steady state by in.prep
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
NCPU=$(getconf _NPROCESSORS_ONLN)
export OMP_NUM_THREADS=1

START=${START:-bagnold}

case "$RUNS" in ''|*[!0-9]*) echo "RUNS must be a number" >&2; exit 2;; esac
case "$START" in bagnold|lammps) ;; *) echo "START must be bagnold or lammps, not '$START'" >&2; exit 2;; esac
if [ "$START" = bagnold ] && [ "${BAGNOLD_BUILD:-0}" != 1 ] && [ ! -x "$BAGNOLD_BIN" ]; then
  echo "START=bagnold needs the bagnold binary, and there is none at $BAGNOLD_BIN" >&2
  echo "(cargo build --release, BAGNOLD_BUILD=1, or START=lammps for LAMMPS's own packing)" >&2
  exit 2
fi

mkdir -p "$WORK"
bash "$HERE/install-lammps.sh" >"$WORK/lammps-version.txt" 2>&1 || { cat "$WORK/lammps-version.txt" >&2; exit 1; }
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

# Both engines share the machine with whatever else runs on it.  cpu_jiffies
# prints "busy total" from /proc/stat; other_cpu turns two samples around a
# single-threaded run into the cores used by everything else (0 = quiet).
cpu_jiffies() {
  awk '/^cpu / { t = 0; for (i = 2; i <= NF; i++) t += $i; print t - $5 - $6, t }' /proc/stat
}
other_cpu() {  # $1 $2 = busy total before, $3 $4 = after
  awk -v b0="$1" -v t0="$2" -v b1="$3" -v t1="$4" -v n="$NCPU" \
    'BEGIN { d = t1 - t0; if (d <= 0) { print 0; exit } x = n * (b1 - b0) / d - 1; printf "%.2f", (x < 0 ? 0 : x) }'
}
wait_idle() {
  local limit=${WAIT_IDLE:-0} waited=0 a b o
  while [ "$waited" -lt "$limit" ]; do
    a=$(cpu_jiffies); sleep 1; b=$(cpu_jiffies)
    # nothing of ours runs while we wait: everything counts as other
    o=$(awk -v a="$a" -v b="$b" -v n="$NCPU" 'BEGIN { split(a, x, " "); split(b, y, " ");
         d = y[2] - x[2]; print (d > 0 ? n * (y[1] - x[1]) / d : 0) }')
    awk -v o="$o" 'BEGIN { exit !(o < 0.2) }' && return 0
    waited=$((waited + 1))
  done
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
  if ! "$LMP" -nocite -in "$INC/in.prep" -var inc "$INC" -var sigma "$sigma" -var V "$V" \
        -var steps "$prep" -var nthermo $((prep / 10)) \
        -var data_in "$WORK/pack-$key.data" -var data_out "$state.tmp" \
        -log "$WORK/state-$key.log" -screen none >/dev/null 2>&1; then
    echo "LAMMPS preparation failed; see $WORK/state-$key.log" >&2
    grep -m3 ERROR "$WORK/state-$key.log" >&2 || true
    return 1
  fi
  mv "$state.tmp" "$state"
  grep '^PREP_END' "$WORK/state-$key.log" | sed 's/^/  /' >&2
  echo "$state"
}

# export (or reuse) bagnold's prepared steady state of a bench scene as a LAMMPS data
# file: the particles `bagnold bench --scene NAME` times.  Keyed by the binary and the
# scene, since a new binary may prepare other bits.
prepare_bagnold() {
  local name=$1 key state
  key=$(cat "$BAGNOLD_BIN" <(echo "$name") | sha1sum | cut -c1-10)
  state="$WORK/bagnold-$name-$key.data"
  if [ -s "$state" ] && [ "${FRESH:-0}" != 1 ]; then
    echo "$state"; return 0
  fi
  echo "  exporting bagnold's prepared state of $name (not timed) ..." >&2
  if ! "$BAGNOLD_BIN" export "$name" --lammps-data "$state" >&2; then
    echo "bagnold export $name failed" >&2
    return 1
  fi
  echo "$state"
}

cpu_desc() {
  local model fam num isa
  model=$(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1)
  fam=$(lscpu | sed -n 's/^CPU family:[[:space:]]*//p' | head -1)
  num=$(lscpu | sed -n 's/^Model:[[:space:]]*//p' | head -1)
  isa=$(grep -qw avx512f /proc/cpuinfo && echo AVX-512 || (grep -qw avx2 /proc/cpuinfo && echo AVX2 || echo SSE))
  echo "$model (family $fam model $num, $isa), $NCPU cores"
}
CPU_DESC=$(cpu_desc)
echo "CPU: $CPU_DESC"
echo "$LAMMPS_VERSION"
echo "runs per engine: $RUNS, alternating; single thread"
if [ "$START" = bagnold ]; then
  echo "both engines start from bagnold's prepared state (bagnold export SCENE --lammps-data)"
else
  echo "LAMMPS starts from its own prepared state (make_packing.py + in.prep)"
fi

for line in "${selected[@]}"; do
  read -r name n_total nx ny sigma V prep tx ty spin timed check <<<"$line"
  echo
  echo "== $name: $n_total x ${tx}x${ty} particles, sigma=$sigma Pa, V=$V m/s, $timed timed steps"
  if [ "$START" = bagnold ]; then
    # the export holds the whole scene (tiled-100k already tiled) with polydisperse
    # top spheres: no replicate, and the lid's spheres get their mean mass
    state=$(prepare_bagnold "$name")
    tx=1; ty=1; lid=mean
  else
    state=$(prepare "$n_total" "$nx" "$ny" "$sigma" "$V" "$prep")
    python3 "$HERE/peerlib.py" prep "${state%.data}.log" 2>/dev/null | sed 's/^/  /' || true
    lid=keep
  fi
  bag_ok=1
  for run in $(seq 1 "$RUNS"); do
    # --- LAMMPS
    log="$WORK/bench-$name-$stamp-$run.log"
    wait_idle
    j0=$(cpu_jiffies)
    if "$LMP" -nocite -in "$INC/in.bench" -var inc "$INC" -var sigma "$sigma" -var V "$V" \
         -var data_in "$state" -var tile_x "$tx" -var tile_y "$ty" \
         -var spin "$spin" -var timed "$timed" -var check "$check" -var lid "$lid" \
         -log "$log" -screen none >/dev/null 2>&1; then
      other=$(other_cpu $j0 $(cpu_jiffies))
      lam=$(python3 "$HERE/peerlib.py" lammps "$log" "$other")
      python3 -c 'import json,sys; r=json.loads(sys.argv[1]); c=r.get("check",{});
print("  LAMMPS  run %s: %.3f M particle-steps/s  (%d atoms x %d steps in %.2f s; %d rebuilds; sigma_bottom/applied %.2f, e_cell %.2f; other load %.2f cores)"
 % (sys.argv[2], r["particle_steps_per_s"]/1e6, r["atoms"], r["steps"], r["loop_s"], r.get("neighbor_builds",-1),
    c.get("sigma_bottom",0)/max(c.get("sigma_applied",1),1), c.get("e_cell",float("nan")), r["other_cpu"]))' "$lam" "$run"
    else
      echo "  LAMMPS  run $run: FAILED, see $log"; grep -m3 ERROR "$log" || true
      lam=null
    fi
    # --- bagnold
    bag=null
    if [ $bag_ok = 1 ]; then
      out="$WORK/bagnold-$name-$stamp-$run.out"
      wait_idle
      j0=$(cpu_jiffies)
      if [ -x "$BAGNOLD_BIN" ] && \
         "$BAGNOLD_BIN" bench --scene "$name" --threads 1 --json >"$out" 2>"$out.err" && \
         bag=$(python3 "$HERE/peerlib.py" bagnold "$out" "$(other_cpu $j0 $(cpu_jiffies))"); then
        python3 -c 'import json,sys; r=json.loads(sys.argv[1]);
print("  bagnold run %s: %.3f M particle-steps/s  (other load %.2f cores)" % (sys.argv[2], r["particle_steps_per_s"]/1e6, r["other_cpu"]))' "$bag" "$run"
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
echo "CPU: $CPU_DESC; $LAMMPS_VERSION; medians of $RUNS runs; START=$START"
python3 "$HERE/peerlib.py" table "$RESULTS"
echo
echo "results: $RESULTS"
