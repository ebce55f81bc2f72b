#!/bin/sh
# rom_init_compare.sh - the loaded-model firmware's start (`crusher run
# --rom FILE --rom-init`, docs/rom.md "The loaded-model firmware") against
# the reduced run that starts from the full init, both without fallback,
# over random typical scenes.
#
#   tools/rom_init_compare.sh [-s "KEY=V ..."] CLI DIR SEED...
#
# Each seed is the typical scene of tools/accuracy_ref.sh (`crusher stress
# --scene-seed SEED --strokes 3`, the M_2 window from t_end / 3) on the
# mesh words of -s (default "nx=12 ny=8", the firmware's).  It trains
# DIR/SEED.rom (kept and reused), runs both, and prints one line per seed:
# "SEED untrained", "SEED refused" (the init from the model refused it), or
# "SEED DIFF RI NF TICKS": the largest relative difference in % of M2_Q_out,
# M2_mean_speed and M2_lambda_out_flux, and the degraded ticks of both runs
# of TICKS.  Then a summary line.  Exit 0; 2 on bad usage.
set -u
words="nx=12 ny=8"
usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while getopts s: o; do
    case $o in
    s) words=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 3 ] || usage
cli=$1 dir=$2
shift 2
mkdir -p "$dir" || exit 1
field() {
    printf '%s\n' "$2" | sed -n "s/.*\"$1\":\"\{0,1\}\([^\",}]*\).*/\1/p"
}
# shellcheck source=tools/typical_args.sh
. "$(dirname "$0")/typical_args.sh"
for seed in "$@"; do
    args=$(typical_args "$cli" "$seed")
    for w in $words; do args="$args --set $w"; done
    rom="$dir/$seed.rom"
    # shellcheck disable=SC2086
    if [ ! -s "$rom" ] && ! "$cli" rom build $args -o "$rom" >/dev/null 2>&1; then
        rm -f "$rom"
        echo "$seed untrained"
        continue
    fi
    # shellcheck disable=SC2086
    nf=$("$cli" run $args --rom "$rom" --rom-fallback 0 --json 2>/dev/null | tail -n 1)
    # shellcheck disable=SC2086
    ri=$("$cli" run $args --rom "$rom" --rom-init --json 2>/dev/null | tail -n 1)
    if [ -z "$(field M2_Q_out "$ri")" ] || [ -z "$(field M2_Q_out "$nf")" ]; then
        echo "$seed refused"
        continue
    fi
    awk -v s="$seed" -v a1="$(field M2_Q_out "$ri")" -v b1="$(field M2_Q_out "$nf")" \
        -v a2="$(field M2_mean_speed "$ri")" -v b2="$(field M2_mean_speed "$nf")" \
        -v a3="$(field M2_lambda_out_flux "$ri")" -v b3="$(field M2_lambda_out_flux "$nf")" \
        -v dr="$(field degraded "$ri")" -v dn="$(field degraded "$nf")" \
        -v n="$(field ticks "$nf")" 'function d(a, b) { return a > b ? (a - b) / b : (b - a) / b }
        BEGIN { m = d(a1, b1); if (d(a2, b2) > m) m = d(a2, b2); if (d(a3, b3) > m) m = d(a3, b3)
                printf "%s %.4f %d %d %d\n", s, 100 * m, dr, dn, n }'
done | awk '{ print }
    $2 == "untrained" { u++ } $2 == "refused" { r++ }
    NF == 5 { n++; if ($2 < 0.1) a++; if ($2 < 1) b++; if ($2 > w) { w = $2; ws = $1 } }
    END { printf "compared %d, refused %d, untrained %d; within 0.1 %%: %d, within 1 %%: %d; largest %.2f %% (seed %s)\n",
          n, r, u, a, b, w, ws }'
