#!/usr/bin/env bash
# What each feature of the default scene costs: the scene with one feature removed at a time
# (fog, the spotlight, refraction, transparency, reflection), rendered at 1000x1000 with 2x2
# samples on 2 threads, in interleaved rounds (one render of each variant per round). Prints
# per variant the median and range of its per-round ratio to the full scene, by the render time
# whitted reports and by the process's CPU time, and its rays and shape tests per ray.
#   scripts/feature-cost.sh [ROUNDS] [BINARY]      (defaults: 7, target/release/whitted)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-7}
bin=${2:-target/release/whitted}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
src=assets/scenes/default.ron
cp "$src" "$tmp/full.ron"
grep -v '^ *fog:' "$src" >"$tmp/no-fog.ron"
grep -v 'Spot(' "$src" >"$tmp/no-spotlight.ron"
sed 's/refractivity: [0-9.]*/refractivity: 0/' "$src" >"$tmp/no-refraction.ron"
sed 's/transparency: [0-9.]*/transparency: 0/' "$src" >"$tmp/no-transparency.ron"
sed 's/reflectivity: [0-9.]*/reflectivity: 0/' "$src" >"$tmp/no-reflection.ron"
variants="full no-fog no-spotlight no-refraction no-transparency no-reflection"
for v in $variants; do
    cmp -s "$src" "$tmp/$v.ron" && [ "$v" != full ] && { echo "$v: the edit changed nothing" >&2; exit 1; }
done
for r in $(seq "$rounds"); do
    for v in $variants; do
        /usr/bin/time -f '%U %S' -o "$tmp/cpu" "$bin" 2 --scene "$tmp/$v.ron" --threads 2 \
            -o "$tmp/$v.png" --stats-json "$tmp/$v.json" 2>/dev/null >"$tmp/out"
        echo "$r $v $(sed -n 's/.* in \([0-9.]*\) s:.*/\1/p' "$tmp/out") $(awk '{print $1 + $2}' "$tmp/cpu")"
    done
done >"$tmp/runs"
for v in $variants; do
    rays=$(sed -n 's/.*"total_rays": \([0-9]*\).*/\1/p' "$tmp/$v.json")
    tests=$(sed -n 's/.*"intersection_tests": \([0-9]*\).*/\1/p' "$tmp/$v.json")
    awk -v v="$v" -v rays="$rays" -v tests="$tests" '
    function med(a, n,   i, j, t) {
        for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
        return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
    }
    $2 == "full" { fw[$1] = $3; fc[$1] = $4 }
    $2 == v { w[$1] = $3; c[$1] = $4 }
    END {
        n = 0
        for (r in w) { n++; rw[n] = w[r] / fw[r]; rc[n] = c[r] / fc[r] }
        mw = med(rw, n); mc = med(rc, n)
        printf "%-16s wall %.2f (%.2f-%.2f)  CPU %.2f (%.2f-%.2f)  %.2f M rays, %.2f tests per ray\n",
            v, mw, rw[1], rw[n], mc, rc[1], rc[n], rays / 1e6, tests / rays
    }' "$tmp/runs"
done
