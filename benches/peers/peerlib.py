#!/usr/bin/env python3
"""Parsing and reporting helpers for compare.sh (standard library only).

  peerlib.py lammps LOG [OTHER]           -> one JSON line: atoms, steps, loop_s,
                                             particle_steps_per_s, check {...}
  peerlib.py bagnold STDOUT_FILE [OTHER]  -> one JSON line: particle_steps_per_s, particles
                                             (exit 1 when no JSON with that key is found)
  peerlib.py prep LOG                     -> the flow state over the second half of
                                             an in.prep run (servo check)
  OTHER: cores used by other processes during the run, stored as other_cpu
  peerlib.py table RESULTS.jsonl  -> the comparison table (medians per scene)
"""
import json
import re
import statistics
import sys


def parse_lammps(path):
    text = open(path, errors="replace").read()
    m = re.search(r"^BENCH_TIMED_BEGIN atoms (\d+) steps (\d+)", text, re.M)
    if not m:
        raise SystemExit("no BENCH_TIMED_BEGIN line in %s" % path)
    atoms, steps = int(m.group(1)), int(m.group(2))
    rest = text[m.end():]
    lm = re.search(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                   rest, re.M)
    if not lm:
        raise SystemExit("no Loop time line after BENCH_TIMED_BEGIN in %s" % path)
    loop = float(lm.group(1))
    procs, lsteps, latoms = int(lm.group(2)), int(lm.group(3)), int(lm.group(4))
    if (lsteps, latoms) != (steps, atoms):
        raise SystemExit("timed run mismatch in %s: %s" % (path, lm.group(0)))
    out = {"atoms": atoms, "steps": steps, "procs": procs, "loop_s": loop,
           "particle_steps_per_s": atoms * steps / loop}
    nb = re.search(r"^Neighbor list builds = (\d+)", rest, re.M)
    if nb:
        out["neighbor_builds"] = int(nb.group(1))
    ng = re.search(r"^Ave neighs/atom = (\S+)", rest, re.M)
    if ng:
        out["neighs_per_atom"] = float(ng.group(1))
    c = re.search(r"^CHECK (.*)$", text, re.M)
    if c:
        toks = c.group(1).split()
        out["check"] = {k: float(v) for k, v in zip(toks[::2], toks[1::2])}
    return out


def parse_bagnold(path):
    text = open(path, errors="replace").read()
    candidates = [text] + [ln for ln in reversed(text.splitlines()) if ln.lstrip().startswith("{")]
    for cand in candidates:
        try:
            obj = json.loads(cand)
        except ValueError:
            continue
        if isinstance(obj, dict) and "particle_steps_per_s" in obj:
            return {"particle_steps_per_s": float(obj["particle_steps_per_s"]),
                    "particles": obj.get("particles", obj.get("n_particles"))}
    return None


def prep_summary(path):
    """Means over the second half of the thermo table of an in.prep log."""
    text = open(path, errors="replace").read()
    par = re.search(r"^PARAM sigma (\S+) Pa V (\S+) m/s dt (\S+) s", text, re.M)
    sigma, v, dt = (float(x) for x in par.groups())
    table_lines = text[text.index("\nStep Time") + 1:].splitlines()
    head, lines = table_lines[0].split(), table_lines[1:]
    rows = []
    for ln in lines:
        t = ln.split()
        if len(t) != len(head) or not t[0].isdigit():
            break
        rows.append(dict(zip(head, map(float, t))))
    half = [r for r in rows if r["Time"] > rows[-1]["Time"] / 2]
    mean = lambda k: statistics.mean(r[k] for r in half)
    spread = lambda k: (min(r[k] for r in half), max(r[k] for r in half))
    s_lo, s_hi = spread("f_avg[1]")
    g_lo, g_hi = spread("v_gapd")
    print("prep (second half, %.2f s = %d windows): sigma_bottom/applied %.3f (windows %.2f..%.2f), "
          "gap %.2f d (%.2f..%.2f), e_cell %.3f, e_bulk %.3f, gdot_bulk %.2f /s, V/gap %.1f /s, "
          "I %.3f, mu %.3f"
          % (rows[-1]["Time"] / 2, len(half), mean("f_avg[1]") / sigma, s_lo / sigma, s_hi / sigma,
             mean("v_gapd"), g_lo, g_hi, mean("f_avg[5]"), mean("f_avg[3]"), mean("f_avg[4]"),
             mean("v_gdot_wall"), mean("v_I_avg"), mean("f_avg[2]") / mean("f_avg[1]")))


def fmt_rate(x):
    return "-" if x is None else "%.2f M" % (x / 1e6)


