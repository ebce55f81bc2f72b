# shellcheck shell=sh
# typical_args.sh - sourced by tools/accuracy_ref.sh, rom_accuracy.sh and
# rom_init_compare.sh (POSIX sh).
#
#   typical_args CLI SEED
#
# prints the `crusher run` words of typical scene SEED (docs/reliability.md):
# the keys of `crusher stress --scene-seed SEED --strokes 3`, after the M_2
# window's start avg_from = t_end / 3 (after the crushing transient), as
# "--set avg_from=A --set KEY=V ...".  Returns 1 when the draw fails.
# The stress run that prints the words runs on the 8 x 4 mesh, which
# only makes it quick (the words are the draw's; its own nx, ny are
# dropped from them).
typical_args() {
    _ta_line=$("$1" stress --scene-seed "$2" --strokes 3 --set nx=8 \
        --set ny=4) || return 1
    _ta_set=$(printf '%s\n' "$_ta_line" |
        sed -n 's/.*"set":"\([^"]*\)".*/\1/p' | sed 's/ nx=8 ny=4$//')
    _ta_t=$(printf '%s\n' "$_ta_set" | tr ' ' '\n' | sed -n 's/^t_end=//p')
    printf -- '--set avg_from=%s' \
        "$(awk -v t="$_ta_t" 'BEGIN { printf "%.10g", t / 3 }')"
    for _ta_w in $_ta_set; do printf ' --set %s' "$_ta_w"; done
    printf '\n'
}
