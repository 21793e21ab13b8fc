#!/usr/bin/env bash
# scripts/ab.sh ROUNDS A B ARGS... : interleaved A/B of two whitted binaries on the same arguments; alternates A and B (A B, then B A), prints per-round ratio B/A of the
# render seconds (--stats-json) and of the CPU time (user+sys), then the median ratios.
rounds=$1; a=$2; b=$3; shift 3
tmp=$(mktemp -d)
one() { local bin=$1; shift; /usr/bin/time -f "%U %S" -o $tmp/t $bin "$@" -o $tmp/x.png --stats-json $tmp/s.json >/dev/null 2>&1
  python3 -c "import json;print(json.load(open('$tmp/s.json'))['seconds'])"; awk '{print $1+$2}' $tmp/t; }
rs=(); rc=()
for i in $(seq 1 $rounds); do
  if [ $((i % 2)) = 1 ]; then ra=($(one $a "$@")); rb=($(one $b "$@")); else rb=($(one $b "$@")); ra=($(one $a "$@")); fi
  r1=$(python3 -c "print(${rb[0]}/${ra[0]})"); r2=$(python3 -c "print(${rb[1]}/${ra[1]})")
  echo "round $i: A ${ra[0]} s (cpu ${ra[1]}), B ${rb[0]} s (cpu ${rb[1]}), B/A wall $r1 cpu $r2"
  rs+=($r1); rc+=($r2)
done
python3 -c "
import statistics as s
w=[${rs[*]/%/,}]; c=[${rc[*]/%/,}]
print(f'median B/A wall {s.median(w):.3f} (range {min(w):.3f}-{max(w):.3f}), cpu {s.median(c):.3f} (range {min(c):.3f}-{max(c):.3f}), {len(w)} rounds')"
