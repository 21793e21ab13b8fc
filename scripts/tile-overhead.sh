#!/usr/bin/env bash
# scripts/tile-overhead.sh ROUNDS K [WHITTED_ARGS...]: what splitting a frame into K tiles costs.
#
# Each round times, interleaved (whole first in odd rounds, tiles first in even ones):
#   whole: one process of K threads renders the image (`--threads K -o whole.png`);
#   tiles: K processes of one thread each render one of K column strips (`--crop-window
#          i/K,(i+1)/K,0,1`), started together, then `whitted assemble` joins them.
# Wall time of each, from the start of the first process to the end of the last, and with the
# assembly after it; prints each round's ratios to the whole render and their medians, and checks
# every round that the assembled file is the whole render's, byte for byte.
#
# Example: scripts/tile-overhead.sh 9 2 2 --size 1000x1000
set -euo pipefail
rounds=${1:?usage: tile-overhead.sh ROUNDS K [WHITTED_ARGS...]}
k=${2:?usage: tile-overhead.sh ROUNDS K [WHITTED_ARGS...]}
shift 2
root="$(cd "$(dirname "$0")/.." && pwd)"
bin=${WHITTED:-$root/target/release/whitted}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }

whole() {
    local t0; t0=$(now)
    "$bin" "$@" --threads "$k" -o "$work/whole.png" >/dev/null 2>&1
    python3 -c "print($(now) - $t0)"
}

tiles() {
    local t0 pids=() i
    t0=$(now)
    for ((i = 0; i < k; i++)); do
        "$bin" "$@" --threads 1 --crop-window "$i/$k,$((i + 1))/$k,0,1" \
            -o "$work/tile-$i.png" >/dev/null 2>&1 &
        pids+=($!)
    done
    for pid in "${pids[@]}"; do wait "$pid"; done
    local t1; t1=$(now)
    "$bin" assemble -o "$work/assembled.png" "$work"/tile-*.png 2>/dev/null
    python3 -c "print($t1 - $t0, $(now) - $t0)"
}

ratios=() assembled=()
for ((r = 1; r <= rounds; r++)); do
    if ((r % 2)); then w=$(whole "$@"); t=$(tiles "$@"); else t=$(tiles "$@"); w=$(whole "$@"); fi
    cmp -s "$work/whole.png" "$work/assembled.png" || { echo "round $r: assembled differs"; exit 1; }
    read -r rendered joined <<<"$t"
    ratio=$(python3 -c "print(f'{$rendered / $w:.3f}')")
    with=$(python3 -c "print(f'{$joined / $w:.3f}')")
    echo "round $r: whole ${w:0:6} s; $k tiles ${rendered:0:6} s, assembled ${joined:0:6} s; tiles/whole $ratio, with assembly $with"
    ratios+=("$ratio") assembled+=("$with")
done
python3 -c "
import statistics as s
r = [${ratios[*]/%/,}]; a = [${assembled[*]/%/,}]
print(f'K = $k, {len(r)} rounds: median tiles/whole {s.median(r):.3f} (range {min(r):.3f}-{max(r):.3f}); with assembly {s.median(a):.3f} (range {min(a):.3f}-{max(a):.3f})')"
