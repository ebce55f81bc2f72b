#!/usr/bin/env python3
"""richardson.py - the order-1 Richardson extrapolation of the host's runs
against the converged reference (docs/reference.md "Richardson").

    tools/richardson.py FINE.txt HALF.txt [-v]

FINE.txt and HALF.txt are per-scene files of docs/accuracy_ref_*_extrap*.txt
(a mesh and its half, e.g. 48 x 32 and 24 x 16): each line's " ext " field
holds the % errors of M2 Q_out, M(|u|) and the flux-weighted lambda_out
against the same reference.  With e_h and e_2h the errors of a mesh and its
half, 2 M_h - M_2h is in error by 2 e_h - e_2h; M(|u|) is extrapolated by
Q_out's ratio (2 Q_h - Q_2h) / Q_h, as tools/extrap.c does.  Prints, over the scenes in
both files, the worst of the three errors of the mesh and of the
extrapolation: median, 90th percentile, largest, within 2 % and 5 %; with
-v one line per scene.
"""
import statistics
import sys


def ext(path):
    """seed -> [Q_out, M(|u|), lambda_flux] errors in % (the " ext " field)."""
    out = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#") or " ext " not in line:
                continue
            w = line.split()
            i = w.index("ext")
            out[w[0]] = [float(x) for x in w[i + 1:i + 4]]
    return out


def rich(eh, e2h):
    """The errors in % of the extrapolated Q_out, M(|u|), lambda_flux."""
    q = 2.0 * eh[0] - e2h[0]
    m = 100.0 * ((1 + eh[1] / 100) * (1 + q / 100) / (1 + eh[0] / 100) - 1)
    return [q, m, 2.0 * eh[2] - e2h[2]]


def summary(name, worst):
    worst = sorted(worst)
    n = len(worst)
    p90 = worst[min(n - 1, int(0.9 * n))]
    print(f"{name}: {n} scenes, median {statistics.median(worst):.2f} %, "
          f"90th percentile {p90:.2f} %, largest {worst[-1]:.2f} %, "
          f"within 2 % {sum(x <= 2 for x in worst)}, "
          f"within 5 % {sum(x <= 5 for x in worst)}")


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    fine, half = ext(argv[1]), ext(argv[2])
    verbose = "-v" in argv[3:]
    seeds = [s for s in sorted(fine, key=int) if s in half]
    w_fine, w_rich = [], []
    for s in seeds:
        r = rich(fine[s], half[s])
        w_fine.append(max(map(abs, fine[s])))
        w_rich.append(max(map(abs, r)))
        if verbose:
            print(s, " ".join(f"{x:+.2f}" for x in fine[s]), "|",
                  " ".join(f"{x:+.2f}" for x in r))
    summary("mesh", w_fine)
    summary("2 mesh - half", w_rich)


if __name__ == "__main__":
    main(sys.argv)
