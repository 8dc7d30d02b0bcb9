#!/usr/bin/env python3
"""Initial packing for the plane-shear benchmark cell (seed paper, Figure 1).

Writes a LAMMPS data file (atom_style sphere) and, optionally, an engine-neutral
CSV with the same particles, so another engine can start from the same packing.

The cell (all lengths in units of the nominal diameter d, default d = 0.04 m):
  * Lx = nx d, Ly = ny d, periodic in x and y (default 9 x 9);
  * bottom platform: one layer of nx*ny spheres of diameter d on a square grid
    of pitch d, centres at z = 0 (atom type 2);
  * top platform: the same layer at z = z_top (atom type 3);
  * flowing spheres (atom type 1): n_total - 2 nx ny of them, diameters uniform
    by number in [0.81 d, 1.13 d] (paper, Figure 2), placed at random without
    overlap (random sequential addition) between the platforms, loose enough
    (solid fraction `--phi`) that the addition always succeeds.

Pure Python, standard library only; deterministic for a given --seed.
"""

import argparse
import math
import random
import sys


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n-total", type=int, default=912,
                   help="particles in the cell, platforms included (default 912)")
    p.add_argument("--nx", type=int, default=9, help="cell length in d (default 9)")
    p.add_argument("--ny", type=int, default=9, help="cell width in d (default 9)")
    p.add_argument("--d", type=float, default=0.04, help="nominal diameter, m (default 0.04)")
    p.add_argument("--dmin", type=float, default=0.81, help="smallest diameter / d")
    p.add_argument("--dmax", type=float, default=1.13, help="largest diameter / d")
    p.add_argument("--rho", type=float, default=1095.0, help="density, kg/m^3")
    p.add_argument("--phi", type=float, default=0.30,
                   help="solid fraction of the loose start between the platforms (default 0.30)")
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--bagnold-geometry", action="store_true",
                   help="start like bagnold's ShearCell::new: platform spheres with diameters"
                        " drawn from the same distribution, flowing centres in [2 rmax, z_top - 2 rmax],"
                        " z_top = max(4 rmax + h_free, height_d d)")
    p.add_argument("--height-d", type=float, default=10.0)
    p.add_argument("--out", required=True, help="LAMMPS data file to write")
    p.add_argument("--csv", help="also write group,x,y,z,diameter (m) to this CSV")
    a = p.parse_args(argv)

    d = a.d
    lx, ly = a.nx * d, a.ny * d
    n_plat = a.nx * a.ny
    n_flow = a.n_total - 2 * n_plat
    if n_flow <= 0:
        sys.exit("n-total too small for two platform layers")
    rng = random.Random(a.seed)

    diam = [d * rng.uniform(a.dmin, a.dmax) for _ in range(n_flow)]
    # place the big ones first: random sequential addition succeeds more easily
    diam.sort(reverse=True)
    v_solid = sum(math.pi / 6 * x ** 3 for x in diam)
    # free height for the flowing spheres so that their solid fraction is phi
    h_free = v_solid / (a.phi * lx * ly)
    # centres of flowing spheres must keep clear of the platform spheres:
    # a platform sphere reaches 0.5 d above (below) its layer
    z_lo = 0.5 * d
    z_top = z_lo + h_free + 0.5 * d
    rmax = 0.5 * a.dmax * d
    if a.bagnold_geometry:
        z_top = max(4 * rmax + h_free, a.height_d * d)

    # cell list for the overlap test (periodic in x, y)
    cs = a.dmax * d
    ncx, ncy = max(1, int(lx / cs)), max(1, int(ly / cs))
    ncz = max(1, int(z_top / cs) + 2)
    cells = {}
    placed = []  # (x, y, z, diameter, type)

    def cell_of(x, y, z):
        return (int(x / lx * ncx) % ncx, int(y / ly * ncy) % ncy, int(z / cs))

    def overlaps(x, y, z, dia):
        cx, cy, cz = cell_of(x, y, z)
        for ix in (-1, 0, 1):
            for iy in (-1, 0, 1):
                for iz in (-1, 0, 1):
                    for k in cells.get(((cx + ix) % ncx, (cy + iy) % ncy, cz + iz), ()):
                        px, py, pz, pd, _ = placed[k]
                        dx = x - px
                        dx -= lx * round(dx / lx)
                        dy = y - py
                        dy -= ly * round(dy / ly)
                        dz = z - pz
                        if dx * dx + dy * dy + dz * dz < (0.5 * (dia + pd)) ** 2:
                            return True
        return False

    def add(x, y, z, dia, typ):
        cells.setdefault(cell_of(x, y, z), []).append(len(placed))
        placed.append((x, y, z, dia, typ))

    for typ, zl in ((2, 0.0), (3, z_top)):
        for i in range(a.nx):
            for j in range(a.ny):
                pd = d * rng.uniform(a.dmin, a.dmax) if a.bagnold_geometry else d
                add((i + 0.5) * d, (j + 0.5) * d, zl, pd, typ)

    for dia in diam:
        r = 0.5 * dia
        for _attempt in range(200000):
            x, y = rng.uniform(0, lx), rng.uniform(0, ly)
            if a.bagnold_geometry:
                z = rng.uniform(2 * rmax, z_top - 2 * rmax)
            else:
                z = rng.uniform(z_lo + r, z_top - 0.5 * d - r)
            if not overlaps(x, y, z, dia):
                add(x, y, z, dia, 1)
                break
        else:
            sys.exit("random sequential addition failed; lower --phi")

    zlo_box, zhi_box = -1.0 * d, z_top + 1.0 * d
    with open(a.out, "w") as f:
        f.write("plane-shear cell: %d particles (%d flowing, 2 x %d platform), "
                "Lx=%gd Ly=%gd, seed %d, loose phi %.3f\n\n"
                % (len(placed), n_flow, n_plat, a.nx, a.ny, a.seed, a.phi))
        f.write("%d atoms\n3 atom types\n\n" % len(placed))
        f.write("0 %.10g xlo xhi\n0 %.10g ylo yhi\n%.10g %.10g zlo zhi\n\n"
                % (lx, ly, zlo_box, zhi_box))
        f.write("Atoms # sphere\n\n")
        # order: flowing first, then bottom, then top (ids 1..N)
        order = [q for q in placed if q[4] == 1] + [q for q in placed if q[4] != 1]
        for k, (x, y, z, dia, typ) in enumerate(order, 1):
            f.write("%d %d %.10g %.10g %.10g %.10g %.10g\n" % (k, typ, dia, a.rho, x, y, z))
    if a.csv:
        names = {1: "flow", 2: "bottom", 3: "top"}
        with open(a.csv, "w") as f:
            f.write("group,x,y,z,diameter\n")
            for x, y, z, dia, typ in order:
                f.write("%s,%.10g,%.10g,%.10g,%.10g\n" % (names[typ], x, y, z, dia))
    print("wrote %s: %d particles, gap %.3f d between platform centres, box z %.3f..%.3f m"
          % (a.out, len(placed), z_top / d, zlo_box, zhi_box))


if __name__ == "__main__":
    main()
