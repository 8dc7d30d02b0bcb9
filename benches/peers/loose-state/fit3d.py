#!/usr/bin/env python3
"""bagnold's measurement from LAMMPS dump frames (standard library only):
sphere centred mid-cell, radius min(gap/2 - rmax, Lx/2 - rmax); e from exact
lens volumes; shear rate |dvx/dz| from the weighted least-squares fit of the
full gradient v = v0 + G (x - c), weights min(1, V_in/V_p) (measure/mod.rs)."""
import sys, math
tag = sys.argv[1]; d = 0.04; rmax = 0.5 * 1.13 * d
st = [(0.0, 0.0)] + [(float(l.split()[1]), float(l.split()[3])) for l in open("strain_%s.txt" % tag)]
def strain_at(step):
    for (s0, e0), (s1, e1) in zip(st, st[1:]):
        if s0 <= step <= s1: return e0 + (e1 - e0) * (step - s0) / (s1 - s0)
    return float('nan')
def solve(A, b):
    n = len(b); M = [A[i][:] + [b[i]] for i in range(n)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(M[r][i])); M[i], M[p] = M[p], M[i]
        for r in range(n):
            if r != i:
                f = M[r][i] / M[i][i]
                M[r] = [M[r][c] - f * M[i][c] for c in range(n + 1)]
    return [M[i][n] / M[i][i] for i in range(n)]
def frames(path):
    with open(path) as f:
        while True:
            l = f.readline()
            if not l: return
            step = int(f.readline()); f.readline(); n = int(f.readline()); f.readline()
            box = [list(map(float, f.readline().split())) for _ in range(3)]
            f.readline()
            yield step, box, [list(map(float, f.readline().split())) for _ in range(n)]
out = []
for step, box, a in frames("dump_%s.lammpstrj" % tag):
    lx, ly = box[0][1] - box[0][0], box[1][1] - box[1][0]
    zb = [q[5] for q in a if q[1] == 2]; zt = [q[5] for q in a if q[1] == 3]
    zb, zt = sum(zb) / len(zb), sum(zt) / len(zt); gap = zt - zb
    R = min(0.5 * gap - rmax, 0.5 * lx - rmax); c = (0.5 * lx, 0.5 * ly, 0.5 * (zb + zt))
    vsol = 0.0; A = [[0.0] * 4 for _ in range(4)]; B = [0.0] * 4
    for q in a:
        rad = q[2]; rx = q[3] - c[0]; ry = q[4] - c[1]; rz = q[5] - c[2]
        rx -= lx * round(rx / lx); ry -= ly * round(ry / ly)
        dist = math.sqrt(rx * rx + ry * ry + rz * rz); vp = 4 / 3 * math.pi * rad ** 3
        if dist >= R + rad: continue
        vin = vp if dist <= R - rad else math.pi * (rad + R - dist) ** 2 * (dist ** 2 + 2 * dist * (rad + R) - 3 * (rad - R) ** 2) / (12 * dist)
        vsol += vin; w = min(1.0, vin / vp); X = (1.0, rx, ry, rz)
        for i in range(4):
            B[i] += w * X[i] * q[6]
            for j in range(4): A[i][j] += w * X[i] * X[j]
    e = (4 / 3 * math.pi * R ** 3 - vsol) / vsol
    g = abs(solve(A, B)[3])
    out.append((step, strain_at(step), gap / d, e, g))
with open("fit3d_%s.txt" % tag, "w") as f:
    f.write("# step strain gap/d e_sphere gdot_3dfit(|dvx/dz|)\n")
    for r in out: f.write("%d %.4f %.4f %.5f %.3f\n" % r)
def mean(x): return sum(x) / len(x)
for lo in range(0, 400, 25):
    s = [r for r in out if lo <= r[1] < lo + 25]
    if s: print("%4d-%4d  n %3d  e %.4f  gdot %.2f  gdot_d %.3f" % (lo, lo + 25, len(s), mean([r[3] for r in s]), mean([r[4] for r in s]), 0.04 * mean([r[4] for r in s])))
s = [r for r in out if 250 <= r[1] < 400]
if len(s) > 12 and out[-1][1] > 399:
    nb = 6; k = len(s) // nb; res = []
    for col in (3, 4):
        bm = [mean([r[col] for r in s[j * k:(j + 1) * k]]) for j in range(nb)]
        mu = mean(bm); se = math.sqrt(sum((x - mu) ** 2 for x in bm) / (nb - 1) / nb); res += [mu, se]
    print("STEADY 250-400 (3D fit, %d frames, 6 blocks): e %.4f +- %.4f  gdot %.2f +- %.2f  gdot_d %.3f +- %.3f" % (len(s), res[0], res[1], res[2], res[3], 0.04 * res[2], 0.04 * res[3]))
