#!/bin/sh
# defines.sh CC [CPPFLAGS...] - the configuration a library build gets from
# firmware_model/config.h under these flags, as the -D options a client
# needs: -DCM_USE_FLOAT and -DCM_FIRMWARE if set, and the capacities
# CM_MAX_NX, CM_MAX_NY and CM_1D_MAX_N always (so that the client's
# config.h cannot choose others).  Run from the top of the tree.
set -eu
out=$(printf '%s\n' '#include "config.h"' \
    'cm_caps CM_MAX_NX CM_MAX_NY CM_1D_MAX_N' \
    '#ifdef CM_USE_FLOAT' 'cm_flag -DCM_USE_FLOAT' '#endif' \
    '#ifdef CM_FIRMWARE' 'cm_flag -DCM_FIRMWARE' '#endif' |
    "$@" -Ifirmware_model -E -P -x c - | grep '^cm_')
caps=$(printf '%s\n' "$out" | sed -n 's/^cm_caps //p')
flags=$(printf '%s\n' "$out" | sed -n 's/^cm_flag //p' | tr '\n' ' ')
set -- $caps
if [ $# -ne 3 ]; then
    echo "defines.sh: cannot read the capacities from config.h" >&2
    exit 1
fi
for v in "$@"; do
    case $v in
    *[!0-9]*) echo "defines.sh: capacity '$v' is not an integer literal" >&2
              exit 1 ;;
    esac
done
printf '%s-DCM_MAX_NX=%s -DCM_MAX_NY=%s -DCM_1D_MAX_N=%s\n' "$flags" "$1" "$2" "$3"
