#!/usr/bin/env python3
"""Rough (two-layer) platforms from a sheared state: every flowing sphere whose centre lies
within `--depth` nominal diameters of a platform's centre plane joins that platform.

    python3 refreeze.py STATE.data OUT.data --V 1.1 [--depth 1.0] [--d 0.04]

Reads and writes LAMMPS `atom_style sphere` data files as `write_data` writes them (types
1 flow, 2 bottom platform, 3 top platform).  The new bottom spheres get the bottom
platform's velocity (-V, 0, 0), the new top spheres the lid's mean velocity (0, 0, w);
both lose their spin.  Standard library only.
"""
import argparse


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("state")
    ap.add_argument("out")
    ap.add_argument("--V", type=float, required=True)
    ap.add_argument("--depth", type=float, default=1.0)
    ap.add_argument("--d", type=float, default=0.04)
    a = ap.parse_args()
    lines = open(a.state).read().split("\n")
    # locate the sections
    idx = {}
    for i, l in enumerate(lines):
        s = l.strip()
        if s.startswith("Atoms") or s.startswith("Velocities"):
            idx[s.split()[0]] = i
    atoms, vels = {}, {}

    def rows(start):
        i = start + 2
        while i < len(lines) and lines[i].strip():
            yield i
            i += 1

    for i in rows(idx["Atoms"]):
        f = lines[i].split()
        atoms[int(f[0])] = (i, f)
    for i in rows(idx["Velocities"]):
        f = lines[i].split()
        vels[int(f[0])] = (i, f)
    z_bot = [float(f[6]) for _, f in atoms.values() if f[1] == "2"]
    z_top = [float(f[6]) for _, f in atoms.values() if f[1] == "3"]
    zb, zt = sum(z_bot) / len(z_bot), sum(z_top) / len(z_top)
    w_top = [float(vels[k][1][3]) for k, (_, f) in atoms.items() if f[1] == "3"]
    w = sum(w_top) / len(w_top)
    moved = {"2": 0, "3": 0}
    for k, (i, f) in atoms.items():
        if f[1] != "1":
            continue
        z = float(f[6])
        new = "2" if z < zb + a.depth * a.d else ("3" if z > zt - a.depth * a.d else None)
        if new is None:
            continue
        f[1] = new
        lines[i] = " ".join(f)
        j, v = vels[k]
        v[1:7] = ([repr(-a.V), "0", "0"] if new == "2" else ["0", "0", repr(w)]) + ["0", "0", "0"]
        lines[j] = " ".join(v)
        moved[new] += 1
    open(a.out, "w").write("\n".join(lines))
    print(f"refreeze: {moved['2']} flowing spheres joined the bottom platform, {moved['3']} the top "
          f"(depth {a.depth} d from the centre planes z = {zb:.5f}, {zt:.5f} m)")


if __name__ == "__main__":
    main()
