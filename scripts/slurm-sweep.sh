#!/usr/bin/env bash
# A bagnold sweep as a Slurm job array: array task K runs point K of the profile's [sweep]
# (`bagnold sweep PROFILE --point K --out DIR`), each on one core; `bagnold collect DIR`
# then merges the finished points (DIR must be on a filesystem every node sees).
#
# Submit, the array sized from `bagnold sweep PROFILE --count` (any further arguments go to
# sbatch, e.g. --wait, --partition=..., --array=0-99%10 to run at most 10 at once):
#
#   scripts/slurm-sweep.sh PROFILE DIR [sbatch options...]
#
# or by hand, with the same script:
#
#   sbatch --array=0-$(( $(bagnold sweep PROFILE --count) - 1 )) scripts/slurm-sweep.sh PROFILE DIR
#
# BAGNOLD names the binary (default: `bagnold` on the PATH). A task's log is
# DIR/slurm-<job>_<task>.out when submitted through this script. A point already finished
# in DIR is not run again, so resubmitting the whole array after a crash only runs the rest.
# Slurm refuses arrays past its MaxArraySize (1001 by default): submit larger sweeps in
# slices (--array=0-999, then --array=1000-1999, ...).
#
#SBATCH --job-name=bagnold-sweep
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

usage="usage: $0 PROFILE DIR [sbatch options...]"
profile=${1:?$usage}
dir=${2:?$usage}
bagnold=${BAGNOLD:-bagnold}

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
    # Not inside an array task: submit this script as the array.
    shift 2
    n=$("$bagnold" sweep "$profile" --count)
    bin=$(command -v "$bagnold") || { echo "$0: no $bagnold on the PATH (set BAGNOLD)" >&2; exit 2; }
    mkdir -p "$dir"
    exec sbatch --array="0-$((n - 1))" --output="$dir/slurm-%A_%a.out" \
        --export="ALL,BAGNOLD=$(realpath "$bin")" "$@" "$0" "$profile" "$dir"
fi

exec "$bagnold" sweep "$profile" --point "$SLURM_ARRAY_TASK_ID" --out "$dir"
