#!/usr/bin/env python3
"""rom_vs_target.py - the corrected reduced tick against its trainer's own
target T = 2 F - F_half (docs/rom.md "The periodic state").

    tools/rom_vs_target.py DIR KIND [KIND ...]

DIR holds, for each frontier scene S (reference ph10 ph14 R05 R2), the
full-order runs of the fine mesh and its half, S.48.json / S.48.csv and
S.24.json / S.24.csv (`crusher run docs/scenes/reference.ini --set rom=off
--set nx=48 --set ny=32 [--set KEY] --csv S.48.csv --json`, the same at
24 x 16), and the reduced runs S.KIND.json / S.KIND.csv (`--rom MODEL
[--rom-fallback 0] --csv ... --json`).  Prints per scene the M2 errors of
Q_out, M(|u|) and lambda_flux against T (M(|u|) by Q_out's ratio, as
tools/extrap.c), and per KIND with a CSV the ticks whose Q_out is more than
2 % off the same tick's T, how many of them are flagged (status not ok),
and the largest unflagged error.
"""
import csv
import json
import os
import sys

SCENES = ("reference", "ph10", "ph14", "R05", "R2")
KEYS = ("M2_Q_out", "M2_mean_speed", "M2_lambda_out_flux")


def last_json(path):
    with open(path, encoding="utf-8") as f:
        return json.loads(f.read().strip().splitlines()[-1])


def rows(path):
    with open(path, encoding="utf-8") as f:
        return list(csv.DictReader(f))


def target(d, sc):
    """T's M2 means of the scene: 2 F - F_half, M(|u|) by Q_out's ratio."""
    f, h = last_json(f"{d}/{sc}.48.json"), last_json(f"{d}/{sc}.24.json")
    q = 2 * f[KEYS[0]] - h[KEYS[0]]
    return [q, f[KEYS[1]] * q / f[KEYS[0]], 2 * f[KEYS[2]] - h[KEYS[2]]]


def ticks(d, sc, kind):
    """(> 2 % off T, flagged of them, largest unflagged %) of the ticks."""
    r = rows(f"{d}/{sc}.{kind}.csv")
    f, h = rows(f"{d}/{sc}.48.csv"), rows(f"{d}/{sc}.24.csv")
    big = flagged = 0
    worst = 0.0
    for a, b, c in zip(r, f, h):
        t = 2 * float(b["Q_out"]) - float(c["Q_out"])
        e = abs(float(a["Q_out"]) / t - 1)
        bad = int(a["status"]) != 0
        if not bad:
            worst = max(worst, e)
        if e > 0.02:
            big += 1
            flagged += bad
    return big, flagged, 100 * worst


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    d, kinds = sys.argv[1], sys.argv[2:]
    tot = {k: [0, 0, 0.0] for k in kinds}
    for sc in SCENES:
        t = target(d, sc)
        line = sc
        for k in kinds:
            r = last_json(f"{d}/{sc}.{k}.json")
            e = [100 * (r[key] / x - 1) for key, x in zip(KEYS, t)]
            line += f" | {k} " + " ".join(f"{x:+.2f}" for x in e)
            if os.path.exists(f"{d}/{sc}.{k}.csv"):
                big, fl, w = ticks(d, sc, k)
                line += f" (ticks > 2 %: {big}, flagged {fl}, unflagged <= {w:.2f} %)"
                tot[k][0] += big
                tot[k][1] += fl
                tot[k][2] = max(tot[k][2], w)
        print(line)
    for k, (big, fl, w) in tot.items():
        print(f"{k}: {big} ticks more than 2 % off T, {fl} flagged, "
              f"largest unflagged {w:.2f} %")


if __name__ == "__main__":
    main()
