#!/usr/bin/env bash
# scripts/frame-rate.sh ROUNDS J A..B [WHITTED_ARGS...]: frames a minute through GNU parallel
# against one process.
#
# Each round times, interleaved (one process first in odd rounds, parallel first in even ones):
#   one:      one whitted process of J threads renders the range (`--frames A..B --threads J`);
#   parallel: scripts/farm-parallel.sh --jobs J renders it, one single-thread job a frame.
# Prints each round's wall times and frames a minute, the medians and the ratio, and checks every
# round that both gave the same files, byte for byte.
#
# Example: scripts/frame-rate.sh 3 2 0..119 2 --scene assets/scenes/default-orbit.ron --size 500x500
set -euo pipefail
usage="usage: frame-rate.sh ROUNDS J A..B [WHITTED_ARGS...]"
rounds=${1:?$usage}
jobs=${2:?$usage}
range=${3:?$usage}
shift 3
root="$(cd "$(dirname "$0")/.." && pwd)"
export WHITTED=${WHITTED:-$root/target/release/whitted}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
frames=$(python3 -c "a, b = '$range'.replace('..=', '..').split('..'); print(int(b) - int(a) + 1)")

now() { date +%s.%N; }

one() {
    rm -rf "$work/one" && mkdir "$work/one"
    local t0; t0=$(now)
    "$WHITTED" "$@" --frames "$range" --threads "$jobs" -o "$work/one/f-%04d.png" >/dev/null 2>&1
    python3 -c "print($(now) - $t0)"
}

farm() {
    rm -rf "$work/farm" && mkdir "$work/farm"
    local t0; t0=$(now)
    "$root/scripts/farm-parallel.sh" --jobs "$jobs" frames "$range" -- "$@" \
        -o "$work/farm/f-%04d.png" >/dev/null 2>&1
    python3 -c "print($(now) - $t0)"
}

ones=() farms=()
for ((r = 1; r <= rounds; r++)); do
    if ((r % 2)); then o=$(one "$@"); f=$(farm "$@"); else f=$(farm "$@"); o=$(one "$@"); fi
    diff -rq "$work/one" "$work/farm" >/dev/null || { echo "round $r: the frames differ"; exit 1; }
    echo "round $r: one process ${o:0:6} s ($(python3 -c "print(f'{$frames * 60 / $o:.1f}')") frames/min);" \
        "parallel ${f:0:6} s ($(python3 -c "print(f'{$frames * 60 / $f:.1f}')") frames/min)"
    ones+=("$o") farms+=("$f")
done
python3 -c "
import statistics as s
o = s.median([${ones[*]/%/,}]); f = s.median([${farms[*]/%/,}])
print(f'$frames frames, J = $jobs, {$rounds} rounds: one process {o:.2f} s, {$frames * 60 / o:.1f} frames/min;'
      f' GNU parallel {f:.2f} s, {$frames * 60 / f:.1f} frames/min; parallel/one time {f / o:.3f}')"
