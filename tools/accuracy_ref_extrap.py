#!/usr/bin/env python3
"""accuracy_ref_extrap.py LINES DIR30 DIR60 [-v] [--order P]

The shipped runs of tools/accuracy_ref.sh (LINES: its per-scene lines,
errors in % against the TH 30 x 6 reference) against the TH 60 x 12
reference and against the extrapolation TH60 + (TH60 - TH30) / (2^P - 1),
order P (default 1: 2 TH60 - TH30; docs/reference.md).  DIR30 and DIR60 hold the references' JSON lines
(accuracy_ref.sh -d, run with -m 30x6 and -m 60x12).  Prints, over the
scenes that every run ran, the median, 90th percentile and largest of the
worst |error| of M2_Q_out, M2_mean_speed and M2_lambda_out_flux, and the
counts within 2 % and 5 %; -v first prints one line per scene.
"""
import json
import os
import statistics
import sys

KEYS = ("M2_Q_out", "M2_mean_speed", "M2_lambda_out_flux")


def load(path):
    with open(path) as f:
        return json.loads(f.read())


def scene(fields, d30, d60, order):
    """(worst vs 60, worst vs extrapolation, text) or None."""
    seed = fields[0]
    p30 = os.path.join(d30, seed + ".json")
    p60 = os.path.join(d60, seed + ".json")
    if not (os.path.exists(p30) and os.path.exists(p60)):
        return None
    j30, j60 = load(p30), load(p60)
    if j30.get("status") != "ok" or j60.get("status") != "ok":
        return None
    e60, ex, th = [], [], []
    for key, err in zip(KEYS, fields[2:5]):
        r30, r60 = j30[key], j60[key]
        shipped = r30 * (1.0 + float(err) / 100.0)
        x = r60 + (r60 - r30) / (2.0 ** order - 1.0)
        e60.append(100.0 * (shipped - r60) / r60)
        ex.append(100.0 * (shipped - x) / x)
        th.append(100.0 * (r60 - r30) / r60)
    w60 = max(abs(a) for a in e60)
    wx = max(abs(a) for a in ex)
    text = "%s %.2f %.2f | vs60 %+.2f %+.2f %+.2f | ext %+.2f %+.2f %+.2f | " \
           "th60-30 %+.2f %+.2f %+.2f" % (seed, w60, wx, *e60, *ex, *th)
    return w60, wx, text


def summary(v):
    v = sorted(v)
    n = len(v)
    p90 = v[min(n - 1, max(0, -(-9 * n // 10) - 1))]
    return "n=%d median %.2f p90 %.2f max %.2f within2 %d within5 %d" % (
        n, statistics.median(v), p90, v[-1], sum(a <= 2 for a in v),
        sum(a <= 5 for a in v))


def main(argv):
    if len(argv) < 4:
        sys.stderr.write(__doc__)
        return 2
    order = 1.0
    if "--order" in argv[4:]:
        order = float(argv[argv.index("--order") + 1])
    rows = []
    with open(argv[1]) as f:
        for line in f:
            fields = line.split()
            if len(fields) >= 5 and fields[1] == "ok":
                r = scene(fields, argv[2], argv[3], order)
                if r is not None:
                    rows.append(r)
    if "-v" in argv[4:]:
        for r in rows:
            print(r[2])
    if rows:
        print("vs TH60 :", summary([r[0] for r in rows]))
        print("vs extrap:", summary([r[1] for r in rows]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
