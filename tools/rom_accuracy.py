#!/usr/bin/env python3
"""rom_accuracy.py DIR EXTRAP [-v]

The reduced runs of tools/rom_accuracy.sh (DIR) against their trainer (the
full-order tick of the same mesh, DIR/SEED.full.json) and against the
converged reference of docs/reference.md: EXTRAP is the trainer's per-scene
file of tools/accuracy_ref_extrap.py -v (e.g. docs/accuracy_ref_48x32_extrap.txt),
whose "ext" fields are the trainer's errors against 2 TH60 - TH30; the
reduced run's error against it is (1 + e_trainer)(1 + e_rom/trainer) - 1.
For the reduced tick without fallback (nf) and with it (fb) prints the
median, 90th percentile and largest worst |error| of M2_Q_out,
M2_mean_speed and M2_lambda_out_flux, the scenes within 2 % and 5 % of the
reference, those within 0.5 % and 1 % of the trainer, and the flagged and
fallback ticks; -v first prints one line per scene.
"""
import json
import os
import statistics
import sys

KEYS = ("M2_Q_out", "M2_mean_speed", "M2_lambda_out_flux")


def extrap(path):
    """seed -> the trainer's errors (fractions) against the extrapolation."""
    out = {}
    for line in open(path):
        if line.startswith("#") or " ext " not in line:
            continue
        w = line.split()
        i = w.index("ext")
        out[w[0]] = [float(x) / 100 for x in w[i + 1:i + 4]]
    return out


def load(d, seed, kind):
    try:
        with open(os.path.join(d, "%s.%s.json" % (seed, kind))) as f:
            return json.loads(f.read().strip().splitlines()[-1])
    except (OSError, ValueError, IndexError):
        return None


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v) + 0.999) - 1)]


def summary(name, rows):
    ref = [r[0] for r in rows]
    tr = [r[1] for r in rows]
    n = len(rows)
    print("%s: %d scenes; against the reference: median %.2f %%, p90 %.2f %%, "
          "max %.2f %%, within 2 %%: %d (%.0f %%), within 5 %%: %d; against "
          "the trainer: max %.2f %%, within 0.5 %%: %d, within 1 %%: %d "
          "(%.0f %%); flagged ticks %d, fallbacks %d of %d" % (
              name, n, statistics.median(ref), pct(ref, 0.9), max(ref),
              sum(e <= 2 for e in ref), 100 * sum(e <= 2 for e in ref) / n,
              sum(e <= 5 for e in ref), max(tr), sum(e <= 0.5 for e in tr),
              sum(e <= 1 for e in tr), 100 * sum(e <= 1 for e in tr) / n,
              sum(r[2] for r in rows), sum(r[3] for r in rows),
              sum(r[4] for r in rows)))


def main(argv):
    verbose = "-v" in argv
    args = [a for a in argv[1:] if a != "-v"]
    if len(args) != 2:
        sys.stderr.write(__doc__)
        return 2
    d, ext = args[0], extrap(args[1])
    rows = {"nf": [], "fb": []}
    trainer = []
    for seed in sorted(ext, key=int):
        full = load(d, seed, "full")
        runs = {k: load(d, seed, k) for k in rows}
        if full is None or any(r is None or "M2_Q_out" not in r
                               for r in runs.values()):
            continue
        et = ext[seed]
        trainer.append(100 * max(abs(e) for e in et))
        text = [seed, "trainer %.2f" % trainer[-1]]
        for k, r in runs.items():
            rel = [r[key] / full[key] - 1 for key in KEYS]
            er = [(1 + a) * (1 + b) - 1 for a, b in zip(et, rel)]
            rows[k].append((100 * max(abs(e) for e in er),
                            100 * max(abs(e) for e in rel), r["degraded"],
                            r["fallback_ticks"], r["ticks"]))
            text.append("%s ref %.2f trainer %.2f flagged %d fallbacks %d" % (
                k, rows[k][-1][0], rows[k][-1][1], r["degraded"],
                r["fallback_ticks"]))
        if verbose:
            print(" | ".join(text))
    if not trainer:
        print("no scene")
        return 0
    print("trainer: %d scenes; against the reference: median %.2f %%, p90 "
          "%.2f %%, max %.2f %%, within 2 %%: %d" % (
              len(trainer), statistics.median(trainer), pct(trainer, 0.9),
              max(trainer), sum(e <= 2 for e in trainer)))
    summary("reduced, no fallback", rows["nf"])
    summary("reduced, fallback", rows["fb"])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
