# stack_depth.awk - worst-case stack depth of a call tree from GCC's
# -fcallgraph-info=su files (.ci, VCG format).  Host build tool.
#   awk -v root=cm_model_step -f tools/stack_depth.awk build/firmware/m7/*.ci
# Prints the deepest path below `root` with each frame's static size.
# Functions without a size (libm, libgcc) count 0 and are marked '?'.
# The firmware has no recursion (clang-tidy misc-no-recursion), so the
# graph is acyclic; a depth bound of 64 guards against surprises.
/^node:/ {
    t = $0; sub(/.*title: "/, "", t); sub(/".*/, "", t)
    if (match($0, /[0-9]+ bytes \((static|dynamic|dynamic,bounded)\)/)) {
        s = substr($0, RSTART, RLENGTH); split(s, a, " ")
        size[t] = a[1] + 0; kind[t] = a[3]
    }
}
/^edge:/ {
    s = $0; sub(/.*sourcename: "/, "", s); sub(/".*/, "", s)
    d = $0; sub(/.*targetname: "/, "", d); sub(/".*/, "", d)
    key = s SUBSEP d
    if (!(key in seen)) { seen[key] = 1; kids[s] = kids[s] " " d }
}
function depth(f, lvl,    n, k, i, best, c, v) {
    if (lvl > 64) return 0
    if (f in memo) return memo[f]
    best = 0; nxt[f] = ""
    n = split(kids[f], k, " ")
    for (i = 1; i <= n; i++) {
        v = depth(k[i], lvl + 1)
        if (v > best) { best = v; nxt[f] = k[i] }
    }
    memo[f] = size[f] + best
    return memo[f]
}
END {
    total = depth(root, 0)
    printf "worst stack below %s: %d bytes\n", root, total
    f = root
    for (i = 0; i < 64 && f != ""; i++) {
        tag = (f in size) ? sprintf("%6d", size[f]) : "     ?"
        if (kind[f] != "" && kind[f] != "(static)") tag = tag " " kind[f]
        printf "  %s  %s\n", tag, f
        f = nxt[f]
    }
}
