#!/usr/bin/env bash
# CI: scripts/slurm-sweep.sh against a real Slurm. Starts a one-node Slurm on this machine
# from Debian's packages (slurm-wlm, munge) as /work/shared/recipes/one-node-slurm.md does,
# submits a 4-point sweep of a tiny cell as a job array with `sbatch --wait`, collects it,
# checks every point finished, and stops the daemons whatever happens (trap). Needs root.
# Run it again on the same machine and it does the same: daemons left by a killed run are
# stopped first (by their pid files), the munge key is kept, slurm.conf rewritten.
# About 20 s once the packages are installed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
target=${CARGO_TARGET_DIR:-target}
[[ $target == /* ]] || target=$root/$target
bagnold=${BAGNOLD:-$target/release/bagnold}
say() { echo "ci-slurm: $*"; }
fail() { echo "ci-slurm: $*" >&2; exit 1; }

[[ $(id -u) == 0 ]] || fail "needs root (it installs packages and starts munged, slurmctld, slurmd)"
# Always build: a binary left from another checkout may lack `sweep` (a no-op when fresh).
[[ -n ${BAGNOLD:-} ]] || cargo build --release
[[ -x $bagnold ]] || fail "no bagnold binary at $bagnold"

if ! command -v sbatch >/dev/null || [[ ! -x /usr/sbin/slurmctld || ! -x /usr/sbin/munged ]]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurm-wlm munge || { apt-get update -q && apt-get install -y -q slurm-wlm munge; }
fi

conf=/etc/slurm/slurm.conf
marker="# written by bagnold scripts/ci-slurm.sh"
pidfiles=(/run/slurmd.pid /run/slurmctld.pid /run/munge/munged.pid)

# Stop the daemons by their pid files, slurmd first; wait until each has gone.
stop_daemons() {
    local f pid i
    for f in "${pidfiles[@]}"; do
        [[ -s $f ]] || continue
        pid=$(cat "$f")
        if kill -0 "$pid" 2>/dev/null; then
            kill "$pid" 2>/dev/null || true
            for i in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
        fi
        rm -f "$f"
    done
}
work=$(mktemp -d /tmp/bagnold-ci-slurm.XXXXXX)
# A task still running (sbatch timed out) is cancelled before its daemons stop.
cleanup() {
    if [[ -s /run/slurmctld.pid ]] && squeue -h -n bagnold-ci-slurm 2>/dev/null | grep -q .; then
        scancel --name=bagnold-ci-slurm 2>/dev/null || true
        sleep 2
    fi
    stop_daemons
    rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
stop_daemons

# 1. Directories and the munge key.
mkdir -p /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /etc/slurm
[[ -f /etc/munge/munge.key ]] || mungekey --create
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge

# 2. slurm.conf for this one node (never over a slurm.conf someone else wrote).
if [[ -f $conf ]] && ! grep -qxF "$marker" "$conf"; then
    fail "$conf exists and was not written by this script; not replacing it"
fi
host=$(hostname -s)
mem=$(free -m | awk '/^Mem:/ { print int($2 * 0.9) }')
cat > "$conf" <<CONF
$marker
ClusterName=bagnold-ci
SlurmctldHost=$host
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/spool/slurmd
StateSaveLocation=/var/spool/slurmctld
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmUser=root
ReturnToService=2
NodeName=$host CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

# 3. Start munged, slurmctld, slurmd; wait for the node to be idle.
su -s /bin/sh munge -c /usr/sbin/munged
munge -n | unmunge | grep -q 'STATUS: *Success' || fail "munge -n | unmunge does not say Success"
/usr/sbin/slurmctld
/usr/sbin/slurmd
for i in $(seq 60); do
    state=$(sinfo -h -N -o %T 2>/dev/null | head -1 || true)
    [[ $state == idle ]] && break
    sleep 0.5
done
[[ $state == idle ]] || { tail -20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true; fail "node not idle after 30 s (sinfo: ${state:-nothing})"; }
say "one-node Slurm up on $host ($(nproc) CPUs, $mem MiB)"

# 4. A 4-point sweep of a tiny cell, as an array, waited for.
cp "$root/tests/data/tiny-sweep.toml" "$work/sweep.toml"
cd "$work"
# A killed earlier run may have left its array in slurmctld's saved state: cancel it.
scancel --name=bagnold-ci-slurm 2>/dev/null || true
BAGNOLD=$bagnold timeout 120 "$root/scripts/slurm-sweep.sh" sweep.toml out --wait \
    --job-name=bagnold-ci-slurm \
    || { cat out/slurm-*.out >&2 || true; fail "sbatch --wait failed"; }
n=$(ls out/slurm-*_*.out | wc -l)
[[ $n == 4 ]] || fail "$n task logs, not 4: the array did not run every point"

# 5. Collect: every point finished.
"$bagnold" collect out || fail "collect: not every point finished"
rows=$(tail -n +2 out/sweep.csv | wc -l)
[[ $rows == 4 ]] || fail "sweep.csv has $rows rows, not 4"
say "4 of 4 points run by Slurm array tasks and collected: sweep.csv has 4 rows"
