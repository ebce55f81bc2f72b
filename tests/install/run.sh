#!/bin/sh
# run.sh - the installed-tree tests (`make install-test`, .ci/run).
#
#   tests/install/run.sh WORK ROOT PREFIX
#
# `make install DESTDIR=ROOT PREFIX=PREFIX` has run.  This builds the
# clients against ROOT/PREFIX only (pkg-config with PKG_CONFIG_SYSROOT_DIR,
# CMake with CMAKE_PREFIX_PATH): the C client via crusher.pc and
# crusher-fw.pc, the C++ client and the C client via find_package(crusher);
# runs them; compares every per-tick CSV with `crusher run --trace ...
# --csv` byte for byte; checks that a client of another configuration
# fails to link (and that a forged configuration symbol gets CM_ERR_ABI);
# and, when `make firmware` was run and arm-none-eabi-gcc is present,
# links the example firmware through crusher-cortex-m7.pc / -m4f.pc.
# Environment: CC, CXX, CLI (the crusher program), ARM_CC.
set -eu
work=$1 root=$2 prefix=$3
src=$(cd "$(dirname "$0")" && pwd)
CC=${CC:-cc} CXX=${CXX:-c++} CLI=${CLI:-build/crusher}
ARM_CC=${ARM_CC:-arm-none-eabi-gcc}
CLI=$(cd "$(dirname "$CLI")" && pwd)/$(basename "$CLI")
mkdir -p "$work"
work=$(cd "$work" && pwd)

PKG_CONFIG_LIBDIR=$root$prefix/lib/pkgconfig
PKG_CONFIG_SYSROOT_DIR=$root
export PKG_CONFIG_LIBDIR PKG_CONFIG_SYSROOT_DIR
unset PKG_CONFIG_PATH || true

fails=0
say() { printf 'install-test: %s\n' "$*"; }
fail() { say "FAIL: $*"; fails=$((fails + 1)); }
warn="-std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wvla -Werror"

# ---- the installed tree ----------------------------------------------------
for f in include/crusher/crusher.h include/crusher/config.h \
         include/crusher/hal.h lib/libcrusher.a lib/libcrusher-fw.a \
         lib/pkgconfig/crusher.pc lib/pkgconfig/crusher-fw.pc \
         lib/cmake/crusher/crusherConfig.cmake; do
    [ -f "$root$prefix/$f" ] || fail "not installed: $prefix/$f"
done
say "crusher.pc Cflags: $(pkg-config --cflags crusher)"
say "crusher-fw.pc Cflags: $(pkg-config --cflags crusher-fw)"

# ---- the reference: crusher run on the clients' traces ----------------------
# (the traces are written by the client; run it once to get them)
# The clients run the library's defaults, the firmware's mesh (config.h
# CM_FLOW_DEFAULT_NX x NY); crusher run's default is the host's 48 x 32.
cli_run() { # trace csv
    "$CLI" run --trace "$1" --set rom=off --set nx=12 --set ny=8 --csv "$2" > /dev/null 2>&1 ||
        fail "crusher run --trace $1"
}

compare() { # what file reference
    if cmp -s "$2" "$3"; then
        say "$1: identical to crusher run ($(($(wc -l < "$2") - 1)) ticks)"
    else
        fail "$1: $2 differs from $3"
        diff "$2" "$3" | head -n 6 || true
    fi
}

# hold.csv against a run on the held trace: the same except the status
# column (CM_STEP_HELD = 3 where crusher run saw a good sample, 0).
compare_hold() { # file reference
    awk -F, 'BEGIN { OFS = "," } NR > 1 && $4 == 3 { $4 = 0 } { print }' \
        "$1" > "$1.as_ok"
    compare "hold mode (status HELD -> OK)" "$1.as_ok" "$2"
}

