#!/bin/sh
# count.sh - instructions per tick of the soft sensor on a Cortex-M,
# counted under QEMU: prints the image's JSON line, one per target.
#
#   tools/qemu/count.sh [-v] [-B] [-W] [-R] [-c NXxNY] [-t SECONDS] TARGET [key=value ...]
#
#   TARGET   m7  (Cortex-M7, double, QEMU board mps2-an500)
#            m4f (Cortex-M4F, float, QEMU board mps2-an386)
#            all (both)
#   key=value  run options of the image (tools/qemu/qemu_main.c): ticks=,
#            nx=, ny=, newton_iters=, ph_low=, ph_high=, R=, dt=, tol=, ...
#   -c NXxNY capacity the image is built for (CM_MAX_NX x CM_MAX_NY);
#            default: the nx= and ny= given, else the firmware's (config.h)
#   -t SEC   timeout of one QEMU run (default 300 s)
#   -v       print the image's whole output (human lines too)
#   -B       do not build (the caller has built the image: make qemu)
#   -W       the WCET probe image (build/qemu/NXxNY-wcet/, config.h
#            CM_FLOW_WCET_PROBE): every tick refuses its line-search trials
#            while its halvings last and, at tick_tol=1e-16 (added unless
#            given), does every rescue: the longest path of a tick
#   -R       the loaded-model image (build/qemu/NXxNY-rom/, config.h
#            CM_FULL_ORDER 0): no full-order solver, init from the trained
#            reference model, linked into 128 KiB of RAM (Makefile QEMU_RAM)
#
# Builds the image with `make qemu-images` (into build/qemu/NXxNY/) and
# installs QEMU as `make qemu` does, unless -B.  Exit status: 0 if every run succeeded, else that of the failing run
# (124: timed out).  The counts are deterministic: the same build and
# options give the same numbers.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
verbose=0 build=1 cap="" tmo=300 probe=0 romonly=0
usage() { sed -n '2,28p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while getopts vBWRc:t: o; do
    case $o in
    v) verbose=1 ;;
    B) build=0 ;;
    W) probe=1 ;;
    R) romonly=1 ;;
    c) cap=$OPTARG ;;
    t) tmo=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || usage
case $1 in
m7 | m4f) targets=$1 ;;
all) targets="m7 m4f" ;;
*) usage ;;
esac
shift
args="$*"
if [ $probe = 1 ]; then
    case " $args " in *" tick_tol="*) ;; *) args="$args tick_tol=1e-16" ;; esac
fi

# Capacity from the options unless given: the smallest image that holds
# the mesh, so its .bss is that candidate's RAM.
nx="" ny=""
for a in "$@"; do
    case $a in
    nx=*) nx=${a#nx=} ;;
    ny=*) ny=${a#ny=} ;;
    esac
done
if [ -z "$cap" ]; then
    # the firmware capacity of config.h (CM_FIRMWARE), as the Makefile reads it
    fw=$(printf 'CM_MAX_NX CM_MAX_NY\n' |
        ${CC:-cc} -E -P -DCM_FIRMWARE -imacros "$root/firmware_model/config.h" - 2>/dev/null |
        grep -E '^[[:space:]]*[0-9]+[[:space:]]+[0-9]+[[:space:]]*$' | tail -n 1)
    fw=$(echo $fw)
    fnx=${fw% *} fny=${fw#* }
    cap="${nx:-$fnx}x${ny:-$fny}"
fi
case $cap in
*[!0-9x]* | *x*x*) bad=1 ;;
[0-9]*x[0-9]*) bad=0 ;;
*) bad=1 ;;
esac
[ $bad = 0 ] || { echo "count.sh: bad capacity '$cap' (NXxNY)" >&2; exit 2; }
cnx=${cap%x*} cny=${cap#*x}

if [ $build = 1 ]; then
    make -s --no-print-directory -C "$root" qemu-images qemu-tools \
        QEMU_NX="$cnx" QEMU_NY="$cny" QEMU_TARGETS="$targets" \
        QEMU_PROBE=$probe QEMU_ROMONLY=$romonly >&2 || exit 1
fi
command -v qemu-system-arm >/dev/null 2>&1 || {
    echo "count.sh: qemu-system-arm not found (make qemu installs it as root," \
        "or: sudo apt-get install -y --no-install-recommends" \
        "qemu-system-arm)" >&2
    exit 1
}

status=0
for t in $targets; do
    case $t in
    m7) board=mps2-an500 ;;
    m4f) board=mps2-an386 ;;
    esac
    dir=$cap
    [ $probe = 0 ] || dir=$cap-wcet
    [ $romonly = 0 ] || dir=$dir-rom
    elf="$root/build/qemu/$dir/$t/crusher_qemu.elf"
    [ -f "$elf" ] || { echo "count.sh: $elf not built" >&2; exit 1; }
    # -icount shift=0: one instruction per ns of virtual time, which the
    # image's timer counts; semihosting carries its output, options and
    # exit status; timeout guards against a hung image.
    out=$(timeout "$tmo" qemu-system-arm -M "$board" -nographic -monitor none \
        -semihosting-config enable=on,target=native -icount shift=0 \
        -kernel "$elf" -append "$args" </dev/null 2>&1)
    rc=$?
    # the image knows its .bss; text and data come from arm-none-eabi-size
    extra=$(arm-none-eabi-size "$elf" |
        awk 'NR == 2 { printf "\"text\":%s,\"data\":%s,", $1, $2 }')
    extra="$extra\"board\":\"$board\""
    out=$(printf '%s\n' "$out" | sed "/^{/s/}\$/,$extra}/")
    if [ $verbose = 1 ]; then
        printf '%s\n' "$out"
    else
        printf '%s\n' "$out" | grep '^{'
    fi
    if [ $rc = 124 ]; then
        echo "count.sh: $t: QEMU timed out after $tmo s" >&2
        printf '{"target":"%s","status":"timeout"}\n' "$t"
    elif [ $rc != 0 ] && [ $verbose = 0 ]; then
        printf '%s\n' "$out" | grep -v '^{' >&2
    fi
    [ $rc = 0 ] || status=$rc
done
exit $status
