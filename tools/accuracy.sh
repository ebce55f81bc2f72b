#!/bin/sh
# accuracy.sh - the shipped mesh against a fine one over random typical
# scenes (docs/reliability.md section 3, "Accuracy over the typical ranges").
#
#   tools/accuracy.sh [-n N] [-f NXxNY] [-i ITERS] [-s "KEY=V ..."] [-d DIR] CLI
#
# For the first N typical stress scenes (even seeds 0, 2, ...; `crusher
# stress --scene-seed K` draws them) runs `crusher run` with the scene's
# --set words twice: at the shipped defaults (or with the candidate
# settings of -s added, e.g. -s "nx=16 ny=6"), and on the fine mesh NXxNY
# (default 48x16) with ITERS Newton iterations a tick (default 6), the
# 3-bubble pair with 3 x 3 points (the frontier reference's, whatever the
# shipped pair) and the same dt (its Courant check lifted: cfl_max = 1000).
# The
# M_2 window is the whole run, so M2_* are the time means of the tick
# outputs.  One line per scene:
#   seed class tension_ticks err_Q err_u err_flux ref_tension_ticks
# (relative errors of M2_Q_out, M2_mean_speed, M2_lambda_out_flux in %, or
# "refused" when either run was refused), then the median, 90th percentile
# and largest error over three groups: neither run in tension, the shipped
# run in tension, and only the fine reference in tension (p < 0 in its
# state, at a sloped outlet its top corner: outside the model, where the
# shipped mesh does not see it; docs/performance.md).
# -d DIR keeps the fine runs' JSON lines there (DIR/SEED.json) and reuses
# them, so that candidates can be compared at the cost of their own runs.
# Exit 0; 2 on bad usage.
set -u
n=100 fine=48x16 iters=6 cand="" cache=""
usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while getopts n:f:i:s:d: o; do
    case $o in
    n) n=$OPTARG ;;
    f) fine=$OPTARG ;;
    i) iters=$OPTARG ;;
    s) cand=$OPTARG ;;
    d) cache=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || usage
cli=$1
fnx=${fine%x*} fny=${fine#*x}

# field NAME LINE: a JSON field's raw text (numbers, or a string's content)
field() {
    printf '%s\n' "$2" | sed -n "s/.*\"$1\":\"\{0,1\}\([^\",}]*\).*/\1/p"
}
# run WORDS EXTRA...: the run's JSON line, or nothing if it was refused
run() {
    words=$1
    shift
    args=""
    for w in $words; do args="$args --set $w"; done
    t_end=$(printf '%s\n' "$words" | tr ' ' '\n' | sed -n 's/^t_end=//p')
    # shellcheck disable=SC2086
    "$cli" run $args --set rom=off --set avg_from=0 --set "avg_to=$t_end" "$@" --json \
        2>/dev/null | tail -n 1
}
rel() { # a b: 100 |a - b| / |b|
    awk -v a="$1" -v b="$2" 'BEGIN {
        d = a - b; if (d < 0) d = -d; if (b < 0) b = -b;
        if (b == 0) print "nan"; else printf "%.3f\n", 100 * d / b }'
}

k=0
while [ "$k" -lt "$n" ]; do
    seed=$((2 * k))
    k=$((k + 1))
    line=$("$cli" stress --scene-seed "$seed")
    class=$(field class "$line")
    words=$(printf '%s\n' "$line" | sed -n 's/.*"set":"\([^"]*\)".*/\1/p')
    ten=$(field tension "$line")
    if [ "$class" = refused_init ] || [ "$class" = refused_cli ]; then
        echo "$seed $class - refused"
        continue
    fi
    cset=""
    for w in $cand; do cset="$cset --set $w"; done
    # shellcheck disable=SC2086
    a=$(run "$words" $cset)
    f=${cache:+$cache/$seed.json}
    if [ -n "$f" ] && [ -s "$f" ]; then
        b=$(cat "$f")
    else
        b=$(run "$words" --set "nx=$fnx" --set "ny=$fny" \
            --set "newton_iters=$iters" --set cfl_max=1000 \
            --set bubbles=3 --set quad=3)
        [ -n "$f" ] && [ -n "$b" ] && mkdir -p "$cache" && printf '%s\n' "$b" >"$f"
    fi
    if [ -z "$a" ] || [ -z "$b" ]; then
        echo "$seed $class $ten refused"
        continue
    fi
    eq=$(rel "$(field M2_Q_out "$a")" "$(field M2_Q_out "$b")")
    eu=$(rel "$(field M2_mean_speed "$a")" "$(field M2_mean_speed "$b")")
    ef=$(rel "$(field M2_lambda_out_flux "$a")" "$(field M2_lambda_out_flux "$b")")
    echo "$seed $class $ten $eq $eu $ef $(field tension "$b")"
done | awk -v fine="$fine" '
    { print; fflush() }
    $4 != "refused" && $3 != "-" {
        g = ($3 > 0) ? 1 : (($7 > 0) ? 2 : 0); c[g]++
        q[g, c[g]] = $4; u[g, c[g]] = $5; f[g, c[g]] = $6
    }
    function sort(a, g, m,    i, j, t) {
        for (i = 2; i <= m; i++)
            for (j = i; j > 1 && a[g, j - 1] > a[g, j]; j--) {
                t = a[g, j]; a[g, j] = a[g, j - 1]; a[g, j - 1] = t
            }
    }
    function stats(a, g, m) {
        sort(a, g, m)
        return sprintf("median %.2f %%, p90 %.2f %%, max %.2f %%",
                       a[g, int((m + 1) / 2)], a[g, int(0.9 * m + 0.999)], a[g, m])
    }
    END {
        name[0] = "neither run in tension"; name[1] = "with tension ticks"
        name[2] = "only the reference in tension"
        for (g = 0; g <= 2; g++) {
            if (c[g] == 0) continue
            printf "%s (%d scenes) against %s: Q_out %s; M|u| %s; lambda_flux %s\n",
                   name[g], c[g], fine,
                   stats(q, g, c[g]), stats(u, g, c[g]), stats(f, g, c[g])
        }
    }'
