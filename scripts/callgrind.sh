#!/usr/bin/env bash
# scripts/callgrind.sh BIN [ARGS...]: instructions (callgrind's total Ir) of one headless render,
# one thread, on the default scene and on assets/scenes/glass.ron: counts that machine load
# cannot move, for comparing two builds. Default args: 4 --size 150x150.
set -euo pipefail
bin=${1:?usage: callgrind.sh BIN [ARGS...]}
shift
args=("$@")
[ ${#args[@]} = 0 ] && args=(4 --size 150x150)
root="$(cd "$(dirname "$0")/.." && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for scene in default "$root/assets/scenes/glass.ron"; do
    scene_args=()
    [ "$scene" != default ] && scene_args=(--scene "$scene")
    valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" \
        "$bin" "${args[@]}" "${scene_args[@]}" --threads 1 -o "$work/x.png" >/dev/null 2>"$work/err"
    ir=$(grep -E "^(summary|totals):" "$work/cg.out" | head -1 | awk '{print $2}')
    echo "$(basename "$scene" .ron) ${args[*]}: $ir instructions"
done
