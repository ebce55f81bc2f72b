#!/bin/sh
# stress_scene.sh CLI SEED... - run `CLI stress --scene-seed SEED` for each
# seed (make stress calls it through xargs -P).  A process that dies or
# exits with an error is recorded as one JSON line of class "crashed", so
# that every seed leaves exactly one line.
cli=$1
shift
for seed in "$@"; do
    "$cli" stress --scene-seed "$seed"
    rc=$?
    if [ "$rc" -ne 0 ]; then
        fam=typical
        [ $((seed % 2)) -eq 1 ] && fam=edges
        echo "{\"seed\":$seed,\"family\":\"$fam\",\"class\":\"crashed\",\"exit\":$rc}"
    fi
done
