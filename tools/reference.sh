#!/bin/sh
# reference.sh CLI SEED... - steady solves of random typical scenes
# (`crusher stress --scene-seed K` draws them, docs/reliability.md) at both
# ends of the stroke (p_h = ph_low and ph_high, uniform lambda = h_out),
# with the shipped solver (its default mesh and 48 x 16) and the
# Taylor-Hood reference (TH_MESHES, default 30x6,60x12,120x24), one table
# row per solve: Q_out of each, and the errors of the shipped meshes
# against the finest reference mesh (docs/reference.md).
#   tools/reference.sh build/crusher 0 2 4 6
#   TH_MESHES=60x12,120x24 tools/reference.sh build/crusher 10 12
cli=$1
shift
meshes=${TH_MESHES:-30x6,60x12,120x24}
field() { # field NAME JSON-LINE (the first number or string after "NAME":)
    printf '%s\n' "$2" | sed -n "s/.*\"$1\":\"\{0,1\}\([^,\"}]*\).*/\1/p" | head -n 1
}
rel() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b == "" || b == 0) print "-"; else printf "%+.2f%%", 100 * (a - b) / b }'; }
printf '| seed | p_h | alpha | shipped default | shipped 48x16 |'
echo "$meshes" | tr ',' '\n' | while read -r m; do printf ' TH %s |' "$m"; done
printf ' err default | err 48x16 | TH last two | p_min shipped / TH | TH status |\n'
for seed in "$@"; do
    line=$("$cli" stress --scene-seed "$seed" --strokes 1)
    set_words=$(field set "$line")
    keep=""
    for w in $set_words; do
        case $w in
        R=* | ph_low=* | ph_high=* | t_end=* | lambda_in=*) ;;
        *) keep="$keep --set $w" ;;
        esac
    done
    alpha=$(field alpha_deg "$line")
    for end in ph_low ph_high; do
        ph=$(field "$end" "$line")
        # shellcheck disable=SC2086
        sd=$("$cli" steady $keep --set ph="$ph" --json 2>/dev/null)
        # shellcheck disable=SC2086
        s48=$("$cli" steady $keep --set ph="$ph" --set nx=48 --set ny=16 --json 2>/dev/null)
        # shellcheck disable=SC2086
        th=$("$cli" refsteady $keep --set ph="$ph" --mesh "$meshes" --json 2>/dev/null)
        qd=$(field Q_out "$sd")
        q48=$(field Q_out "$s48")
        row="| $seed | $ph | $alpha | ${qd:--} | ${q48:--} |"
        prev=""
        last=""
        pth=""
        sth=""
        for m in $(echo "$meshes" | tr ',' ' '); do
            l=$(printf '%s\n' "$th" | grep "\"mesh\":\"$m\"")
            q=$(field Q_out "$l")
            row="$row ${q:--} |"
            prev=$last
            last=$q
            pth=$(field p_min "$l")
            sth=$(field status "$l")
        done
        row="$row $(rel "$qd" "$last") | $(rel "$q48" "$last") | $(rel "$prev" "$last") | $(field p_min "$sd") / ${pth:--} | ${sth:--} |"
        echo "$row"
    done
done
