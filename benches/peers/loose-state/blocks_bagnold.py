#!/usr/bin/env python3
"""25-strain block means of bagnold's timeseries.csv (sphere values), gap from
h = V dt / d(strain)."""
import csv, sys, math
path, V, d = sys.argv[1], float(sys.argv[2]), 0.04
bw = float(sys.argv[3]) if len(sys.argv) > 3 else 25.0
smax = float(sys.argv[4]) if len(sys.argv) > 4 else 400.0
rows = list(csv.DictReader(open(path)))
t = [float(r['time_s']) for r in rows]; s = [float(r['strain']) for r in rows]
e = [float(r['void_ratio']) for r in rows]; g = [float(r['shear_rate_per_s']) for r in rows]
lid = [float(r['lid_stress_pa']) for r in rows]
h = [float('nan')] + [V*(t[i]-t[i-1])/(s[i]-s[i-1])/d for i in range(1, len(t))]
print("# %s  block width %g strain" % (path, bw))
print("%8s %8s %8s %8s %8s %8s %9s" % ("s_lo", "s_hi", "e", "gdot", "gdot_d", "gap/d", "lid_Pa"))
nb = int(smax/bw)
for b in range(nb):
    lo, hi = b*bw, (b+1)*bw
    idx = [i for i in range(1, len(s)) if lo <= s[i] < hi]
    if not idx: continue
    m = lambda a: sum(a[i] for i in idx)/len(idx)
    # gap: strain-weighted harmonic = total time-weighted mean
    gap = V*(t[idx[-1]]-t[idx[0]-1])/(s[idx[-1]]-s[idx[0]-1])/d
    print("%8.0f %8.0f %8.4f %8.2f %8.3f %8.3f %9.0f" % (lo, hi, m(e), m(g), m(g)*d, gap, m(lid)))
# steady 250-400: block means of 10 blocks of 15 strain
def steady(lo, hi, nbk=6):
    w = (hi-lo)/nbk; out = {}
    for name, a in (("e", e), ("gdot", g), ("lid", lid)):
        bm = []
        for k in range(nbk):
            idx = [i for i in range(len(s)) if lo+k*w <= s[i] < lo+(k+1)*w]
            bm.append(sum(a[i] for i in idx)/len(idx))
        mu = sum(bm)/nbk; se = math.sqrt(sum((x-mu)**2 for x in bm)/(nbk-1)/nbk)
        out[name] = (mu, se)
    idx = [i for i in range(1, len(s)) if lo <= s[i] < hi]
    gap = V*(t[idx[-1]]-t[idx[0]-1])/(s[idx[-1]]-s[idx[0]-1])/d
    return out, gap
for lo, hi in ((250, 400),):
    o, gap = steady(lo, hi)
    print("STEADY %g-%g: e %.4f +- %.4f  gdot %.2f +- %.2f  gdot_d %.3f +- %.3f  lid %.0f +- %.0f  gap/d %.3f  (6 blocks of %g strain)"
          % (lo, hi, o['e'][0], o['e'][1], o['gdot'][0], o['gdot'][1], o['gdot'][0]*d, o['gdot'][1]*d, o['lid'][0], o['lid'][1], gap, (hi-lo)/6))
