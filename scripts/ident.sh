#!/usr/bin/env bash
# scripts/ident.sh OLD NEW [SIZE]: whether two whitted binaries render the same bytes.
#
# Renders every example scene (and the built-in default) with both binaries over a matrix of
# settings: N = 1..4 and 8 on the grid, every pattern at N = 4, adaptive at N = 2, 4 and 8 (grid
# and a random pattern), columns as well as rows, 1 and 2 threads. Each case compares the PNGs'
# pixels (scripts/png-pixels.py) and the --stats-json files with their timing ("seconds") left out, so that
# every ray counter must match too. Prints one line per case that differs and a closing count;
# exits non-zero if any case differs or fails to run.
#
# Example: build the old commit in a worktree, then
#   scripts/ident.sh /tmp/old/whitted target/release/whitted
set -uo pipefail
old=${1:?usage: ident.sh OLD NEW [SIZE]}
new=${2:?usage: ident.sh OLD NEW [SIZE]}
size=${3:-160x120}
root="$(cd "$(dirname "$0")/.." && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

scenes=("")
for f in "$root"/assets/scenes/*.ron; do
    # A scene's animation leaves its still image alone (the scene's camera), and a binary older
    # than the field refuses the file: such a scene adds no case of its own.
    grep -q '^ *animation:' "$f" && continue
    scenes+=("$f")
done

cases=(
    "1" "2" "3" "4" "8"
    "4 --pattern rotated" "4 --pattern jittered" "4 --pattern sobol"
    "2 --adaptive" "4 --adaptive" "8 --adaptive 0.05" "4 --adaptive --pattern sobol"
    "4 --adaptive --pattern jittered" "3 --adaptive"
    "2 --order columns" "4 --adaptive --order columns"
)

# The stats file without its wall time, one key a line, so that diff names the counter. The
# texture filter is a setting both binaries were given alike (an old one does not name it);
# samples_over_budget (the ray-tree budget, issue 30) is left out where it is 0, as an old binary
# has no such counter: any other value differs.
counters() {
    python3 -c 'import json,sys
d=json.load(open(sys.argv[1])); d.pop("seconds",None); d.pop("texture_filter",None)
if d.get("samples_over_budget",0)==0: d.pop("samples_over_budget",None)
def flat(p,v):
    if isinstance(v,dict):
        for k in sorted(v): flat(p+"."+k,v[k])
    else: print(p,v)
flat("",d)' "$1"
}

pixels() { python3 "$root/scripts/png-pixels.py" "$1" | cut -d' ' -f1,2; }

same=0 differ=0
for scene in "${scenes[@]}"; do
    name=$(basename "${scene:-default}" .ron)
    scene_args=()
    [ -n "$scene" ] && scene_args=(--scene "$scene")
    for c in "${cases[@]}"; do
        for threads in 1 2; do
            # shellcheck disable=SC2086
            args=($c --size "$size" --threads "$threads" "${scene_args[@]}")
            ok=1
            for side in old new; do
                bin=$old
                [ $side = new ] && bin=$new
                if ! "$bin" "${args[@]}" -o "$work/$side.png" --stats-json "$work/$side.json" \
                    >/dev/null 2>"$work/$side.err"; then
                    echo "FAILED $side: $name $c threads $threads: $(tail -1 "$work/$side.err")"
                    ok=0
                fi
            done
            if [ $ok = 1 ]; then
                # Pixels, not bytes: a build from before the whitted-render text chunk, or with
                # another PNG encoder, writes the same pixels into other bytes.
                if [ "$(pixels "$work/old.png")" != "$(pixels "$work/new.png")" ]; then
                    echo "IMAGE DIFFERS: $name $c threads $threads"
                    ok=0
                fi
                if ! diff <(counters "$work/old.json") <(counters "$work/new.json") \
                    >"$work/diff"; then
                    echo "COUNTERS DIFFER: $name $c threads $threads: $(tr '\n' ' ' <"$work/diff")"
                    ok=0
                fi
            fi
            if [ $ok = 1 ]; then same=$((same + 1)); else differ=$((differ + 1)); fi
        done
    done
done
echo "identity: $same cases identical, $differ differ (${#scenes[@]} scenes, ${#cases[@]} settings, 1 and 2 threads, $size)"
[ $differ = 0 ]
