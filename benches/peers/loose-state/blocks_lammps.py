#!/usr/bin/env python3
"""25-strain block means of a LAMMPS ts_TAG.txt (fix ave/time output every nout
steps, each an average of instantaneous samples) with the strain from
strain_TAG.txt (interpolated in step)."""
import sys, math
tag = sys.argv[1]; bw = float(sys.argv[2]) if len(sys.argv) > 2 else 25.0
smax = float(sys.argv[3]) if len(sys.argv) > 3 else 400.0
d = 0.04
cols = "step gapd lid sig_bot tau_bot e_cell e_sph g_sph Rsd n_sph g_slab".split()
ts = [dict(zip(cols, map(float, l.split()))) for l in open("ts_%s.txt" % tag) if not l.startswith("#")]
st = [(0.0, 0.0)] + [(float(l.split()[1]), float(l.split()[3])) for l in open("strain_%s.txt" % tag)]
def strain_at(step):
    for (s0, e0), (s1, e1) in zip(st, st[1:]):
        if s0 <= step <= s1:
            return e0 + (e1 - e0) * (step - s0) / (s1 - s0)
    return float('nan')
for r in ts:
    r['strain'] = strain_at(r['step'])
ts = [r for r in ts if r['strain'] == r['strain']]
print("# ts_%s.txt  block width %g strain; e, gdot in bagnold's measurement sphere" % (tag, bw))
print("%8s %8s %8s %8s %8s %8s %9s %9s %8s %8s" % ("s_lo", "s_hi", "e_sph", "gdot", "gdot_d", "gap/d", "lid_Pa", "sigbot_Pa", "e_cell", "g_slab"))
def m(rows, k): return sum(r[k] for r in rows) / len(rows)
for b in range(int(smax / bw)):
    rows = [r for r in ts if b * bw <= r['strain'] < (b + 1) * bw]
    if not rows: continue
    print("%8.0f %8.0f %8.4f %8.2f %8.3f %8.3f %9.0f %9.0f %8.4f %8.2f" % (b * bw, (b + 1) * bw, m(rows, 'e_sph'), m(rows, 'g_sph'),
          m(rows, 'g_sph') * d, m(rows, 'gapd'), m(rows, 'lid'), m(rows, 'sig_bot'), m(rows, 'e_cell'), m(rows, 'g_slab')))
def steady(lo, hi, nbk=6):
    w = (hi - lo) / nbk; out = {}
    for k in ('e_sph', 'g_sph', 'lid', 'sig_bot', 'gapd', 'e_cell', 'g_slab', 'tau_bot'):
        bm = []
        for j in range(nbk):
            rows = [r for r in ts if lo + j * w <= r['strain'] < lo + (j + 1) * w]
            bm.append(m(rows, k))
        mu = sum(bm) / nbk; se = math.sqrt(sum((x - mu) ** 2 for x in bm) / (nbk - 1) / nbk)
        out[k] = (mu, se)
    return out
lo, hi = 250, 400
if ts[-1]['strain'] >= hi - 1:
    o = steady(lo, hi)
    print("STEADY %g-%g (6 blocks of 25 strain): e %.4f +- %.4f  gdot %.2f +- %.2f  gdot_d %.3f +- %.3f  lid %.0f +- %.0f  sig_bot %.0f +- %.0f  gap/d %.3f +- %.3f  e_cell %.4f +- %.4f  g_slab %.2f +- %.2f  mu_bot %.3f"
          % (lo, hi, *o['e_sph'], *o['g_sph'], o['g_sph'][0] * d, o['g_sph'][1] * d, *o['lid'], *o['sig_bot'], *o['gapd'], *o['e_cell'], *o['g_slab'], o['tau_bot'][0] / o['sig_bot'][0]))
