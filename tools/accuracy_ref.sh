#!/bin/sh
# accuracy_ref.sh - the shipped time-dependent run against the Taylor-Hood
# reference run (`crusher refrun`, docs/reference.md) over random typical
# scenes (issue 21 item 4).
#
#   tools/accuracy_ref.sh [-m NXxNY] [-k K] [-s "KEY=V ..."] [-d DIR] [-r DIR] CLI SEED...
#
# For each seed, `crusher stress --scene-seed SEED` draws the typical scene
# (even seeds; docs/reliability.md).  `crusher run` runs it at the shipped
# defaults (plus the words of -s), and `crusher refrun` with the TH mesh
# NXxNY (default 30x6) and K size sub-steps a sample (default 2), started
# from the shipped init at 24 x 16.  The M_2
# window is the last two thirds of the run (avg_from = t_end / 3), after
# the crushing transient.  One line per scene:
#   seed status err_Q err_u err_flux tension ref_tension ref_seconds
# (relative errors of M2_Q_out, M2_mean_speed, M2_lambda_out_flux in %;
# status "refused" when the shipped init refused the scene, "ref_failed"
# when a TH solve failed, "untrained" when -r's training refused it).  -d DIR keeps each reference's JSON line as
# DIR/SEED.json and reuses it.  -r DIR runs the reduced tick instead: a
# model trained for the scene (`crusher rom build`, DIR/SEED.rom) with
# `--rom` and the options in $ROM_OPTS (e.g. "--rom-fallback 0").  tools/accuracy_ref_summary.sh FILE reads
# the lines.  Exit 0; 2 on bad usage.
set -u
mesh=30x6 sub=2 cand="" cache="" romdir=""
# The reference's start: `crusher refrun` interpolates the shipped init's
# flow at this mesh onto TH and iterates to the TH solution, so the start
# decides only which scenes it can reach; it is fixed here, not the host
# default, so that the reference does not move with the shipped mesh.
start="--set nx=24 --set ny=16"
usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while getopts m:k:s:d:r: o; do
    case $o in
    m) mesh=$OPTARG ;;
    k) sub=$OPTARG ;;
    s) cand=$OPTARG ;;
    d) cache=$OPTARG ;;
    r) romdir=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 2 ] || usage
cli=$1
shift
field() {
    printf '%s\n' "$2" | sed -n "s/.*\"$1\":\"\{0,1\}\([^\",}]*\).*/\1/p"
}
rel() {
    awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b == "" || b == 0) print "-"; else printf "%+.3f", 100 * (a - b) / b }'
}
# shellcheck source=tools/typical_args.sh
. "$(dirname "$0")/typical_args.sh"
for seed in "$@"; do
    args=$(typical_args "$cli" "$seed")
    cargs=""
    for w in $cand; do cargs="$cargs --set $w"; done
    if [ -n "$romdir" ]; then
        # shellcheck disable=SC2086
        if ! "$cli" rom build $args $cargs -o "$romdir/$seed.rom" >/dev/null 2>&1; then
            echo "$seed untrained - - - - - -"
            continue
        fi
        cargs="$cargs --rom $romdir/$seed.rom ${ROM_OPTS:-}"
    fi
    # shellcheck disable=SC2086
    sh=$("$cli" run $args --set rom=off $cargs --json 2>/dev/null | tail -n 1)
    if [ -z "$(field M2_Q_out "$sh")" ]; then
        echo "$seed refused - - - - - -"
        continue
    fi
    ref=""
    [ -n "$cache" ] && [ -s "$cache/$seed.json" ] && ref=$(cat "$cache/$seed.json")
    if [ -z "$ref" ]; then
        # shellcheck disable=SC2086
        # shellcheck disable=SC2086
        ref=$("$cli" refrun $args $start --mesh "$mesh" --substeps "$sub" --json 2>/dev/null | tail -n 1)
        [ -n "$cache" ] && [ -n "$ref" ] && printf '%s\n' "$ref" >"$cache/$seed.json"
    fi
    st=ok
    [ "$(field status "$ref")" = ok ] || st=ref_failed
    echo "$seed $st $(rel "$(field M2_Q_out "$sh")" "$(field M2_Q_out "$ref")")" \
        "$(rel "$(field M2_mean_speed "$sh")" "$(field M2_mean_speed "$ref")")" \
        "$(rel "$(field M2_lambda_out_flux "$sh")" "$(field M2_lambda_out_flux "$ref")")" \
        "$(field tension "$sh")" "$(field tension_ticks "$ref")" "$(field seconds "$ref")"
done
