#!/bin/sh
# stress_scene.sh CLI SEED... - run `CLI stress --scene-seed SEED` for each
# seed (make stress calls it through xargs -P).  A process that dies or
# exits with an error is recorded as one JSON line of class "crashed", so
# that every seed leaves exactly one line.  $STRESS_SET, when set, holds
# KEY=V words added as --set to every scene (e.g. "nx=12 ny=8", the
# firmware's mesh; the default is the host's).
cli=$1
shift
extra=""
for w in ${STRESS_SET:-}; do extra="$extra --set $w"; done
for seed in "$@"; do
    # shellcheck disable=SC2086
    "$cli" stress --scene-seed "$seed" $extra
    rc=$?
    if [ "$rc" -ne 0 ]; then
        fam=typical
        [ $((seed % 2)) -eq 1 ] && fam=edges
        echo "{\"seed\":$seed,\"family\":\"$fam\",\"class\":\"crashed\",\"exit\":$rc}"
    fi
done
