#!/usr/bin/env bash
# scripts/lanes-ab.sh ROUNDS ARGS...: target/release/whitted with --lanes off (A) against
# --lanes auto (B) on the same ARGS, interleaved by scripts/ab.sh: per-round and median B/A
# ratios of render seconds and CPU time. A ratio of 0.6 is a 1.67x speed-up.
# Example: scripts/lanes-ab.sh 15 2 --threads 1
set -euo pipefail
rounds=${1:?usage: lanes-ab.sh ROUNDS ARGS...}
shift
root="$(cd "$(dirname "$0")/.." && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for lanes in off auto; do
    printf '#!/bin/sh\nexec "%s" --lanes %s "$@"\n' "$root/target/release/whitted" "$lanes" >"$work/$lanes"
    chmod +x "$work/$lanes"
done
"$root/scripts/ab.sh" "$rounds" "$work/off" "$work/auto" "$@"
