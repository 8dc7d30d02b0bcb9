#!/usr/bin/env bash
# Install Debian's LAMMPS (binary `lmp`) if it is missing, and check that it
# has what the peer benchmark uses: pair_style granular, fix aveforce,
# fix move, fix setforce.  Idempotent: does nothing when all is there.
#
#   bash benches/peers/install-lammps.sh        # prints the LAMMPS version
set -euo pipefail

have_lammps() {
  command -v lmp >/dev/null 2>&1 || return 1
  local help
  help=$(lmp -h 2>/dev/null) || return 1
  # style tables list names separated by blanks
  grep -qw granular <<<"$help" && grep -qw aveforce <<<"$help" \
    && grep -qw move <<<"$help" && grep -qw setforce <<<"$help"
}

if ! have_lammps; then
  echo "install-lammps: installing Debian package 'lammps'" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq lammps >/dev/null
  if ! have_lammps; then
    echo "install-lammps: 'lmp' is installed but lacks pair_style granular or a needed fix" >&2
    exit 1
  fi
fi

# e.g. "LAMMPS 29 Sep 2021 - Update 2 (Debian 20220106.git7586adbb6a+ds1-2+b2)"
ver=$(lmp -h 2>/dev/null | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -1)
deb=$(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo "?")
echo "LAMMPS ${ver} (Debian ${deb})"
