#!/usr/bin/env python3
"""Batch means of the friction-end runs of friction.sh: mu, e, gamma_dot, gamma_dot d, I per
engine and case, over an equal-strain split of each run's window.

    python3 analyse.py --work DIR --stresses "25000:5.5 1000:1.1" [--window-from 6]
        [--vwindow-from 3] [--blocks 5] [--csv OUT.csv]

bagnold: DIR/bagnold-SIGMA/timeseries.csv (samples in its measurement sphere).  LAMMPS:
DIR/ts_sSIGMA-CASE.txt from in.friction (the same sphere; rows are averages of samples),
strain accumulated as V dt / h row by row, h the distance between the platforms' innermost
centre planes.  Per block: the means of e, gamma_dot, sigma_zz and sigma_xz (contact +
kinetic), mu = |<sigma_xz>| / <sigma_zz>, I = gamma_dot d / sqrt(<sigma_zz> / rho); the table
gives the mean of the block values and its standard error sd / sqrt(blocks).  LAMMPS also
gives mu at the bottom platform (its contact forces, tau / sigma).  Standard library only.
"""
import argparse
import csv
import json
import math
import os
import re

D, RHO = 0.04, 1095.0
CASES = [  # tag suffix, engine, tangential model, x_gamma_t, platforms, start
    ("bagnold", "bagnold", "Eq. 1b-1c (incremental force; dashpot only while sticking; cap mu Fn_elastic)",
     "0.8917 (sticking only)", "single", "fresh"),
    ("base", "LAMMPS", "mindlin/force", "0.8917", "single", "fresh"),
    ("mindlin-force-damped", "LAMMPS", "mindlin/force", "0.8917", "single", "base"),
    ("mindlin-damped", "LAMMPS", "mindlin", "0.8917", "single", "base"),
    ("mindlin-force-undamped", "LAMMPS", "mindlin/force", "0", "single", "base"),
    ("mindlin-undamped", "LAMMPS", "mindlin", "0", "single", "base"),
    ("mindlin-force-damped-rough", "LAMMPS", "mindlin/force", "0.8917", "rough", "base"),
    ("mindlin-force-damped-rough-slow", "LAMMPS", "mindlin/force", "0.8917", "rough", "base"),
]


def blocks(rows, s0, s1, nb):
    """rows: (strain, dict) -> list of nb lists of dicts, equal strain ranges in [s0, s1]."""
    out = [[] for _ in range(nb)]
    for s, r in rows:
        if s0 <= s <= s1:
            k = min(int((s - s0) / (s1 - s0) * nb), nb - 1)
            out[k].append(r)
    return [b for b in out if b]


def stats(vals):
    n = len(vals)
    m = sum(vals) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((v - m) ** 2 for v in vals) / (n - 1))
    return m, sd / math.sqrt(n)


def summarise(bl, platform):
    per = {"mu": [], "e": [], "gdot": [], "gd": [], "I": [], "sigma": [], "mu_platform": []}
    for b in bl:
        mean = lambda k: sum(r[k] for r in b) / len(b)
        sz, sx, g = mean("szz"), mean("sxz"), mean("gdot")
        per["mu"].append(abs(sx) / sz)
        per["e"].append(mean("e"))
        per["gdot"].append(g)
        per["gd"].append(g * D)
        per["I"].append(g * D / math.sqrt(sz / RHO))
        per["sigma"].append(sz)
        if platform:
            per["mu_platform"].append(abs(mean("tau_bot")) / mean("sig_bot"))
    return {k: stats(v) if v else (float("nan"), float("nan")) for k, v in per.items()}


