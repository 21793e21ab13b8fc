#!/usr/bin/env bash
# whitted against POV-Ray on the default scene, 1000x1000, 2x2 samples, in interleaved rounds
# (whitted on 2 threads, whitted on 1, POV-Ray's built-in julia, POV-Ray's exact Julia set), so
# that a slow spell of a shared machine falls on all of them alike. Per run: the time the
# program reports (whitted's render time, POV-Ray's trace time) and the process's CPU time.
#   scripts/povray-ratio.sh [ROUNDS] [BINARY]      (defaults: 9, target/release/whitted)
# Prints one line per round, then the medians and ranges of the per-round ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-9}
bin=${2:-target/release/whitted}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run_whitted() {
    /usr/bin/time -f '%U %S' -o "$tmp/cpu" "$bin" 2 --threads "$1" -o "$tmp/w.png" 2>/dev/null >"$tmp/out"
    echo "$(sed -n 's/.* in \([0-9.]*\) s:.*/\1/p' "$tmp/out") $(awk '{print $1 + $2}' "$tmp/cpu")"
}
run_povray() {
    /usr/bin/time -f '%U %S' -o "$tmp/cpu" povray +Iassets/povray/default.pov +O"$tmp/p.png" \
        +W1000 +H1000 +AM1 +A0.0 +R2 -J +WT2 -D Display_Gamma=1 File_Gamma=1 \
        Declare=Julia_Builtin="$1" >"$tmp/out" 2>&1
    echo "$(sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p' "$tmp/out") $(awk '{print $1 + $2}' "$tmp/cpu")"
}
echo "round: whitted 2 threads, 1 thread, POV-Ray built-in julia, exact Julia (each: wall s, CPU s); load"
for r in $(seq "$rounds"); do
    echo "$r $(run_whitted 2) $(run_whitted 1) $(run_povray 1) $(run_povray 0) $(cut -d' ' -f1 /proc/loadavg)"
done | tee "$tmp/rounds"
# Columns: round, then wall and CPU of each run in that order, then the load.
awk '
function report(label, col_a, col_b,   i, n, v, lo, hi, med, j, t) {
    n = 0
    for (i = 1; i <= NR; i++) v[++n] = row[i, col_a] / row[i, col_b]
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
    med = n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
    printf "%-46s median %6.2f, range %.2f-%.2f\n", label, med, v[1], v[n]
}
{ for (k = 1; k <= NF; k++) row[NR, k] = $k }
END {
    report("POV-Ray built-in julia / whitted, wall", 6, 2)
    report("POV-Ray built-in julia / whitted, CPU", 7, 3)
    report("POV-Ray exact Julia / whitted, wall", 8, 2)
    report("POV-Ray exact Julia / whitted, CPU", 9, 3)
    report("whitted 1 thread / 2 threads, wall", 4, 2)
    report("whitted 1 thread / 2 threads, CPU", 5, 3)
}' "$tmp/rounds"