check_client() { # name outdir
    out=$2
    cli_run "$out/trace_a.csv" "$out/cli_a.csv"
    cli_run "$out/trace_b.csv" "$out/cli_b.csv"
    compare "$1 instance a" "$out/a.csv" "$out/cli_a.csv"
    compare "$1 instance b" "$out/b.csv" "$out/cli_b.csv"
    cli_run "$out/trace_loop.csv" "$out/cli_loop.csv"
    compare "$1 custom HAL tick loop" "$out/loop.csv" "$out/cli_loop.csv"
    if [ -f "$out/reinit.csv" ]; then
        head -n 21 "$out/cli_a.csv" > "$out/cli_a20.csv"
        compare "$1 re-initialised model" "$out/reinit.csv" "$out/cli_a20.csv"
    fi
    if [ -f "$out/hold.csv" ]; then
        cli_run "$out/trace_hold.csv" "$out/cli_hold.csv"
        compare_hold "$out/hold.csv" "$out/cli_hold.csv"
    fi
}

run_client() { # name program
    out=$work/out_$1
    rm -rf "$out"
    mkdir -p "$out"
    if "$2" "$out" > "$out/stdout.txt" 2>&1; then
        sed 's/^/    /' "$out/stdout.txt"
        check_client "$1" "$out"
    else
        cat "$out/stdout.txt"
        fail "$1 exited with an error"
    fi
}

# ---- C client through pkg-config ------------------------------------------
for pc in crusher crusher-fw; do
    # shellcheck disable=SC2046
    if $CC $warn $(pkg-config --cflags $pc) -o "$work/client_$pc" \
        "$src/client.c" $(pkg-config --libs $pc); then
        run_client "c_$pc" "$work/client_$pc"
    else
        fail "the C client does not build with $pc.pc"
    fi
done

# ---- C++ and C clients through CMake -------------------------------------------
if cmake -S "$src" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$root$prefix" \
        -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX" \
        -DCMAKE_BUILD_TYPE=Release > "$work/cmake.log" 2>&1 &&
    cmake --build "$work/cmake" -j 2 >> "$work/cmake.log" 2>&1; then
    run_client cpp "$work/cmake/client_cpp"
    run_client cpp_fw "$work/cmake/client_cpp_fw"
    run_client c_cmake "$work/cmake/client_c_cmake"
else
    tail -n 30 "$work/cmake.log"
    fail "the CMake clients do not build"
fi

# ---- ABI: other configurations must not link ----------------------------------
inc="-I$root$prefix/include/crusher"
lib="-L$root$prefix/lib"
must_not_link() { # what symbol flags...
    what=$1 sym=$2
    shift 2
    # shellcheck disable=SC2068
    if $CC $warn "$@" -o "$work/abi_bad" "$src/abi_client.c" \
        > "$work/abi.log" 2>&1; then
        fail "$what: linked (it must not)"
    elif grep -q "$sym" "$work/abi.log"; then
        say "$what: refused at link time (undefined $sym)"
    else
        cat "$work/abi.log"
        fail "$what: failed, but not on $sym"
    fi
}
# the configurations of the two host libraries, from their .pc files
host_cf=$(pkg-config --cflags crusher)
fw_cf=$(pkg-config --cflags crusher-fw)
def() { # name cflags: the value of -Dname=...
    printf '%s\n' "$2" | tr ' ' '\n' | sed -n "s/^-D$1=//p"
}
# the ABI version of the installed header
abi_v=$(sed -n 's/^#define CM_ABI_VERSION \([0-9]*\).*/\1/p' \
    "$root$prefix/include/crusher/crusher.h" "$root$prefix/include/crusher.h" 2>/dev/null | head -n 1)
sym() { # prec cflags: the configuration symbol of those flags
    printf 'cm_abi_%s_%sx%s_n%s_v%s' "$1" "$(def CM_MAX_NX "$2")" \
        "$(def CM_MAX_NY "$2")" "$(def CM_1D_MAX_N "$2")" "$abi_v"
}
case $host_cf in
*-DCM_USE_FLOAT*) prec=float other=double
    other_cf=$(printf '%s' "$host_cf" | sed 's/-DCM_USE_FLOAT//') ;;
