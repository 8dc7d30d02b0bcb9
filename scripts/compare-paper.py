#!/usr/bin/env python3
"""Compare two `bagnold paper` results.json files: every value with an error, before and after,
and the difference over the two errors in quadrature (a Markdown table on stdout, the largest
moves on stderr).

    python3 scripts/compare-paper.py OLD/results.json NEW/results.json
"""
import json, sys, math
old = {p['id']: p for p in json.load(open(sys.argv[1]))['points']}
new = {p['id']: p for p in json.load(open(sys.argv[2]))['points']}
keys = [('void_ratio', 'void_ratio_stderr'), ('shear_rate_per_s', 'shear_rate_per_s_stderr'),
        ('sigma_n_pa', 'sigma_n_pa_stderr'), ('tau_pa', 'tau_pa_stderr')]
print('| point | quantity | before | after | Δ / SE |')
print('|---|---|---|---|---|')
worst = []
for pid in old:
    if pid not in new: print('missing', pid); continue
    a, b = old[pid]['summary'], new[pid]['summary']
    for k, ks in keys:
        if k not in a or k not in b: continue
        sa, sb = a.get(ks, float('nan')), b.get(ks, float('nan'))
        se = math.sqrt(sa**2 + sb**2) if ks in a and ks in b else float('nan')
        z = (b[k] - a[k]) / se if se and se == se else float('nan')
        worst.append((abs(z) if z == z else 0, pid, k))
        print(f'| {pid} | {k} | {a[k]:.4g} ± {sa:.2g} | {b[k]:.4g} ± {sb:.2g} | {z:+.1f} |')
worst.sort(reverse=True)
print('largest |Δ|/SE:', worst[:6], file=sys.stderr)
