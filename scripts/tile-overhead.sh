#!/usr/bin/env bash
# scripts/tile-overhead.sh ROUNDS K [WHITTED_ARGS...]: what splitting a frame into K tiles costs.
#
# Each round times, interleaved (whole first in odd rounds, tiles first in even ones):
#   whole: one process of K threads renders the image (`--threads K -o whole.png`);
#   tiles: K processes of one thread each render one of K column strips (`--crop-window
#          i/K,(i+1)/K,0,1`), started together, then `whitted assemble` joins them. With
#          TILES=T in the environment, T strips, K of them rendering at any time (as a job
#          runner would hand them out): more strips even out strips of unequal cost.
# Wall time of each, from the start of the first process to the end of the last, and with the
# assembly after it; CPU time (user + system, all processes: what the tiles' own overheads cost,
# apart from how evenly the image splits). Prints each round's ratios to the whole render and their
# medians, and checks every round that the assembled file is the whole render's, byte for byte.
#
# Example: scripts/tile-overhead.sh 9 2 2 --size 1000x1000
#          TILES=8 scripts/tile-overhead.sh 9 2 2 --size 1000x1000
set -euo pipefail
rounds=${1:?usage: tile-overhead.sh ROUNDS K [WHITTED_ARGS...]}
k=${2:?usage: tile-overhead.sh ROUNDS K [WHITTED_ARGS...]}
shift 2
root="$(cd "$(dirname "$0")/.." && pwd)"
bin=${WHITTED:-$root/target/release/whitted}
strips=${TILES:-$k}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }

# Runs a command under /usr/bin/time, appending its user + system seconds to the file $1.
cpu() {
    local out=$1
    shift
    /usr/bin/time -a -o "$out" -f "%U %S" "$@"
}

# The sum of the CPU seconds in a file cpu() wrote.
cpu_sum() { awk '{ s += $1 + $2 } END { print s }' "$1"; }

whole() {
    local t0; t0=$(now)
    : >"$work/whole.cpu"
    cpu "$work/whole.cpu" "$bin" "$@" --threads "$k" -o "$work/whole.png" >/dev/null 2>&1
    python3 -c "print($(now) - $t0, $(cpu_sum "$work/whole.cpu"))"
}

tiles() {
    local t0 i
    t0=$(now)
    : >"$work/tiles.cpu"
    rm -f "$work"/tile-*.png
    for ((i = 0; i < strips; i++)); do
        while (($(jobs -rp | wc -l) >= k)); do wait -n; done
        cpu "$work/tiles.cpu" "$bin" "$@" --threads 1 \
            --crop-window "$i/$strips,$((i + 1))/$strips,0,1" -o "$work/tile-$i.png" >/dev/null 2>&1 &
    done
    wait
    local t1; t1=$(now)
    "$bin" assemble -o "$work/assembled.png" "$work"/tile-*.png 2>/dev/null
    python3 -c "print($t1 - $t0, $(now) - $t0, $(cpu_sum "$work/tiles.cpu"))"
}

ratios=() assembled=() cpus=()
for ((r = 1; r <= rounds; r++)); do
    if ((r % 2)); then w=$(whole "$@"); t=$(tiles "$@"); else t=$(tiles "$@"); w=$(whole "$@"); fi
    cmp -s "$work/whole.png" "$work/assembled.png" || { echo "round $r: assembled differs"; exit 1; }
    read -r w wcpu <<<"$w"
    read -r rendered joined tcpu <<<"$t"
    ratio=$(python3 -c "print(f'{$rendered / $w:.3f}')")
    with=$(python3 -c "print(f'{$joined / $w:.3f}')")
    cpur=$(python3 -c "print(f'{$tcpu / $wcpu:.3f}')")
    echo "round $r: whole ${w:0:6} s; $strips tiles ${rendered:0:6} s, assembled ${joined:0:6} s; tiles/whole $ratio, with assembly $with; CPU time tiles/whole $cpur"
    ratios+=("$ratio") assembled+=("$with") cpus+=("$cpur")
done
python3 -c "
import statistics as s
r = [${ratios[*]/%/,}]; a = [${assembled[*]/%/,}]; c = [${cpus[*]/%/,}]
print(f'K = $k, $strips tiles, {len(r)} rounds: median tiles/whole {s.median(r):.3f} (range {min(r):.3f}-{max(r):.3f});'
      f' with assembly {s.median(a):.3f} (range {min(a):.3f}-{max(a):.3f});'
      f' CPU time {s.median(c):.3f} (range {min(c):.3f}-{max(c):.3f})')"