*) prec=double other=float other_cf="$host_cf -DCM_USE_FLOAT" ;;
esac
fw_only=$(printf '%s' "$fw_cf" | sed 's/-DCM_MAX_[^ ]*//g; s/-DCM_1D_MAX_N=[^ ]*//g')
must_not_link "firmware capacities (-DCM_FIRMWARE) against libcrusher.a" \
    "$(sym $prec "$fw_cf")" $fw_only $lib -lcrusher -lm
must_not_link "$other client against the $prec libcrusher.a" \
    "$(sym $other "$host_cf")" $other_cf $lib -lcrusher -lm
must_not_link "crusher-fw.pc's flags against libcrusher.a" \
    "$(sym $prec "$fw_cf")" $fw_cf $lib -lcrusher -lm
must_not_link "crusher.pc's flags against libcrusher-fw.a" \
    "$(sym $prec "$host_cf")" $host_cf $lib -lcrusher-fw -lm
if $CC $warn $(pkg-config --cflags crusher) -o "$work/abi_ok" \
    "$src/abi_client.c" $(pkg-config --libs crusher) && "$work/abi_ok"; then
    say "matched client: links and initialises"
else
    fail "matched abi_client"
fi
forged_cf=$(printf '%s' "$host_cf" | sed 's/-DCM_MAX_NX=[0-9]*/-DCM_MAX_NX=64/')
if $CC $warn $forged_cf -DFORGE -o "$work/abi_forged" \
    "$src/abi_client.c" $lib -lcrusher -lm && "$work/abi_forged"; then
    say "forged configuration symbol: CM_ERR_ABI, model untouched"
else
    fail "forged abi_client"
fi

# ---- Cortex-M archives, when make firmware built them -------------------------
for t in cortex-m7 cortex-m4f; do
    pc=crusher-$t
    if ! pkg-config --exists $pc; then
        say "$pc: not installed (run make firmware before make install)"
        continue
    fi
    if ! command -v "$ARM_CC" > /dev/null 2>&1; then
        say "$pc: installed; $ARM_CC not found, link not tried"
        continue
    fi
    # shellcheck disable=SC2046
    if "$ARM_CC" -std=c11 -Wall -Wextra -Werror $(pkg-config --cflags $pc) \
        -specs=nosys.specs -o "$work/fw_$t.elf" \
        "$src/../../firmware_model/example/firmware_main.c" \
        "$src/../../hal/cortex_m/hal_cortex_m.c" \
        $(pkg-config --libs $pc) > "$work/arm.log" 2>&1; then
        say "$pc: the example firmware links"
    else
        cat "$work/arm.log"
        fail "$pc: the example firmware does not link"
    fi
done
if pkg-config --exists crusher-cortex-m7 crusher-cortex-m4f &&
    command -v "$ARM_CC" > /dev/null 2>&1; then
    # float client flags against the double M7 archive (same CPU flags)
    m7lib=$(pkg-config --libs crusher-cortex-m7)
    if "$ARM_CC" -std=c11 $(pkg-config --cflags crusher-cortex-m7) \
        -DCM_USE_FLOAT -specs=nosys.specs -o "$work/fw_bad.elf" \
        "$src/../../firmware_model/example/firmware_main.c" \
        "$src/../../hal/cortex_m/hal_cortex_m.c" $m7lib \
        > "$work/arm.log" 2>&1; then
        fail "a float client linked against the double Cortex-M7 archive"
    elif grep -q "$(sym float "$(pkg-config --cflags crusher-cortex-m7)")" \
        "$work/arm.log"; then
        say "float client against the Cortex-M7 archive: refused at link time"
    else
        cat "$work/arm.log"
        fail "Cortex-M mismatch failed, but not on the ABI symbol"
    fi
fi

if [ "$fails" -ne 0 ]; then
    say "$fails FAILURE(S)"
    exit 1
fi
say "all passed"
