#!/bin/sh
# rom_typical.sh - the reduced tick against its trainer over random
# typical scenes (docs/rom.md): for the first N typical stress scenes
# (even seeds, as tools/accuracy.sh: `crusher stress --scene-seed K`),
# train a reduced model of the scene (`crusher rom build` with its --set
# words), run it and the full-order tick, both over the whole run as the
# M_2 window, and print one line per scene
#   seed err_Q err_u err_flux fallbacks ticks train_s
# (relative M_2 errors of the reduced run against the full one in %), then
# the median, 90th percentile and largest error, and how many scenes were
# within 1 %.
#
#   tools/rom_typical.sh [-n N] [-j J] CLI DIR
set -u
n=20 jobs=2
while getopts n:j: o; do
    case $o in
    n) n=$OPTARG ;;
    j) jobs=$OPTARG ;;
    *) sed -n '2,16p' "$0" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -eq 2 ] || { sed -n '2,16p' "$0" >&2; exit 2; }
cli=$1 dir=$2
mkdir -p "$dir" || exit 1
k=0
while [ "$k" -lt "$n" ]; do echo $((2 * k)); k=$((k + 1)); done |
xargs -P "$jobs" -I{} sh -c '
    cli=$1 dir=$2 seed=$3
    line=$("$cli" stress --scene-seed "$seed")
    case $line in *refused*) echo "$seed refused"; exit 0 ;; esac
    words=$(printf "%s\n" "$line" | sed -n "s/.*\"set\":\"\([^\"]*\)\".*/\1/p")
    t_end=$(printf "%s\n" "$words" | tr " " "\n" | sed -n "s/^t_end=//p")
    args=""
    for w in $words; do args="$args --set $w"; done
    win="--set avg_from=0 --set avg_to=$t_end"
    "$cli" rom build $args -o "$dir/$seed.rom" --json > "$dir/$seed.train.json" 2>/dev/null ||
        { echo "$seed untrained"; exit 0; }
    # the full tick on the mesh of the trainer, the firmware mesh (as rom build)
    "$cli" run $args --set rom=off --set nx=12 --set ny=8 $win --json > "$dir/$seed.full.json" 2>/dev/null
    "$cli" run $args $win --rom "$dir/$seed.rom" --json > "$dir/$seed.rom.json" 2>/dev/null
    python3 - "$dir" "$seed" <<PY
import json, sys
d, s = sys.argv[1], sys.argv[2]
try:
    f = json.load(open(f"{d}/{s}.full.json")); r = json.load(open(f"{d}/{s}.rom.json"))
    t = json.load(open(f"{d}/{s}.train.json"))
except Exception:
    print(s, "refused"); sys.exit(0)
e = [100 * abs(r[k] / f[k] - 1) for k in ("M2_Q_out", "M2_mean_speed", "M2_lambda_out_flux")]
print(s, "%.3f %.3f %.3f" % tuple(e), r["fallback_ticks"], r["ticks"], "%.1f" % t["seconds"])
PY
' sh "$cli" "$dir" {} | sort -n | awk '
    { print; fflush() }
    NF == 7 { c++; q[c] = $2; u[c] = $3; f[c] = $4; fb += $5; tk += $6
              w = ($2 > $3 ? $2 : $3); w = (w > $4 ? w : $4); m[c] = w; in1 += (w <= 1) }
    function sort(a, n,    i, j, t) { for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t } }
    function st(a, n) { sort(a, n); return sprintf("median %.2f %%, p90 %.2f %%, max %.2f %%", a[int((n+1)/2)], a[int(0.9*n+0.999)], a[n]) }
    END { if (c == 0) exit
          printf "%d scenes: Q_out %s; M|u| %s; lambda_flux %s; worst of the three within 1 %%: %d of %d; fallbacks %d of %d ticks\n",
                 c, st(q, c), st(u, c), st(f, c), in1, c, fb, tk }'
