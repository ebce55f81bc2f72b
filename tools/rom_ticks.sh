#!/bin/sh
# rom_ticks.sh - the reduced tick against its trainer tick by tick
# (docs/rom.md "Certificate"): for each frontier scene, run the full-order
# tick and the reduced tick without fallback on the same samples
# (`crusher run --csv`), and count the ticks whose reduced Q_out is more
# than 2 % off the full-order tick's, and how many of those the
# certificate flagged (status degraded).  It compares the published
# outputs, so a model with a fine correction (--fine) is judged with its
# correction, which moves it off the 12 x 8 tick by design; for the
# reduction alone use `crusher rom compare` (tools/rom_certificate.sh).
#
#   tools/rom_ticks.sh OUTDIR    (the models of tools/rom_frontier.sh OUTDIR)
#
# ROM_MESH as tools/rom_frontier.sh; ROM_OPTS adds run options (e.g.
# "--rom-iters 5").
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
[ $# -eq 1 ] || { sed -n '2,13p' "$0" >&2; exit 2; }
out=$1
bin=${CRUSHER:-$root/build/crusher}
# The full-order tick runs on the trainer's mesh, the firmware's (config.h
# CM_FLOW_DEFAULT_NX x NY), which `rom build` and `run --rom` default to;
# plain `crusher run` would run the host's 48 x 32.
# ROM_MESH="nx=N ny=M" as tools/rom_frontier.sh.
fw=""
for kv in ${ROM_MESH:-nx=12 ny=8}; do fw="$fw --set $kv"; done
scenes="reference: ph10:ph_high=1.0 ph14:ph_high=1.4 R05:R=0.5 R2:R=2"
printf '| scene | ticks | largest Q_out error | ticks > 2 %% off | of them flagged | flagged in all | M2 Q_out vs trainer |\n'
printf '|---|---|---|---|---|---|---|\n'
for sc in $scenes; do
    name=${sc%%:*} extra=${sc#*:}
    sets=""
    for kv in $extra; do sets="$sets --set $kv"; done
    [ -s "$out/$name.rom" ] || { echo "no $out/$name.rom: run tools/rom_frontier.sh $out" >&2; exit 1; }
    # shellcheck disable=SC2086
    "$bin" run docs/scenes/reference.ini $fw $sets --set rom=off --csv "$out/$name.full.csv" --json > "$out/$name.fullc.json" 2>/dev/null || exit 1
    # shellcheck disable=SC2086
    "$bin" run docs/scenes/reference.ini $fw $sets --rom "$out/$name.rom" --rom-fallback 0 ${ROM_OPTS:-} \
        --csv "$out/$name.rom.csv" --json > "$out/$name.romc.json" 2>/dev/null || exit 1
    python3 - "$out" "$name" <<'PY'
import csv, json, sys
out, name = sys.argv[1], sys.argv[2]
full = list(csv.DictReader(open(f'{out}/{name}.full.csv')))
rom = list(csv.DictReader(open(f'{out}/{name}.rom.csv')))
big = flagged_big = flagged = 0
worst = 0.0
for f, r in zip(full, rom):
    e = abs(float(r['Q_out']) / float(f['Q_out']) - 1)
    worst = max(worst, e)
    bad = r['status'] != '0'
    flagged += bad
    if e > 0.02:
        big += 1
        flagged_big += bad
a = json.load(open(f'{out}/{name}.fullc.json'))['M2_Q_out']
b = json.load(open(f'{out}/{name}.romc.json'))['M2_Q_out']
print(f'| {name} | {len(rom)} | {100*worst:.2f} % | {big} | {flagged_big} | {flagged} | {100*(b/a-1):+.2f} % |')
PY
done
