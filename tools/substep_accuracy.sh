#!/bin/sh
# substep_accuracy.sh - the lambda update's time accuracy at Courant > 1
# (docs/model.md "Sub-steps"): one scene run at dt, dt/2, dt/4, ... with
# the sub-stepped update (the default) and with one step per tick
# (cfl_max = 1000), M2 of Q_out, M(|u|) and the flux-weighted lambda_out
# over the last two thirds of [0, t_end], taken from the per-tick CSV at
# the ticks of the coarsest dt only, so that every run averages the same
# sample times and the differences are the model's time error alone; the
# errors are against the Richardson extrapolation of the two finest runs.
#
# usage: tools/substep_accuracy.sh CLI T_END DT LEVELS "KEY=V ..."
#   e.g. tools/substep_accuracy.sh build/crusher 2.3 0.05 4 "$(crusher
#        stress --scene-seed 2926 | sed -n 's/.*"set":"\([^"]*\) t_end.*/\1/p')"
set -e
CLI=$1 TE=$2 DT=$3 LEV=$4 SET=$5
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
args=""
for kv in $SET; do args="$args --set $kv"; done
run() { # dt cfl_max tag
    # shellcheck disable=SC2086
    "$CLI" run $args --set rom=off --set t_end="$TE" --set dt="$1" --set cfl_max="$2" \
        --csv "$W/$3.csv" --json > "$W/$3.json" 2>/dev/null || true
}
k=0
while [ "$k" -le "$LEV" ]; do
    d=$(python3 -c "print($DT / 2 ** $k)")
    run "$d" 1 "sub$k"
    [ "$k" -le 1 ] && run "$d" 1000 "one$k"
    k=$((k + 1))
done
python3 - "$W" "$TE" "$LEV" <<'PY'
import csv, json, sys
w, te, lev = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
def m2(tag, k):
    rows = list(csv.DictReader(open(f"{w}/{tag}.csv")))
    sel = [r for r in rows if int(r["tick"]) % (2 ** k) == 0 and
           float(r["t"]) >= te / 3 - 1e-9]
    f = ("Q_out", "mean_speed", "lambda_out_flux")
    return [sum(float(r[x]) for r in sel) / len(sel) for x in f], len(sel)
def info(tag):
    d = json.load(open(f"{w}/{tag}.json"))
    return d.get("substeps_max"), d.get("degraded"), d.get("tension")
# the dt -> 0 limit by Richardson from the two finest runs (first order)
fine, _ = m2(f"sub{lev}", lev)
prev, _ = m2(f"sub{lev - 1}", lev - 1)
ref = [2 * a - b for a, b in zip(fine, prev)]
print("dt->0 (Richardson, dt/%d and dt/%d): " % (2 ** lev, 2 ** (lev - 1)) +
      " | ".join("%.6g" % a for a in ref))
print("run | M2(Q_out) | M2(M|u|) | flux M2(lambda_out) | error vs dt->0 (%) | substeps_max, degraded, tension")
errs = {}
for tag in [f"sub{k}" for k in range(lev + 1)] + ["one0", "one1"]:
    k = int(tag[-1])
    v, n = m2(tag, k)
    errs[tag] = [(a - b) / b for a, b in zip(v, ref)]
    e = ["%+.3f" % (100 * x) for x in errs[tag]]
    print(f"{tag} dt/{2**k} | " + " | ".join("%.6g" % a for a in v) +
          " | " + " ".join(e) + f" | {info(tag)} ({n} ticks)")
print("error ratio err(dt/2^k) / err(dt/2^(k+1)), sub-stepped (2: first order):")
for k in range(lev - 1):
    a, b = errs[f"sub{k}"], errs[f"sub{k + 1}"]
    print(f"  k={k}: " + " ".join("%.2f" % (x / y) if y else "-"
                                  for x, y in zip(a, b)))
PY
