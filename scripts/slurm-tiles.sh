#!/usr/bin/env bash
# Renders one whitted image on a Slurm cluster: an array job with a task per tile, and an
# assembly job that starts only once every tile task has succeeded (--dependency=afterok).
#
#   scripts/slurm-tiles.sh --grid CxR [--tile-dir DIR] [--cpus-per-task K] -- [WHITTED ARGS] -o whole.png
#
# Run it from a directory every node sees. It submits copies of itself: Slurm runs them with
# --tile-task or --assemble, which are not for users. docs/render-farm.md has more; sbatch's
# own variables (SBATCH_PARTITION, SBATCH_TIMELIMIT, ...) reach both jobs.
set -euo pipefail

prog=slurm-tiles

usage() {
    cat <<'EOF'
usage: slurm-tiles.sh --grid CxR [--tile-dir DIR] [--cpus-per-task K] -- [WHITTED ARGS] -o whole.png

Submits a Slurm array job, a task per crop window of the C×R grid, writing DIR/tile-ROW-COL.png
(DIR: the output's name without .png, plus .tiles), and a job that assembles them into the
output once every tile task has succeeded. Each task renders with --threads K (default 1) and
--skip-existing: submitting the same command again redoes only the missing tiles.

WHITTED=path selects the binary (default: whitted on PATH, else the repository's
target/release/whitted); every node needs it at that path.
EOF
}

bad() {
    echo "$prog: $*" >&2
    usage >&2
    exit 2
}

fail() {
    echo "$prog: $*" >&2
    exit 1
}

# shellcheck source=scripts/farm-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/farm-common.sh" 2>/dev/null || {
    # A job's copy of this script runs from Slurm's spool directory, without farm-common.sh
    # beside it; the submitter handed it everything it needs as arguments.
    [[ -n ${SLURM_JOB_ID:-} ]] || fail "cannot read farm-common.sh beside $0"
}

# In a tile task: --tile-task COUNT TILE WINDOW ... (COUNT pairs) -- WHITTED ARGS (without -o).
# The submitter lists every tile's file and crop window, so the task only picks its own.
if [[ ${1:-} == --tile-task ]]; then
    count=$2
    task=${SLURM_ARRAY_TASK_ID:?a tile task runs as a Slurm array task}
    [[ $task -lt $count ]] || fail "array index $task is beyond the $count tiles"
    tile=${*:3 + 2 * task:1}
    window=${*:4 + 2 * task:1}
    shift $((3 + 2 * count))
    exec "$WHITTED" "$@" --skip-existing --crop-window "$window" -o "$tile"
fi

# In the assembly job: --assemble OUT TILE...
if [[ ${1:-} == --assemble ]]; then
    out=$2
    shift 2
    exec "$WHITTED" assemble -o "$out" "$@"
fi

grid=""
tile_dir=""
cpus=1
while [[ $# -gt 0 ]]; do
    case $1 in
    --)
        shift
        break
        ;;
    -h | --help)
        usage
        exit 0
        ;;
    --grid | --tile-dir | --cpus-per-task)
        [[ $# -gt 1 && -n $2 ]] || bad "$1 needs a value"
        case $1 in
        --grid) grid=$2 ;;
        --tile-dir) tile_dir=$2 ;;
        --cpus-per-task)
            [[ $2 =~ ^[1-9][0-9]*$ ]] || bad "--cpus-per-task must be a whole number above 0, got '$2'"
            cpus=$2
            ;;
        esac
        shift 2
        ;;
    *) bad "unknown argument '$1' (whitted's arguments go after --)" ;;
    esac
done
[[ -n $grid ]] || bad "give --grid CxR"
[[ $# -gt 0 ]] || bad "no whitted arguments: give them after --, with -o"
farm_parse_grid "$grid"
farm_split_args tiles "$@"
out=$farm_out
[[ -n $tile_dir ]] || tile_dir=${out%.png}.tiles
command -v sbatch >/dev/null || fail "sbatch is not on PATH (is this a Slurm submit host?)"
farm_find_whitted
# The jobs run elsewhere, later: give them absolute paths to the binary and this script.
if [[ $WHITTED == */* ]]; then
    WHITTED=$(cd "$(dirname "$WHITTED")" && pwd)/$(basename "$WHITTED")
fi
export WHITTED
self=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/$(basename "${BASH_SOURCE[0]}")

wargs=("${farm_wargs[@]}")
[[ $farm_threads_given == 1 ]] || wargs+=(--threads "$cpus")
mkdir -p "$tile_dir"
tiles=()
task_args=()
for ((r = 0; r < farm_rows; r++)); do
    for ((c = 0; c < farm_cols; c++)); do
        tile=$(farm_tile_file "$tile_dir" "$r" "$c")
        tiles+=("$tile")
        task_args+=("$tile" "$(farm_crop_window "$r" "$c" "$farm_cols" "$farm_rows")")
    done
done

tile_job=$(sbatch --parsable --job-name=whitted-tiles --array="0-$((${#tiles[@]} - 1))" \
    --cpus-per-task="$cpus" --output="$tile_dir/slurm-%A_%a.out" \
    "$self" --tile-task "${#tiles[@]}" "${task_args[@]}" -- "${wargs[@]}")
tile_job=${tile_job%%;*} # "JOBID;CLUSTER" on a multi-cluster setup
# --kill-on-invalid-dep: a failed tile would otherwise leave the assembly pending for ever.
assembly_job=$(sbatch --parsable --job-name=whitted-assemble --dependency="afterok:$tile_job" \
    --kill-on-invalid-dep=yes --cpus-per-task=1 --output="$tile_dir/slurm-%j-assemble.out" \
    "$self" --assemble "$out" "${tiles[@]}")
assembly_job=${assembly_job%%;*}
echo "$prog: tiles: array job $tile_job (${#tiles[@]} tasks, output in $tile_dir/slurm-${tile_job}_*.out)"
echo "$prog: assembly: job $assembly_job, after every tile task succeeds, writes $out"
echo "$prog: watch with: squeue -j $tile_job,$assembly_job; afterwards: sacct -j $tile_job,$assembly_job"
