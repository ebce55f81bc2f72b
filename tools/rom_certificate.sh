#!/bin/sh
# rom_certificate.sh - the certificate's target over typical scenes: every
# tick whose reduced Q_out is more than 2 % off the full-order tick's is
# flagged (issue 20).  For each seed, `crusher rom compare --json` runs
# the typical scene (tools/typical_args.sh words, with -s's words; default
# the firmware's 12 x 8) with the full tick and with DIR/SEED.rom's reduced
# tick, without fallback and without its fine correction, on the same
# samples.  With -r N the full tick runs N Newton iterations (rom compare
# --ref-iters: the converged solve, which the certificate's estimate is
# of) instead of the scene's.  One JSON line per seed (the seed added),
# then the totals:
#   scenes S ticks T flagged F off_2pct B flagged_of_them BF largest_unflagged_pct U
#
#   tools/rom_certificate.sh [-j J] [-s "KEY=V ..."] [-r N] CLI DIR SEED...
set -u
jobs=2 words="nx=12 ny=8" ref=""
while getopts j:s:r: o; do
    case $o in
    j) jobs=$OPTARG ;;
    s) words=$OPTARG ;;
    r) ref="--ref-iters $OPTARG" ;;
    *) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 3 ] || { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
cli=$1 dir=$2
shift 2
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
# shellcheck disable=SC2016
for s in "$@"; do echo "$s"; done |
xargs -P "$jobs" -I{} sh -c '
    cli=$1 dir=$2 seed=$3 words=$4 tmp=$5 ref=$7
    . "$6/typical_args.sh"
    args=$(typical_args "$cli" "$seed")
    for w in $words; do args="$args --set $w"; done
    # shellcheck disable=SC2086
    out=$("$cli" rom compare $args --rom "$dir/$seed.rom" $ref \
        --svg "$tmp/$seed.svg" --json 2>/dev/null) || exit 0
    echo "{\"seed\":$seed,${out#?}"
' sh "$cli" "$dir" {} "$words" "$tmp" "$(dirname "$0")" "$ref" |
awk '{ print }
function num(k,   m) {
    if (match($0, "\"" k "\":[-0-9.e+]+")) {
        m = substr($0, RSTART, RLENGTH); sub(/.*:/, "", m); return m + 0
    }
    return 0
}
{ n++; t += num("ticks"); f += num("flagged"); b += num("off_2pct")
  bf += num("off_2pct_flagged"); u = num("largest_Q_out_diff_unflagged")
  if (u > umax) umax = u }
END { printf "scenes %d ticks %d flagged %d off_2pct %d flagged_of_them %d largest_unflagged_pct %.3g\n",
      n, t, f, b, bf, 100 * umax }'
