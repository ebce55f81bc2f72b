#!/bin/sh
# rom_accuracy.sh - the reduced tick over random typical scenes, against
# its trainer and (with tools/rom_accuracy.py) against the converged
# reference of docs/reference.md (issue 20's accuracy targets).
#
#   tools/rom_accuracy.sh [-j J] [-s "KEY=V ..."] [-b "BUILD OPTS"] [-o "RUN OPTS"] CLI DIR SEED...
#
# Each seed is the typical scene of tools/accuracy_ref.sh (`crusher stress
# --scene-seed SEED --strokes 3`, the M_2 window from t_end / 3), so that
# its errors compare with docs/accuracy_ref_*.txt.  For each, with the
# mesh words of -s (default the host's), it trains a model (`crusher rom
# build` with -b's options, DIR/SEED.rom, DIR/SEED.train.json), then writes
# DIR/SEED.full.json (the full-order tick, the trainer), DIR/SEED.nf.json
# (the reduced tick without fallback, -o's options) and DIR/SEED.fb.json
# (with fallback).  One line per seed: "SEED ok|refused|untrained".
set -u
jobs=2 words="" bopts="" ropts=""
usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while getopts j:s:b:o: o; do
    case $o in
    j) jobs=$OPTARG ;;
    s) words=$OPTARG ;;
    b) bopts=$OPTARG ;;
    o) ropts=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 3 ] || usage
cli=$1 dir=$2
shift 2
mkdir -p "$dir" || exit 1
for s in "$@"; do echo "$s"; done |
xargs -P "$jobs" -I{} sh -c '
    cli=$1 dir=$2 seed=$3 words=$4 bopts=$5 ropts=$6
    . "$7/typical_args.sh"
    args=$(typical_args "$cli" "$seed")
    for w in $words; do args="$args --set $w"; done
    # shellcheck disable=SC2086
    "$cli" run $args --set rom=off --json > "$dir/$seed.full.json" 2>/dev/null ||
        { echo "$seed refused"; exit 0; }
    # shellcheck disable=SC2086
    "$cli" rom build $args $bopts -o "$dir/$seed.rom" --json \
        > "$dir/$seed.train.json" 2>/dev/null || { echo "$seed untrained"; exit 0; }
    # shellcheck disable=SC2086
    "$cli" run $args --rom "$dir/$seed.rom" $ropts --rom-fallback 0 --json > "$dir/$seed.nf.json" 2>/dev/null
    # shellcheck disable=SC2086
    "$cli" run $args --rom "$dir/$seed.rom" $ropts --json > "$dir/$seed.fb.json" 2>/dev/null
    echo "$seed ok"
' sh "$cli" "$dir" {} "$words" "$bopts" "$ropts" "$(dirname "$0")"
