#!/bin/sh
# rom_frontier.sh - the reduced tick in the five frontier scenes
# (docs/rom.md, docs/performance.md): for each scene (reference; p_high
# 1.0 and 1.4; R 0.5 and 2) train a reduced model for its stroke with
# `crusher rom build`, run it and the shipped full-order tick with
# `crusher run --json`, and print the M_2 errors of both against the
# converged reference run of docs/frontier_runs.csv (label "ref").
#
#   tools/rom_frontier.sh OUTDIR [rom build options...] [-- run options...]
#
# ROM_MESH="nx=N ny=M" trains and runs both ticks on that mesh (default the
# firmware's 12 x 8); ROM_REUSE=1 reuses OUTDIR's models.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
[ $# -ge 1 ] || { sed -n '2,10p' "$0" >&2; exit 2; }
out=$1; shift
build_opts="" run_opts=""
while [ $# -gt 0 ]; do
    [ "$1" = "--" ] && { shift; run_opts="$*"; break; }
    build_opts="$build_opts $1"; shift
done
mkdir -p "$out" || exit 1
bin=${CRUSHER:-$root/build/crusher}
# The full-order tick runs on the trainer's mesh, the firmware's (config.h
# CM_FLOW_DEFAULT_NX x NY), which `rom build` and `run --rom` default to;
# plain `crusher run` would run the host's 48 x 32.
mesh=${ROM_MESH:-nx=12 ny=8}
fw=""
for kv in $mesh; do fw="$fw --set $kv"; done
label=$(printf '%s\n' "$mesh" | sed 's/nx=\([0-9]*\) ny=\([0-9]*\)/\1 x \2/')
scenes="reference: ph10:ph_high=1.0 ph14:ph_high=1.4 R05:R=0.5 R2:R=2"
printf '| scene | tick | sampled | M2 Q_out | M2 M(|u|) | M2 lam_flux | not ok | fallbacks | train s |\n'
printf '|---|---|---|---|---|---|---|---|---|\n'
for sc in $scenes; do
    name=${sc%%:*} extra=${sc#*:}
    sets=""
    for kv in $extra; do sets="$sets --set $kv"; done
    # ROM_REUSE=1 runs the models already in OUTDIR (e.g. with other run options)
    if [ -z "${ROM_REUSE:-}" ] || [ ! -s "$out/$name.rom" ]; then
        # shellcheck disable=SC2086
        "$bin" rom build docs/scenes/reference.ini $fw $sets -o "$out/$name.rom" \
            $build_opts --json > "$out/$name.train.json" 2>/dev/null || exit 1
    fi
    # shellcheck disable=SC2086
    "$bin" run docs/scenes/reference.ini $fw $sets --rom "$out/$name.rom" \
        $run_opts --json > "$out/$name.rom.json" 2>/dev/null || exit 1
    [ -s "$out/$name.full.json" ] ||
        "$bin" run docs/scenes/reference.ini $fw $sets --set rom=off --json \
            > "$out/$name.full.json" 2>/dev/null || exit 1
    python3 - "$root/docs/frontier_runs.csv" "$name" "$out" "$label" <<'PY'
import csv, json, sys
runs, name, out, label = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
ref = None
for row in csv.reader(l for l in open(runs) if not l.startswith('#')):
    if row[0] == 'ref' and row[1] == name:
        ref = [float(row[2]), float(row[3]), float(row[4])]
tr = json.load(open(f'{out}/{name}.train.json'))
for kind in ('full', 'rom'):
    d = json.load(open(f'{out}/{name}.{kind}.json'))
    e = [100 * (d[k] / r - 1) for k, r in zip(
        ('M2_Q_out', 'M2_mean_speed', 'M2_lambda_out_flux'), ref)]
    print(f"| {name} | {'reduced' if kind == 'rom' else 'full ' + label} | "
          f"{tr['sampled_elements'] if kind == 'rom' else eval(label.replace(' x ', '*'))} | "
          f"{e[0]:+.2f} % | {e[1]:+.2f} % | {e[2]:+.2f} % | "
          f"{d['degraded']} | {d.get('fallback_ticks', 0)} | "
          f"{tr['seconds'] if kind == 'rom' else 0:.1f} |")
PY
done
