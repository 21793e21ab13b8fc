#!/usr/bin/env bash
# scripts/lanes-accuracy.sh [N] [SIZE]: every example scene (and the built-in default) rendered
# with --lanes auto and --lanes off by target/release/whitted, compared by examples/compare
# (PSNR, worst pixel in 8-bit steps); and auto against portable, which must be the same bytes.
# Also the share of samples the lanes gave and the share they left to f64 (--stats-json).
set -euo pipefail
n=${1:-2}
size=${2:-500x500}
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/target/release/whitted"
compare="$root/target/release/examples/compare"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenes=(default "$root"/assets/scenes/*.ron)
printf '%-18s %9s %6s %8s %8s %s\n' scene psnr_dB worst lanes% redone% portable
for scene in "${scenes[@]}"; do
    name=$(basename "$scene" .ron)
    args=("$n" --size "$size")
    [ "$scene" = default ] || args+=(--scene "$scene")
    # An animated scene renders its frame 0.
    grep -q "animation" "$scene" 2>/dev/null && args+=(--frame 0)
    for lanes in auto off portable; do
        "$bin" "${args[@]}" --lanes "$lanes" -o "$work/$lanes.png" \
            --stats-json "$work/$lanes.json" >/dev/null 2>&1
    done
    line=$("$compare" "$work/auto.png" "$work/off.png" | head -1)
    psnr=$(sed -E 's/.*psnr ([^ ]+) dB.*/\1/' <<<"$line")
    worst=$(sed -E 's/.*max ([^ ]+) .*/\1/' <<<"$line")
    worst=$(awk -v m="$worst" 'BEGIN { printf "%d", m * 255 + 0.5 }')
    read -r given redone primary < <(python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
print(d['lane_samples'], d['lane_samples_redone'], d['primary'])" "$work/auto.json")
    share=$(awk -v a="$given" -v p="$primary" 'BEGIN { printf "%.1f", 100 * a / p }')
    again=$(awk -v a="$redone" -v p="$primary" 'BEGIN { printf "%.2f", 100 * a / p }')
    same=$(cmp -s "$work/auto.png" "$work/portable.png" && echo same || echo DIFFERS)
    printf '%-18s %9s %6s %8s %8s %s\n' "$name" "$psnr" "$worst" "$share" "$again" "$same"
done
