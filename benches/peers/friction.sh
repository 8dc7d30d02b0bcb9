#!/usr/bin/env bash
# The friction-dominated end (I ~ 0.1) of the plane-shear cell: bagnold against LAMMPS
# (Debian) on the identical scene, with each tangential variant LAMMPS's pair_style
# granular offers, and with rough (two-layer) against single-layer platforms
# (issue 13, part 3, "The friction-dominated end too").  Not part of CI.
#
#   bash benches/peers/friction.sh                 # both stresses, every case
#   STRESSES="25000:5.5" bash benches/peers/friction.sh
#
# Options (environment):
#   STRESSES="S:V ..."   sigma_n (Pa) and platform speed V (m/s) pairs (default "25000:5.5 1000:1.1",
#                        chosen so that I = gdot d / sqrt(sigma/rho) ~ 0.1)
#   STRAIN=10            strain of the runs from the exported fresh packing (bagnold, LAMMPS base)
#   WINDOW_FROM=3        their averaging window starts here (the runs are steady from ~3)
#   VSTRAIN=6            strain of each variant, started from the LAMMPS base's final state
#   VWINDOW_FROM=1.5     the variants' window starts here (strain since their start)
#   BLOCKS=5             batch means: this many equal-strain blocks per window
#   NVARIANTS=6          run only the first N variants of the list below (per stress)
#   BAGNOLD_BIN=path     default <repo>/target/release/bagnold;  LMP=cmd (default lmp)
#   FRESH=1              redo runs whose results are already in work/friction/
#
# For each stress: `bagnold export` writes the fresh packing of profiles/table2-e.toml (with
# sigma and V set) as a LAMMPS data file; bagnold runs it for STRAIN; LAMMPS runs the same
# particles with bagnold's dt for the same number of steps (the base case: mindlin/force,
# bagnold's tangential damping while sticking); each variant then runs from the base's
# final state.  friction/analyse.py turns the time series into batch means and writes the
# table (stdout) and a CSV (work/friction/friction.csv; docs/peers/friction.csv is a copy).
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
INC="$HERE/friction"
WORK="$HERE/work/friction"
LMP=${LMP:-lmp}
BAGNOLD_BIN=${BAGNOLD_BIN:-$ROOT/target/release/bagnold}
STRESSES=${STRESSES:-"25000:5.5 1000:1.1"}
STRAIN=${STRAIN:-10}
WINDOW_FROM=${WINDOW_FROM:-3}
VSTRAIN=${VSTRAIN:-6}
VWINDOW_FROM=${VWINDOW_FROM:-1.5}
BLOCKS=${BLOCKS:-5}
NVARIANTS=${NVARIANTS:-6}
export OMP_NUM_THREADS=1
# bagnold's tangential dashpot over its normal one: sqrt(8 G* / (2 E*)) = sqrt(2(1-nu)/(2-nu))
XT_BAGNOLD=0.8917
# name  tangential-model  x_gamma_t  platforms  V-factor
# (mindlin-force-damped repeats the base from its final state: the restart's own spread;
# the rough platforms slip less, so at the same V they shear faster: the last case runs
# them at 0.7 V, which brings I back to the single layer's)
VARIANTS=(
  "mindlin-damped         mindlin       $XT_BAGNOLD single 1"
  "mindlin-force-undamped mindlin/force 0.0         single 1"
  "mindlin-force-damped-rough mindlin/force $XT_BAGNOLD rough 1"
  "mindlin-force-damped   mindlin/force $XT_BAGNOLD single 1"
  "mindlin-force-damped-rough-slow mindlin/force $XT_BAGNOLD rough 0.7"
  "mindlin-undamped       mindlin       0.0         single 1"
)

mkdir -p "$WORK"
bash "$HERE/install-lammps.sh" >"$WORK/lammps-version.txt" 2>&1 || { cat "$WORK/lammps-version.txt" >&2; exit 1; }
[ -x "$BAGNOLD_BIN" ] || { echo "no bagnold binary at $BAGNOLD_BIN (cargo build --release)" >&2; exit 1; }
echo "$(tail -1 "$WORK/lammps-version.txt"); $("$BAGNOLD_BIN" --version); load: $(cut -d' ' -f1-3 /proc/loadavg)"

