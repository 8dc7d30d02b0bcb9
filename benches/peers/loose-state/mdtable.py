#!/usr/bin/env python3
"""Markdown table: LAMMPS block files beside bagnold's."""
import sys
def read(p):
    out = {}
    for l in open(p):
        t = l.split()
        if t and t[0].replace('.', '').isdigit(): out[float(t[0])] = [float(x) for x in t]
    return out
lam = [read(p) for p in sys.argv[2:]]; bag = read(sys.argv[1])
hdr = "| strain | bagnold e | bagnold γ̇ (1/s) | bagnold γ̇d (m/s) | bagnold gap/d | bagnold lid (Pa) |"
for k in range(len(lam)):
    hdr += " L%d e | L%d γ̇ | L%d γ̇d | L%d gap/d | L%d lid (Pa) | L%d e_cell |" % ((k + 1,) * 6)
print(hdr); print("|" + "---|" * (hdr.count("|") - 1))
for s in sorted(bag):
    b = bag[s]; row = "| %d–%d | %.3f | %.1f | %.2f | %.2f | %.0f |" % (b[0], b[1], b[2], b[3], b[4], b[5], b[6])
    for L in lam:
        if s in L:
            x = L[s]; row += " %.3f | %.1f | %.2f | %.2f | %.0f | %.3f |" % (x[2], x[3], x[4], x[5], x[6], x[8])
        else: row += " – | – | – | – | – | – |"
    print(row)