def bagnold_rows(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.append((float(r["strain"]), {
                "e": float(r["void_ratio"]), "gdot": float(r["shear_rate_per_s"]),
                "szz": float(r["sigma_n_pa"]), "sxz": float(r["tau_pa"])}))
    return rows


def lammps_rows(ts, log):
    m = re.search(r"^PARAM sigma \S+ Pa V (\S+) m/s dt (\S+) s", open(log).read(), re.M)
    V, dt = float(m.group(1)), float(m.group(2))
    rows, strain, step0 = [], 0.0, 0
    for line in open(ts):
        if line.startswith("#"):
            continue
        f = [float(x) for x in line.split()]
        step, gapd = int(f[0]), f[1]
        strain += V * (step - step0) * dt / (gapd * D)
        step0 = step
        rows.append((strain, {
            "sig_bot": f[3], "tau_bot": f[4], "e": f[5], "gdot": f[6], "Rs": f[7],
            "sxz": f[8] + f[10], "szz": f[9] + f[11]}))
    return rows, V


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    ap.add_argument("--stresses", default="25000:5.5 1000:1.1")
    ap.add_argument("--window-from", type=float, default=6.0)
    ap.add_argument("--vwindow-from", type=float, default=3.0)
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--csv")
    a = ap.parse_args()
    out = []
    for sv in a.stresses.split():
        sigma, V = (float(x) for x in sv.split(":"))
        sig = sv.split(":")[0]
        for tag, engine, tang, xt, plat, start in CASES:
            if engine == "bagnold":
                p = os.path.join(a.work, f"bagnold-{sig}", "timeseries.csv")
                if not os.path.exists(p):
                    continue
                rows, vrun = bagnold_rows(p), V
            else:
                ts = os.path.join(a.work, f"ts_s{sig}-{tag}.txt")
                log = os.path.join(a.work, f"log_s{sig}-{tag}.txt")
                if not (os.path.exists(ts) and os.path.exists(log)
                        and os.path.exists(os.path.join(a.work, f"final_s{sig}-{tag}.data"))):
                    continue
                rows, vrun = lammps_rows(ts, log)
            if not rows:
                continue
            s0 = a.window_from if start == "fresh" else a.vwindow_from
            s1 = rows[-1][0]
            bl = blocks(rows, s0, s1, a.blocks)
            st = summarise(bl, engine == "LAMMPS")
            rec = {"sigma_target_pa": sigma, "V_m_per_s": round(vrun, 6), "engine": engine, "case": tag,
                   "tangential": tang, "x_gamma_t": xt, "platforms": plat, "start": start,
                   "window_strain_from": s0, "window_strain_to": round(s1, 3), "blocks": len(bl)}
            for k, (m, se) in st.items():
                rec[k] = m
                rec[k + "_se"] = se
            out.append(rec)
    keys = ["sigma_target_pa", "V_m_per_s", "engine", "case", "tangential", "x_gamma_t", "platforms",
            "start", "window_strain_from", "window_strain_to", "blocks"]
    vals = ["mu", "mu_platform", "e", "gdot", "gd", "I", "sigma"]
    if a.csv:
        with open(a.csv + ".tmp", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(keys + [x for v in vals for x in (v, v + "_se")])
            for r in out:
                w.writerow([r[k] for k in keys] + [f"{r[x]:.6g}" for v in vals for x in (v, v + "_se")])
        os.replace(a.csv + ".tmp", a.csv)
    fmt = lambda r, k, p: "–" if math.isnan(r[k]) else f"{r[k]:.{p}f} ± {r[k + '_se']:.{p}f}"
    print("| σn (Pa) | V (m/s) | engine | tangential | x_γt | platforms | window (strain) | μ (sphere) | μ (platform) | e | γ̇ (1/s) | γ̇d (m/s) | I |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in out:
        print(f"| {r['sigma_target_pa']:.0f} | {r['V_m_per_s']} | {r['engine']} | {r['tangential'] if r['engine'] == 'LAMMPS' else 'Eq. 1b–1c'} "
              f"| {r['x_gamma_t']} | {r['platforms']} | {r['window_strain_from']:g}–{r['window_strain_to']:.1f}"
              f"{' (from fresh)' if r['start'] == 'fresh' else ''} | {fmt(r, 'mu', 3)} | {fmt(r, 'mu_platform', 3)} "
              f"| {fmt(r, 'e', 3)} | {fmt(r, 'gdot', 2)} | {fmt(r, 'gd', 4)} | {fmt(r, 'I', 3)} |")
    # one line per ingredient: the difference of mu (and e, I) between two cases, in
    # standard errors of the difference (the two block errors added in quadrature)
    pairs = [
        ("engine: bagnold Eq. 1b-1c vs LAMMPS mindlin/force (both from the fresh packing)", "bagnold", "base"),
        ("restart: LAMMPS mindlin/force from its own final state vs from fresh", "mindlin-force-damped", "base"),
        ("spring: mindlin (displacement history) vs mindlin/force (incremental force)", "mindlin-damped", "mindlin-force-damped"),
        ("tangential damping: x_gamma_t 0 vs 0.8917, mindlin/force", "mindlin-force-undamped", "mindlin-force-damped"),
        ("tangential damping: x_gamma_t 0 vs 0.8917, mindlin", "mindlin-undamped", "mindlin-damped"),
        ("platforms: rough (two layers) vs single layer, mindlin/force, same V", "mindlin-force-damped-rough", "mindlin-force-damped"),
        ("platforms: rough at 0.7 V vs single layer at V, mindlin/force", "mindlin-force-damped-rough-slow", "mindlin-force-damped"),
    ]
    print()
    for sv in a.stresses.split():
        sigma = float(sv.split(":")[0])
        by = {r["case"]: r for r in out if r["sigma_target_pa"] == sigma}
        for label, x, y in pairs:
            if y == "mindlin-force-damped" and y not in by:
                y = "base"  # the repeat is the last variant; the base is the same model
            if x not in by or y not in by:
                continue
            parts = []
            for k, p in (("mu", 3), ("mu_platform", 3), ("e", 3), ("I", 3)):
                dv = by[x][k] - by[y][k]
                se = math.hypot(by[x][k + "_se"], by[y][k + "_se"])
                if math.isnan(dv):
                    continue
                parts.append(f"d{k} = {dv:+.{p}f} ± {se:.{p}f} ({abs(dv) / se:.1f} SE)")
            print(f"{sigma:.0f} Pa, {label} [{x} - {y}]: " + ", ".join(parts))


if __name__ == "__main__":
    main()