lmp_run() {  # tag data_in sigma V dt steps tang xt nsamp nout
  local tag=$1
  if [ -s "$WORK/final_$tag.data" ] && [ "${FRESH:-0}" != 1 ]; then echo "  LAMMPS $tag: cached"; return 0; fi
  echo "  LAMMPS $tag: $6 steps ($(date -u +%H:%M:%S))"
  (cd "$WORK" && nice -n 10 "$LMP" -nocite -in "$INC/in.friction" -var data_in "$2" -var sigma "$3" \
     -var V "$4" -var dt "$5" -var steps "$6" -var tang "$7" -var xt "$8" -var nsamp "$9" \
     -var nout "${10}" -var tag "$tag" -var data_out "final_$tag.data.tmp" \
     -log "log_$tag.txt" -screen none) || { echo "LAMMPS $tag failed: $WORK/log_$tag.txt" >&2; grep -m3 ERROR "$WORK/log_$tag.txt" >&2; return 1; }
  mv "$WORK/final_$tag.data.tmp" "$WORK/final_$tag.data"
}

for sv in $STRESSES; do
  sigma=${sv%%:*}; V=${sv##*:}
  echo "== sigma_n = $sigma Pa, V = $V m/s"
  fresh="$WORK/fresh-$sigma.data"
  sets=(--set drive.sigma_n_pa="$sigma" --set drive.shear_velocity_m_per_s="$V")
  "$BAGNOLD_BIN" export "$ROOT/profiles/table2-e.toml" --lammps-data "$fresh" "${sets[@]}" >/dev/null
  out="$WORK/bagnold-$sigma"
  if [ ! -s "$out/summary.json" ] || [ "${FRESH:-0}" = 1 ]; then
    echo "  bagnold: $STRAIN strain ($(date -u +%H:%M:%S))"
    # tolerances of 1e-9 keep the run going to max_strain; exit 4 (not converged) is expected
    nice -n 10 "$BAGNOLD_BIN" run "$ROOT/profiles/table2-e.toml" --out "$out" --threads 1 -q "${sets[@]}" \
      --set measure.min_strain="$WINDOW_FROM" --set measure.max_strain="$STRAIN" \
      --set measure.sample_every_strain=0.05 --set measure.tol_void_ratio_rel=1e-9 \
      --set measure.tol_shear_rate_rel=1e-9 || [ $? = 4 ]
  else
    echo "  bagnold: cached"
  fi
  # bagnold's dt, and its steps per strain for the LAMMPS step counts
  read -r dt steps vsteps nsamp < <(python3 -c 'import json,sys; s=json.load(open(sys.argv[1]))
per = s["steps"] / s["strain"]; a, b = float(sys.argv[2]), float(sys.argv[3])
print(repr(s["dt_s"]), round(per * a), round(per * b), max(10, round(per / 25)))' "$out/summary.json" "$STRAIN" "$VSTRAIN")
  # about 25 samples per strain, averaged 5 to an output row
  nout=$(( nsamp * 5 ))
  base="s$sigma-base"
  lmp_run "$base" "$fresh" "$sigma" "$V" "$dt" "$steps" mindlin/force "$XT_BAGNOLD" "$nsamp" "$nout"
  for line in "${VARIANTS[@]:0:$NVARIANTS}"; do
    read -r name tang xt plat vf <<<"$line"
    # a slower platform keeps bagnold's dt (finer than its rule needs) and runs the same strain
    read -r vrun vst < <(python3 -c 'import sys; V, f, n = map(float, sys.argv[1:]); print(repr(V * f), round(n / f))' "$V" "$vf" "$vsteps")
    start="$WORK/final_$base.data"
    if [ "$plat" = rough ]; then
      python3 "$INC/refreeze.py" "$start" "$WORK/rough-$sigma-$vf.data" --V "$vrun" | sed 's/^/  /'
      start="$WORK/rough-$sigma-$vf.data"
    fi
    lmp_run "s$sigma-$name" "$start" "$sigma" "$vrun" "$dt" "$vst" "$tang" "$xt" "$nsamp" "$nout"
  done
done

python3 "$INC/analyse.py" --work "$WORK" --stresses "$STRESSES" --window-from "$WINDOW_FROM" \
  --vwindow-from "$VWINDOW_FROM" --blocks "$BLOCKS" --csv "$WORK/friction.csv"
echo "csv: $WORK/friction.csv"
