#!/bin/sh
# frontier.sh - the time-dependent error-cost frontier of the tick
# (issue 7; docs/performance.md).
#
#   tools/frontier.sh [-j N] [-s] CANDIDATES OUTDIR
#
# CANDIDATES: one candidate per line, "label key=value ...", with the keys
# of `crusher run` (nx, ny, grading, wall_grading, newton_iters, predictor,
# ...); '#' starts a comment.  The line labelled "ref" is the converged
# reference run.  A candidate with rom=1 is the reduced tick: each scene
# trains its own model (`crusher rom build` with the candidate's keys,
# rom_modes=N as --modes, rom_iters=N as --rom-iters, rom_fine=NXxNY as
# --fine, the fine trainer's correction, rom_richardson=1 as
# --fine-richardson and rom_fine_max=N as --fine-max-ticks, into
# OUTDIR/rom/)
# and runs it with --rom, its iterations and --rom-fallback
# (rom_fallback=0|1); on the target it is the image's trained reference
# model (count.sh rom=1), its worst tick the larger of the reference
# stroke's and of a stroke whose sample jumps between its ends (jump=1).
# rom_init=1 runs it as the loaded-model firmware does: `run --rom-init`
# (no full init, no fallback) and the loaded-model image (count.sh -R).
# A label ending in "-f32" runs the float build
# (build/f32/crusher, FLOAT=1) and is counted on the Cortex-M4F; the others
# run in double and are counted on the Cortex-M7.
#
# Every candidate runs the five frontier scenes (reference; p_high 1.0 and
# 1.4; R 0.5 and 2) with `crusher run docs/scenes/reference.ini --json`, N
# at a time (xargs -P, default 2), into OUTDIR/json/.  Then
# tools/qemu/count.sh counts instructions per tick on the target (unless
# -s; a candidate that may rescue ticks, without rescue_iters=0, is counted
# again at tick_tol=1e-16, where every tick needs its rescue iterations,
# and that run's worst tick is its worst; then the WCET probe, count.sh -W,
# gives its worst case), and `crusher bench frontier`
# prints the markdown table and writes
# OUTDIR/pareto_tick.svg.  Runs whose JSON exists are not repeated, so an
# interrupted frontier resumes.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=2 skip_qemu=0
while getopts j:s o; do
    case $o in
    j) jobs=$OPTARG ;;
    s) skip_qemu=1 ;;
    *) sed -n '2,22p' "$0" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# -eq 2 ] || { sed -n '2,22p' "$0" >&2; exit 2; }
cand=$1 out=$2
mkdir -p "$out/json" || exit 1
scenes="reference: ph10:ph_high=1.0 ph14:ph_high=1.4 R05:R=0.5 R2:R=2"

# one job line per candidate and scene: "label scene binary args..."
jobs_file=$out/jobs.txt
: > "$jobs_file"
grep -v '^[[:space:]]*#' "$cand" | while read -r label args; do
    [ -n "$label" ] || continue
    case $label in *-f32) bin=$root/build/f32/crusher ;; *) bin=$root/build/crusher ;; esac
    for sc in $scenes; do
        name=${sc%%:*} extra=${sc#*:}
        sets="" rom=""
        for kv in $args $extra; do
            case $kv in
            rom=1) rom="rom" ;;
            rom_modes=*) rom="$rom --modes ${kv#rom_modes=}" ;;
            rom_iters=*) rom="$rom --rom-iters ${kv#rom_iters=}" ;;
            rom_fine=*) rom="$rom --fine ${kv#rom_fine=}" ;;
            rom_richardson=1) rom="$rom --fine-richardson 1" ;; # a flag; "1" pairs it
            rom_fine_max=*) rom="$rom --fine-max-ticks ${kv#rom_fine_max=}" ;;
            rom_fallback=*) rom="$rom --rom-fallback ${kv#rom_fallback=}" ;;
            rom_init=1) rom="$rom --rom-init -" ;;
            *) sets="$sets --set $kv" ;;
            esac
        done
        # the reduced tick's options travel as one word (":"-joined)
        rom=$(printf '%s' "${rom:--}" | tr ' ' ':')
        [ -s "$out/json/$label.$name.json" ] ||
            echo "$label $name $bin $rom$sets" >> "$jobs_file"
    done
done
mkdir -p "$out/rom" || exit 1
# shellcheck disable=SC2016
xargs -r -P "$jobs" -L 1 sh -c '
    label=$1 name=$2 bin=$3 rom=$4; shift 4
    cd "'"$root"'" || exit 1
    t0=$(date +%s%N)
    run=""
    if [ "$rom" != - ]; then
        # rom:--modes:12:--rom-iters:3:--rom-fallback:0 -> the model is
        # trained with --modes and --rom-iters (its certificate calibrated
        # at the count it runs), run with the others (training not timed)
        model="'"$out"'/rom/$label.$name.rom" train="" run="--rom $model"
        set -f
        set -- $(printf "%s" "$rom" | tr ":" " ") -- "$@"
        set +f
        shift
        while [ "$1" != -- ]; do
            case $1 in
            --modes | --fine) train="$train $1 $2" ;;
            --fine-richardson) train="$train $1" ;;
            --fine-max-ticks) train="$train $1 $2" ;;
            --rom-iters) train="$train $1 $2" run="$run $1 $2" ;;
            --rom-init) run="$run $1" ;;
            *) run="$run $1 $2" ;;
            esac
            shift 2
        done
        shift
        "$bin" rom build docs/scenes/reference.ini "$@" $train -o "$model" \
            > /dev/null 2> "'"$out"'/json/$label.$name.err" ||
            echo "frontier: $label $name training failed" >&2
        t0=$(date +%s%N)
    fi
    "$bin" run docs/scenes/reference.ini --set rom=off --json "$@" $run \
        > "'"$out"'/json/$label.$name.json" 2>> "'"$out"'/json/$label.$name.err" ||
        echo "frontier: $label $name failed (see $label.$name.err)" >&2
    echo $(( ($(date +%s%N) - t0) / 1000 )) > "'"$out"'/json/$label.$name.us"
