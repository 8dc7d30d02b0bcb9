#!/usr/bin/env python3
"""z-profiles (relative to the mid-plane, in d) of solid fraction (volume of
spheres whose centres are in a 1 d slab / slab volume) and mean vx, averaged
over dump frames with strain in [lo, hi)."""
import sys, math
tag, lo, hi = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]); d = 0.04
st = [(0.0, 0.0)] + [(float(l.split()[1]), float(l.split()[3])) for l in open("strain_%s.txt" % tag)]
def strain_at(step):
    for (s0, e0), (s1, e1) in zip(st, st[1:]):
        if s0 <= step <= s1: return e0 + (e1 - e0) * (step - s0) / (s1 - s0)
    return -1
nb = 16; vol = [0.0] * nb; vx = [0.0] * nb; cnt = [0] * nb; nf = 0
with open("dump_%s.lammpstrj" % tag) as f:
    while True:
        if not f.readline(): break
        step = int(f.readline()); f.readline(); n = int(f.readline()); f.readline()
        box = [list(map(float, f.readline().split())) for _ in range(3)]; f.readline()
        a = [list(map(float, f.readline().split())) for _ in range(n)]
        s = strain_at(step)
        if not (lo <= s < hi): continue
        nf += 1; lx, ly = box[0][1] - box[0][0], box[1][1] - box[1][0]
        zb = sum(q[5] for q in a if q[1] == 2) / 81; zt = sum(q[5] for q in a if q[1] == 3) / 81; zc = 0.5 * (zb + zt)
        for q in a:
            if q[1] != 1: continue
            k = int(math.floor((q[5] - zc) / d)) + nb // 2
            if 0 <= k < nb:
                vol[k] += 4 / 3 * math.pi * q[2] ** 3; vx[k] += q[6]; cnt[k] += 1
print("# %s strain %g-%g, %d frames; gap/2 = %.2f d (last frame)" % (tag, lo, hi, nf, 0.5 * (zt - zb) / d))
print("# z/d(slab centre, from mid-plane)  solid_fraction  void_ratio  <vx> m/s")
for k in range(nb):
    if cnt[k]:
        phi = vol[k] / (nf * lx * ly * d)
        print("%6.1f  %.3f  %.3f  %8.2f" % (k - nb // 2 + 0.5, phi, (1 - phi) / phi, vx[k] / cnt[k]))
