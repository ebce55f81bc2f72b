#!/bin/sh
# accuracy_ref_summary.sh FILE - the table of tools/accuracy_ref.sh's lines:
# per output (M2 Q_out, M(|u|), flux-weighted lambda_out) and for the worst
# of the three, the median, 90th percentile and largest |error| over the
# scenes that both runs ran, the count within 2 % and 5 %, and the scenes
# refused, whose reference failed, not trained, or in tension (either run).
#   tools/accuracy_ref_summary.sh docs/accuracy_ref_100.txt
[ $# -eq 1 ] || { sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
awk '
function abs(x) { return x < 0 ? -x : x }
function sortv(a, n,   i, j, t) {
    for (i = 2; i <= n; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
}
function pct(a, n, q,   k) { k = int(q * n + 0.999999); if (k < 1) k = 1; if (k > n) k = n; return a[k] }
function row(name, a, n,   i, c2, c5) {
    c2 = 0; c5 = 0
    for (i = 1; i <= n; i++) { c2 += a[i] <= 2; c5 += a[i] <= 5 }
    sortv(a, n)
    printf "| %s | %d | %.2f %% | %.2f %% | %.2f %% | %d | %d |\n", name, n, pct(a, n, 0.5), pct(a, n, 0.9), a[n], c2, c5
}
$2 == "refused" { refused = refused " " $1; next }
$2 == "ref_failed" { failed = failed " " $1; next }
$2 == "untrained" { untrained = untrained " " $1; next }
$2 == "ok" {
    n++
    q[n] = abs($3); u[n] = abs($4); f[n] = abs($5)
    w[n] = q[n]; if (u[n] > w[n]) w[n] = u[n]; if (f[n] > w[n]) w[n] = f[n]
    if ($6 > 0 || $7 > 0) tension = tension " " $1 "(" $6 "/" $7 ")"
}
END {
    print "| output | scenes | median | 90th percentile | largest | within 2 % | within 5 % |"
    print "|---|---|---|---|---|---|---|"
    row("M2 Q_out", q, n); row("M2 M(|u|)", u, n); row("M2 lambda_out flux", f, n); row("worst of the three", w, n)
    print ""
    print "refused by the shipped init:" (refused == "" ? " none" : refused)
    print "reference failed:" (failed == "" ? " none" : failed)
    if (untrained != "") print "not trained (the reduced tick, -r):" untrained
    print "ticks in tension, shipped/reference:" (tension == "" ? " none" : tension)
}' "$1"