' sh < "$jobs_file"

# RUNS.csv from the JSON lines
field() { sed -n "s/.*\"$1\":\([^,}]*\).*/\1/p" "$2"; }
runs=$out/runs.csv
echo "# label,scene,Q,U,Lf,sL,degraded,not_ok,ms_per_tick" > "$runs"
for f in "$out"/json/*.json; do
    [ -s "$f" ] || continue
    b=$(basename "$f" .json) label=${b%.*} name=${b##*.}
    us=$(cat "$out/json/$b.us" 2>/dev/null || echo 0)
    ticks=$(field ticks "$f")
    # host wall time of the whole run (init included) per tick
    ms=$(awk -v u="$us" -v n="$ticks" 'BEGIN { printf "%.3f", (n > 0 ? u / n / 1000 : 0) }')
    [ "$us" != 0 ] || ms=$(field ms_per_tick "$f") # runs of an older CLI
    [ -n "$ms" ] || ms=0
    echo "$label,$name,$(field M2_Q_out "$f"),$(field M2_mean_speed "$f"),$(field M2_lambda_out_flux "$f"),$(field M2_lambda_out_consistency "$f"),$(field degraded "$f"),$(field not_ok_flow "$f"),$ms" >> "$runs"
done

# One counts.csv line of a reduced candidate: the image's trained model on
# the reference stroke and with the sample jumping between its ends (the
# worst of both), and the WCET probe image.
jfield() { printf '%s\n' "$2" | sed -n "s/.*\"$1\":\([0-9]*\).*/\1/p"; }
count_rom() {
    label=$1 tgt=$2
    shift 2
    keys="" lm=""
    for kv in "$@"; do
        case $kv in
        rom_modes=* | rom_fine=* | rom_richardson=1 | rom_fine_max=*) ;; # the image's model is trained so
        rom_init=1) lm=-R ;; # the loaded-model image
        *) keys="$keys $kv" ;;
        esac
    done
    # shellcheck disable=SC2086
    j=$("$root/tools/qemu/count.sh" $lm "$tgt" ticks=40 $keys) &&
    jj=$("$root/tools/qemu/count.sh" $lm -B "$tgt" ticks=40 $keys jump=1) &&
    jw=$("$root/tools/qemu/count.sh" $lm -W "$tgt" ticks=40 $keys) || {
        echo "frontier: qemu $label failed" >&2; return 0; }
    w=$(jfield tick_worst_insn "$j") wj=$(jfield tick_worst_insn "$jj")
    [ "$wj" -gt "$w" ] && w=$wj
    echo "$label,$tgt,$(jfield init_insn "$j"),$(jfield tick_median_insn "$j"),$w,$(jfield model_bytes "$j"),$(jfield tick_worst_insn "$jw")"
}

# COUNTS.csv: instructions per tick on the target (reference stroke)
counts=$out/counts.csv
[ -s "$counts" ] || echo "# label,target,init,median,worst,model_bytes,wcet" > "$counts"
if [ "$skip_qemu" = 0 ]; then
    grep -v '^[[:space:]]*#' "$cand" | while read -r label args; do
        [ -n "$label" ] && [ "$label" != ref ] || continue
        grep -q "^$label," "$counts" && continue
        case $label in *-f32) tgt=m4f ;; *) tgt=m7 ;; esac
        case " $args " in *" rom=1 "*)
            count_rom "$label" "$tgt" $args >> "$counts"
            continue ;;
        esac
        j=$("$root/tools/qemu/count.sh" "$tgt" ticks=40 $args) || {
            echo "frontier: qemu $label failed" >&2; continue; }
        w=$(echo "$j" | sed -n 's/.*"tick_worst_insn":\([0-9]*\).*/\1/p')
        # with rescue iterations the bound is a tick that needs them all:
        # at tick_tol 1e-16 no tick is within, so every tick does them
        case " $args " in *" rescue_iters=0 "*) ;; *)
            jr=$("$root/tools/qemu/count.sh" -B "$tgt" ticks=40 $args tick_tol=1e-16) || {
                echo "frontier: qemu $label (rescued) failed" >&2; continue; }
            w=$(echo "$jr" | sed -n 's/.*"tick_worst_insn":\([0-9]*\).*/\1/p') ;;
        esac
        # the worst case: the WCET probe image, every tick on its longest
        # path (every rescue and line-search halving, docs/firmware.md)
        jw=$("$root/tools/qemu/count.sh" -W "$tgt" ticks=40 $args) || {
            echo "frontier: qemu $label (WCET probe) failed" >&2; continue; }
        wc=$(echo "$jw" | sed -n 's/.*"tick_worst_insn":\([0-9]*\).*/\1/p')
        echo "$label,$tgt,$(echo "$j" | sed -n 's/.*"init_insn":\([0-9]*\).*/\1/p'),$(echo "$j" | sed -n 's/.*"tick_median_insn":\([0-9]*\).*/\1/p'),$w,$(echo "$j" | sed -n 's/.*"model_bytes":\([0-9]*\).*/\1/p'),$wc" >> "$counts"
    done
fi
"$root/build/crusher" bench frontier "$runs" "$counts" --svg "$out/pareto_tick.svg"