def table(path):
    rows = [json.loads(ln) for ln in open(path) if ln.strip()]
    scenes = []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    head = ("scene", "particles", "LAMMPS p-steps/s", "bagnold p-steps/s", "bagnold/LAMMPS",
            "runs L/b", "max other load")
    lines = []
    for s in scenes:
        lam = [r["lammps"]["particle_steps_per_s"] for r in rows
               if r["scene"] == s and r.get("lammps")]
        bag = [r["bagnold"]["particle_steps_per_s"] for r in rows
               if r["scene"] == s and r.get("bagnold")]
        parts = [r["lammps"]["atoms"] for r in rows if r["scene"] == s and r.get("lammps")]
        lm = statistics.median(lam) if lam else None
        bm = statistics.median(bag) if bag else None
        ratio = "%.2f" % (bm / lm) if (lm and bm) else "-"
        others = [x[k]["other_cpu"] for x in rows if x["scene"] == s
                  for k in ("lammps", "bagnold") if x.get(k) and x[k].get("other_cpu") is not None]
        bparts = {r["bagnold"].get("particles") for r in rows
                  if r["scene"] == s and r.get("bagnold")} - {None}
        count = str(parts[0]) if parts else "?"
        if bparts and parts and bparts != {parts[0]}:
            # the engines did not run the same scene size: say so in the table
            count += " (bagnold %s!)" % "/".join(str(b) for b in sorted(bparts))
        lines.append((s, count, fmt_rate(lm), fmt_rate(bm), ratio,
                      "%d/%d" % (len(lam), len(bag)),
                      "%.2f cores" % max(others) if others else "-"))
    w = [max(len(x[i]) for x in [head] + lines) for i in range(len(head))]
    out = ["  ".join(h.ljust(w[i]) for i, h in enumerate(head))]
    out.append("  ".join("-" * w[i] for i in range(len(head))))
    for ln in lines:
        out.append("  ".join(v.ljust(w[i]) for i, v in enumerate(ln)))
    print("\n".join(out))
    print("(max other load: cores busy with other processes during the runs; "
          "above ~0.3 the numbers are suspect)")
    # per-run detail and the flow state LAMMPS reached
    print("\nper run (particle-steps/s, M):")
    for s in scenes:
        lam = ["%.2f" % (r["lammps"]["particle_steps_per_s"] / 1e6) for r in rows
               if r["scene"] == s and r.get("lammps")]
        bag = ["%.2f" % (r["bagnold"]["particle_steps_per_s"] / 1e6) for r in rows
               if r["scene"] == s and r.get("bagnold")]
        print("  %-18s LAMMPS %s   bagnold %s" % (s, " ".join(lam) or "-", " ".join(bag) or "-"))
    print("\nLAMMPS flow state after the timed run (mean of runs; 'check' phase averages):")
    keys = [("contacts_per_flowing", "contacts/sphere", lambda c: c.get("contacts_per_flowing", float("nan"))),
            ("sigma_bottom", "sigma_bot/applied", lambda c: c["sigma_bottom"] / c["sigma_applied"]),
            ("gap_d", "gap/d", lambda c: c["gap_d"]),
            ("e_cell", "e_cell", lambda c: c["e_cell"]),
            ("e_bulk", "e_bulk", lambda c: c["e_bulk"]),
            ("gdot_bulk", "gdot_bulk 1/s", lambda c: c["gdot_bulk"]),
            ("I", "I", lambda c: c["I"]),
            ("mu", "mu_eff", lambda c: c["mu"])]
    print("  %-18s " % "scene" + " ".join("%17s" % k[1] for k in keys))
    for s in scenes:
        cs = [r["lammps"]["check"] for r in rows
              if r["scene"] == s and r.get("lammps") and "check" in r["lammps"]]
        if not cs:
            continue
        vals = [statistics.mean(f(c) for c in cs) for _, _, f in keys]
        print("  %-18s " % s + " ".join("%17.3f" % v for v in vals))


def main():
    if len(sys.argv) not in (3, 4):
        raise SystemExit(__doc__)
    cmd, path = sys.argv[1], sys.argv[2]
    other = float(sys.argv[3]) if len(sys.argv) == 4 else None
    if cmd == "lammps":
        r = parse_lammps(path)
        r["other_cpu"] = other
        print(json.dumps(r))
    elif cmd == "bagnold":
        r = parse_bagnold(path)
        if r is None:
            sys.exit(1)
        r["other_cpu"] = other
        print(json.dumps(r))
    elif cmd == "prep":
        prep_summary(path)
    elif cmd == "table":
        table(path)
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
